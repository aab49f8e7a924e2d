// Calibrated pinhole camera with OpenCV's 5-coefficient distortion model.
//   pixel (u, v) = (fx * x + cx, fy * y + cy) with (x, y) the normalized (distortion-free)
//   image coordinates of the paper (x right, y down, z forward).
#pragma once
#include <array>
#include <string>

namespace wvs {

struct CameraModel {
    int width = 640;                              // image width, in [px]
    int height = 480;                             // image height, in [px]
    double fx = 0.0;                              // focal length along u, in [px]
    double fy = 0.0;                              // focal length along v, in [px]
    double cx = 0.0;                              // principal point u, in [px]
    double cy = 0.0;                              // principal point v, in [px]
    std::array<double, 5> dist{0, 0, 0, 0, 0};    // k1, k2, p1, p2, k3 (OpenCV order), unitless

    // Throws wvs::Error naming the first bad field (size <= 0, focal <= 0, non-finite values,
    // principal point outside the image).
    void validate() const;

    bool has_distortion() const;

    // Normalized coordinates of a rectified pixel, and back.
    double x_of_u(double u) const { return (u - cx) / fx; }
    double y_of_v(double v) const { return (v - cy) / fy; }
    double u_of_x(double x) const { return fx * x + cx; }
    double v_of_y(double y) const { return fy * y + cy; }

    // Horizontal field of view, in [rad]: 2 atan(width / (2 fx)).
    double horizontal_fov() const;

    // The same camera seen through an image resized to width x height (cv::resize's pixel centres: u' + ½ =
    // (u + ½) s_x, s_x = width / this->width): fx' = s_x fx, cx' = s_x (cx + ½) - ½, and the same along v.
    // The distortion acts on normalized coordinates, so it is unchanged. Throws wvs::Error for a size <= 0.
    CameraModel resized(int width, int height) const;

    // A distortion-free camera of the given size and horizontal field of view (rad), centred principal point.
    static CameraModel from_fov(int width, int height, double hfov_rad);

    std::string to_string() const;
};

}  // namespace wvs

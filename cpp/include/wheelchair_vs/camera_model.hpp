// Calibrated camera: a pinhole with OpenCV's distortion model, 5 coefficients (k1, k2, p1, p2, k3; ROS
// `plumb_bob`) or 8 (k4, k5, k6 too: OpenCV's rational model, ROS `rational_polynomial`, which wide-angle
// and depth cameras report); or OpenCV's fisheye model (cv::fisheye, Kannala-Brandt; ROS `equidistant`):
// 4 coefficients k1-k4 on the angle from the optical axis.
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
    // k1, k2, p1, p2, k3, k4, k5, k6 (OpenCV order), unitless; k4 = k5 = k6 = 0 is the 5-coefficient model.
    // Fisheye: k1, k2, k3, k4 of cv::fisheye in dist[0..3], the rest zero.
    std::array<double, 8> dist{0, 0, 0, 0, 0, 0, 0, 0};
    bool fisheye = false;  // OpenCV's fisheye (equidistant) model instead of the pinhole's distortion

    // Throws wvs::Error naming the first bad field (size <= 0, focal <= 0, non-finite values,
    // principal point outside the image, a fisheye with dist[4..7] not zero).
    void validate() const;

    // Throws wvs::Error "<what>image size CxR does not match the camera's WxH" unless cols x rows is its size.
    void require_image_size(int cols, int rows, const std::string& what = "") const;

    // The image is not a distortion-free pinhole's: a coefficient is nonzero, or the model is the fisheye's
    // (an equidistant projection even with k1-k4 zero).
    bool has_distortion() const;
    // k4, k5 or k6 nonzero (and not fisheye): the rational model (8 coefficients); else the 5-coefficient one.
    bool is_rational() const;
    // How many coefficients the model has, as OpenCV takes them: 4 (fisheye), 5 or 8 (dist.data() holds them
    // in order).
    int distortion_count() const { return fisheye ? 4 : (is_rational() ? 8 : 5); }

    // Distorted normalized coordinates (x_d, y_d) of an undistorted normalized point (x, y), OpenCV's models:
    //   pinhole: r² = x² + y²,  g = (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶)
    //            x_d = x g + 2 p1 x y + p2 (r² + 2 x²),  y_d = y g + p1 (r² + 2 y²) + 2 p2 x y
    //   fisheye: θ = atan r,  θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸),  (x_d, y_d) = (θ_d / r) (x, y)
    //            (cv::fisheye::projectPoints; (x, y) itself at r = 0)
    void distort(double x, double y, double* xd, double* yd) const;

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

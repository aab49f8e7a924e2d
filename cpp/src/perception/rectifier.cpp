#include "wheelchair_vs/perception/rectifier.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "wheelchair_vs/error.hpp"

namespace wvs {

Rectifier::Rectifier(const CameraModel& camera) : camera_(camera) {
    camera_.validate();
    identity_ = !camera_.has_distortion();
    K_ = (cv::Mat_<double>(3, 3) << camera_.fx, 0, camera_.cx, 0, camera_.fy, camera_.cy, 0, 0, 1);
    dist_ = cv::Mat(1, camera_.distortion_count(), CV_64F, camera_.dist.data()).clone();
    if (!identity_) {
        // Rectified camera = same intrinsics, no distortion: computed once, CV_16SC2 fixed point (~0.7 ms remap).
        const cv::Size size(camera_.width, camera_.height);
        if (camera_.fisheye)  // the pinhole of the same K: the wide field's edges are stretched, its rim cut off
            cv::fisheye::initUndistortRectifyMap(K_, dist_, cv::Matx33d::eye(), K_, size, CV_16SC2, map1_, map2_);
        else
            cv::initUndistortRectifyMap(K_, dist_, cv::Mat(), K_, size, CV_16SC2, map1_, map2_);
    }
}

void Rectifier::rectify(const cv::Mat& input, cv::Mat& output) const {
    if (input.empty()) throw Error("image is empty");
    camera_.require_image_size(input.cols, input.rows);
    if (identity_) {
        output = input;
        return;
    }
    cv::remap(input, output, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

void Rectifier::prepare_downscaled(const cv::Size& size) {
    if (size.width <= 0 || size.height <= 0 || size.width > camera_.width || size.height > camera_.height)
        throw Error("downscaled size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                    " must be positive and at most the camera's");
    small_size_ = size;
    if (identity_) return;
    const double sx = static_cast<double>(size.width) / camera_.width;
    const double sy = static_cast<double>(size.height) / camera_.height;
    cv::Mat map(size, CV_32FC2);
    for (int i = 0; i < size.height; ++i) {
        for (int j = 0; j < size.width; ++j) {
            const cv::Point2d p = to_input({(j + 0.5) / sx - 0.5, (i + 0.5) / sy - 0.5});
            map.at<cv::Vec2f>(i, j) = cv::Vec2f(static_cast<float>(p.x), static_cast<float>(p.y));
        }
    }
    cv::convertMaps(map, cv::noArray(), small_map1_, small_map2_, CV_16SC2);
}

void Rectifier::rectify_downscaled(const cv::Mat& input, cv::Mat& output) const {
    if (small_size_.area() == 0) throw Error("rectify_downscaled: prepare_downscaled() was not called");
    if (input.empty()) throw Error("image is empty");
    camera_.require_image_size(input.cols, input.rows);
    if (identity_) {
        cv::resize(input, output, small_size_, 0, 0, cv::INTER_AREA);
        return;
    }
    cv::remap(input, output, small_map1_, small_map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

cv::Point2d Rectifier::to_input(const cv::Point2d& p) const {
    if (identity_) return p;
    // Normalized undistorted point -> OpenCV's distortion model -> input pixel.
    double xd, yd;
    camera_.distort(camera_.x_of_u(p.x), camera_.y_of_v(p.y), &xd, &yd);
    return {camera_.u_of_x(xd), camera_.v_of_y(yd)};
}

cv::Point2d Rectifier::to_rectified(const cv::Point2d& p) const {
    if (identity_) return p;
    std::vector<cv::Point2d> in{p}, out;
    const cv::TermCriteria stop(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 1e-9);
    if (camera_.fisheye)
        cv::fisheye::undistortPoints(in, out, K_, dist_, cv::Matx33d::eye(), K_, stop);
    else
        cv::undistortPoints(in, out, K_, dist_, cv::noArray(), K_, stop);
    return out[0];
}

}  // namespace wvs

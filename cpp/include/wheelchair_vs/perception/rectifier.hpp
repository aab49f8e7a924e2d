// Rectification against lens distortion (paper §6.1: "images were rectified against distortions").
// The remap tables are computed once from the CameraModel (OpenCV's 5-coefficient model); the rectified
// image keeps the intrinsics (fx, fy, cx, cy), so normalized coordinates are x = (u - cx)/fx there.
// A camera without distortion rectifies to the input itself (no copy, no remap).
#pragma once
#include <opencv2/core.hpp>

#include "wheelchair_vs/camera_model.hpp"

namespace wvs {

class Rectifier {
public:
    // Throws wvs::Error from CameraModel::validate().
    explicit Rectifier(const CameraModel& camera);

    // Rectified image of `input` (same size and type). Throws wvs::Error naming the size when it does
    // not match the camera's. With no distortion `output` shares `input`'s pixels.
    void rectify(const cv::Mat& input, cv::Mat& output) const;

    // Rectification and downscaling in one remap (the perception works at a processing scale): tables for
    // an output of `size` are computed once by prepare_downscaled(); without distortion this is
    // cv::resize(INTER_AREA). At scale 1/2 the bilinear sample falls between four input pixels, a 2x2 box.
    void prepare_downscaled(const cv::Size& size);
    void rectify_downscaled(const cv::Mat& input, cv::Mat& output) const;
    const cv::Size& downscaled_size() const { return small_size_; }

    // A rectified pixel (u, v) seen in the input (distorted) image, in [px].
    cv::Point2d to_input(const cv::Point2d& rectified_px) const;
    // An input (distorted) pixel in the rectified image, in [px].
    cv::Point2d to_rectified(const cv::Point2d& input_px) const;

    const CameraModel& camera() const { return camera_; }
    bool is_identity() const { return identity_; }

private:
    CameraModel camera_;
    bool identity_ = true;
    cv::Mat K_, dist_;
    cv::Mat map1_, map2_;  // CV_16SC2 + CV_16UC1 fixed-point tables of cv::initUndistortRectifyMap
    cv::Size small_size_;
    cv::Mat small_map1_, small_map2_;  // the same for the downscaled output
};

}  // namespace wvs

// Line segments of one gray image with OpenCV's LSD (paper §4.1, [Grompone von Gioi 2012]).
// Speed choice: LSD costs ~20 ms at 640x480 on one core here, so it runs on an image downscaled by
// `processing_scale` (INTER_AREA); the segments are scaled back to full-resolution pixels.
// Measured on the 14 YUD photographs (eval-perception): scale 1.0 -> VP error median ~0.7°, scale 0.5
// -> ~0.8°, for ~4x less time.
#pragma once
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "wheelchair_vs/perception/line_segment.hpp"

namespace wvs {

struct LineSegmentDetectorParams {
    double processing_scale = 0.5;  // image scale LSD runs at, in (0, 1]
    double lsd_scale = 0.8;         // LSD's own Gaussian downscale (OpenCV default 0.8), in (0, 1]
    bool refine = true;             // LSD_REFINE_STD (splits segments at curvature) vs LSD_REFINE_NONE
    double min_length_px = 15.0;    // segments shorter than this, in full-resolution [px], are dropped

    // Throws wvs::Error naming the first bad field.
    void validate() const;
};

class LineSegmentDetector {
public:
    explicit LineSegmentDetector(const LineSegmentDetectorParams& params = {});

    // Segments of an 8-bit single-channel image, in its full-resolution pixels. Throws wvs::Error for an
    // empty or non-CV_8UC1 image. Not thread-safe on one object (OpenCV's LSD and the buffer keep state).
    std::vector<LineSegment> detect(const cv::Mat& gray) const;
    // Segments of an image already downscaled from one of size `full` (e.g. rectified straight to the
    // processing scale), in the pixels of `full`.
    std::vector<LineSegment> detect_downscaled(const cv::Mat& small, const cv::Size& full) const;

    const LineSegmentDetectorParams& params() const { return params_; }

private:
    LineSegmentDetectorParams params_;
    cv::Ptr<cv::LineSegmentDetector> lsd_;
};

}  // namespace wvs

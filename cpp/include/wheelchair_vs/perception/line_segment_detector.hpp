// Line segments of one gray image (paper §4.1): OpenCV's LSD [Grompone von Gioi 2012] or OpenCV contrib's
// EDLines (cv::ximgproc::EdgeDrawing, [Akinlar & Topal 2011]: Edge Drawing's one-pixel edge chains, then
// least-squares lines along them, validated by the same a-contrario NFA as LSD).
// Speed choice: LSD costs ~20 ms at 640x480 on one core here, so it runs on an image downscaled by
// `processing_scale` (INTER_AREA); the segments are scaled back to full-resolution pixels.
// Measured on the 14 YUD photographs (eval-perception): scale 1.0 -> VP error median ~0.7°, scale 0.5
// -> ~0.8°, for ~4x less time.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edge_drawing.hpp>

#include "wheelchair_vs/perception/line_segment.hpp"

namespace wvs {

// Which detector finds the segments of a full detection (the tracker's strips always use LSD).
// Measured on the 71 YUD photographs at 320x240, one thread (scratch run, docs/perception-integrity.md):
// LSD 8.6 ms / 335 segments, EDLines 2.5 ms / 184 segments.
enum class LineDetectorMethod { Lsd, EdLines };

struct LineSegmentDetectorParams {
    LineDetectorMethod method = LineDetectorMethod::Lsd;
    double processing_scale = 0.5;  // image scale LSD runs at, in (0, 1]
    double lsd_scale = 0.8;         // LSD's own Gaussian downscale (OpenCV default 0.8), in (0, 1]
    bool refine = true;             // LSD_REFINE_STD (splits segments at curvature) vs LSD_REFINE_NONE
    double min_length_px = 15.0;    // segments shorter than this, in full-resolution [px], are dropped
    // EDLines only (cv::ximgproc::EdgeDrawing::Params, at the processing scale). Chosen on the tuning half
    // of the photographs (yud-indoor, the even names of yud-more, cmu-corridor) from gradient {16, 20, 24, 36}
    // x anchor {2, 4, 8} x fit error {0.7, 1, 1.5}: the most images left ok with no confident wrong corridor
    // (OpenCV's defaults 36 / 8 lost 3 and let one through).
    int ed_gradient_threshold = 20;   // |∇I| (Prewitt, 8-bit) an edge pixel needs
    int ed_anchor_threshold = 2;      // how much an anchor's |∇I| exceeds its neighbours'
    double ed_fit_error_px = 1.0;     // largest RMS distance of a line's edge pixels to it, in [px]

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
    cv::Ptr<cv::ximgproc::EdgeDrawing> ed_;  // EDLines; keeps its edge maps between calls
};

// "lsd" or "edlines"; throws wvs::Error naming any other value.
LineDetectorMethod line_detector_method(const std::string& name);
const char* to_string(LineDetectorMethod m);

}  // namespace wvs

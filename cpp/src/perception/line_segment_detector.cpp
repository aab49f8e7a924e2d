#include "wheelchair_vs/perception/line_segment_detector.hpp"

#include <algorithm>
#include <cmath>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void LineSegmentDetectorParams::validate() const {
    require_in_range("lsd processing_scale", processing_scale, 0.05, 1.0);
    require_in_range("lsd lsd_scale", lsd_scale, 0.05, 1.0);
    require_finite("lsd min_length_px", min_length_px);
    if (min_length_px < 0) throw Error("lsd min_length_px = " + std::to_string(min_length_px) + " must be >= 0");
    require_in_range("lsd ed_gradient_threshold", ed_gradient_threshold, 1, 255);
    require_in_range("lsd ed_anchor_threshold", ed_anchor_threshold, 0, 255);
    require_in_range("lsd ed_fit_error_px", ed_fit_error_px, 0.1, 10.0);
}

LineDetectorMethod line_detector_method(const std::string& name) {
    if (name == "lsd") return LineDetectorMethod::Lsd;
    if (name == "edlines") return LineDetectorMethod::EdLines;
    throw Error("line detector '" + name + "' is not one of: lsd, edlines");
}

const char* to_string(LineDetectorMethod m) { return m == LineDetectorMethod::EdLines ? "edlines" : "lsd"; }

LineSegmentDetector::LineSegmentDetector(const LineSegmentDetectorParams& params) : params_(params) {
    params_.validate();
    lsd_ = cv::createLineSegmentDetector(params_.refine ? cv::LSD_REFINE_STD : cv::LSD_REFINE_NONE,
                                         params_.lsd_scale);
    if (params_.method == LineDetectorMethod::EdLines) {
        ed_ = cv::ximgproc::createEdgeDrawing();
        cv::ximgproc::EdgeDrawing::Params p;  // OpenCV's defaults but for the thresholds below
        p.GradientThresholdValue = params_.ed_gradient_threshold;
        p.AnchorThresholdValue = params_.ed_anchor_threshold;
        p.LineFitErrorThreshold = params_.ed_fit_error_px;
        // Shortest line EDLines returns, at the processing scale; min_length_px filters again at full size.
        const double s = params_.processing_scale;
        p.MinLineLength = std::max(5, static_cast<int>(std::floor(params_.min_length_px * s)));
        ed_->setParams(p);
    }
}

std::vector<LineSegment> LineSegmentDetector::detect(const cv::Mat& gray) const {
    if (gray.empty()) throw Error("line segment detector: image is empty");
    if (gray.type() != CV_8UC1) throw Error("line segment detector: image type " + std::to_string(gray.type()) +
                                            " is not 8-bit single channel (CV_8UC1)");
    const double s = params_.processing_scale;
    if (s >= 1.0) return detect_downscaled(gray, gray.size());
    cv::Mat small;
    cv::resize(gray, small, cv::Size(), s, s, cv::INTER_AREA);
    return detect_downscaled(small, gray.size());
}

std::vector<LineSegment> LineSegmentDetector::detect_downscaled(const cv::Mat& small, const cv::Size& full) const {
    if (small.empty()) throw Error("line segment detector: image is empty");
    if (small.type() != CV_8UC1) throw Error("line segment detector: image type " + std::to_string(small.type()) +
                                             " is not 8-bit single channel (CV_8UC1)");
    std::vector<cv::Vec4f> raw;
    if (ed_) {
        ed_->detectEdges(small);
        ed_->detectLines(raw);
    } else {
        lsd_->detect(small, raw);
    }
    // Pixel centres: full-resolution u = (u_small + 0.5) / s - 0.5, s the actual size ratio.
    const double sx = static_cast<double>(small.cols) / full.width, sy = static_cast<double>(small.rows) / full.height;
    std::vector<LineSegment> out;
    out.reserve(raw.size());
    for (const auto& r : raw) {
        LineSegment seg{(r[0] + 0.5) / sx - 0.5, (r[1] + 0.5) / sy - 0.5, (r[2] + 0.5) / sx - 0.5,
                        (r[3] + 0.5) / sy - 0.5};
        if (seg.length() >= params_.min_length_px) out.push_back(seg);
    }
    return out;
}

}  // namespace wvs

// Both line detectors of a full detection (LSD, EDLines) find the edges of a drawn quadrilateral, in
// full-resolution pixels, from the downscaled image they run on; a bad detector name or threshold is
// refused by name.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/line_segment_detector.hpp"

using wvs::LineDetectorMethod;
using wvs::LineSegment;
using wvs::LineSegmentDetector;
using wvs::LineSegmentDetectorParams;

namespace {

// A bright quadrilateral on a dark 640x480 background, anti-aliased; corners in [px] (pixel centres at
// integers). Its four edges are the lines a detector must find.
const std::vector<cv::Point2d> kCorners{{120.0, 90.0}, {530.0, 130.0}, {500.0, 400.0}, {150.0, 360.0}};

cv::Mat quadrilateral() {
    cv::Mat img(480, 640, CV_8UC1, cv::Scalar(40));
    std::vector<cv::Point> pts;
    const int shift = 4;  // fixed-point corners, 1/16 px
    for (const auto& c : kCorners) pts.emplace_back(cvRound(c.x * (1 << shift)), cvRound(c.y * (1 << shift)));
    cv::fillConvexPoly(img, pts, cv::Scalar(200), cv::LINE_AA, shift);
    return img;
}

// Distance from (u, v) to the edge k (infinite line through corners k, k+1), in [px].
double edge_distance(int k, double u, double v) {
    const cv::Point2d a = kCorners[k], b = kCorners[(k + 1) % 4];
    return std::abs((b.x - a.x) * (a.y - v) - (a.x - u) * (b.y - a.y)) / std::hypot(b.x - a.x, b.y - a.y);
}

// Per edge, the summed length of the segments whose both ends lie within tol of it.
std::vector<double> coverage(const std::vector<LineSegment>& segs, double tol) {
    std::vector<double> len(4, 0.0);
    for (const auto& s : segs)
        for (int k = 0; k < 4; ++k)
            if (edge_distance(k, s.u1, s.v1) < tol && edge_distance(k, s.u2, s.v2) < tol) len[k] += s.length();
    return len;
}

double edge_length(int k) {
    const cv::Point2d a = kCorners[k], b = kCorners[(k + 1) % 4];
    return std::hypot(b.x - a.x, b.y - a.y);
}

void expect_finds_the_four_edges(LineDetectorMethod method) {
    LineSegmentDetectorParams p;
    p.method = method;
    p.processing_scale = 0.5;
    const auto segs = LineSegmentDetector(p).detect(quadrilateral());
    ASSERT_FALSE(segs.empty()) << to_string(method);
    // Every segment is on one of the edges (the image has no other structure) ...
    for (const auto& s : segs) {
        double best = 1e9;
        for (int k = 0; k < 4; ++k) best = std::min(best, std::max(edge_distance(k, s.u1, s.v1), edge_distance(k, s.u2, s.v2)));
        EXPECT_LT(best, 1.5) << to_string(method) << " segment (" << s.u1 << ", " << s.v1 << ")-(" << s.u2 << ", " << s.v2 << ")";
    }
    // ... and each edge is found over most of its length, within 1.5 full-resolution px (0.75 px where the
    // detector ran), which checks the scale-back to full-resolution pixel centres.
    const auto len = coverage(segs, 1.5);
    for (int k = 0; k < 4; ++k) EXPECT_GT(len[k], 0.7 * edge_length(k)) << to_string(method) << " edge " << k;
}

}  // namespace

TEST(LineSegmentDetector, LsdFindsTheFourEdgesInFullResolutionPixels) { expect_finds_the_four_edges(LineDetectorMethod::Lsd); }

TEST(LineSegmentDetector, EdLinesFindsTheFourEdgesInFullResolutionPixels) {
    expect_finds_the_four_edges(LineDetectorMethod::EdLines);
}

TEST(LineSegmentDetector, EdLinesFindsNothingInAFlatImage) {
    LineSegmentDetectorParams p;
    p.method = LineDetectorMethod::EdLines;
    const cv::Mat flat(480, 640, CV_8UC1, cv::Scalar(90));
    EXPECT_TRUE(LineSegmentDetector(p).detect(flat).empty());
}

TEST(LineSegmentDetector, NamesAreParsedAndABadOneIsRefusedByName) {
    EXPECT_EQ(wvs::line_detector_method("lsd"), LineDetectorMethod::Lsd);
    EXPECT_EQ(wvs::line_detector_method("edlines"), LineDetectorMethod::EdLines);
    EXPECT_STREQ(to_string(LineDetectorMethod::EdLines), "edlines");
    try {
        wvs::line_detector_method("hough");
        FAIL() << "no throw";
    } catch (const wvs::Error& e) {
        EXPECT_NE(std::string(e.what()).find("'hough'"), std::string::npos) << e.what();
    }
}

TEST(LineSegmentDetector, RefusesAnEdgeThresholdOutOfRangeByName) {
    LineSegmentDetectorParams p;
    p.ed_gradient_threshold = 0;
    try {
        p.validate();
        FAIL() << "no throw";
    } catch (const wvs::Error& e) {
        EXPECT_NE(std::string(e.what()).find("ed_gradient_threshold = 0"), std::string::npos) << e.what();
    }
}

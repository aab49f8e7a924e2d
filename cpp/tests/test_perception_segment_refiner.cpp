#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/line_segment_detector.hpp"
#include "wheelchair_vs/perception/segment_refiner.hpp"

namespace {

// A smooth step edge along the line a u + b v + c = 0 (a² + b² = 1), pixel centres at integers: 60 on one
// side, 200 on the other, a logistic of width 0.8 px, plus Gaussian noise.
cv::Mat edge_image(double a, double b, double c, double noise, unsigned seed) {
    cv::Mat img(480, 640, CV_8UC1);
    std::mt19937 rng(seed);
    std::normal_distribution<double> N(0.0, noise);
    for (int v = 0; v < img.rows; ++v)
        for (int u = 0; u < img.cols; ++u) {
            const double d = a * u + b * v + c;
            img.at<uchar>(v, u) = cv::saturate_cast<uchar>(60.0 + 140.0 / (1.0 + std::exp(-d / 0.8)) + N(rng));
        }
    return img;
}

double distance_to(double a, double b, double c, double u, double v) { return std::abs(a * u + b * v + c); }

}  // namespace

TEST(SegmentRefiner, MovesAnOffsetSegmentOntoTheEdge) {
    const double th = 0.3, a = std::cos(th), b = std::sin(th), c = -(a * 320.3 + b * 240.7);
    const cv::Mat img = edge_image(a, b, c, 2.0, 1);
    // A segment along the edge, shifted 1.2 px across it and turned by 0.4°.
    const double tu = -b, tv = a, t2 = 0.4 * M_PI / 180.0;
    const double du = tu * std::cos(t2) - tv * std::sin(t2), dv = tu * std::sin(t2) + tv * std::cos(t2);
    const double mu = 320.3 + 1.2 * a, mv = 240.7 + 1.2 * b;
    std::vector<wvs::LineSegment> segs{{mu - 80 * du, mv - 80 * dv, mu + 80 * du, mv + 80 * dv}};
    const wvs::LineSegment before = segs[0];
    EXPECT_GT(distance_to(a, b, c, before.u1, before.v1), 0.6);
    wvs::refine_segments(segs, img, 1.0);
    EXPECT_LT(distance_to(a, b, c, segs[0].u1, segs[0].v1), 0.15);
    EXPECT_LT(distance_to(a, b, c, segs[0].u2, segs[0].v2), 0.15);
    EXPECT_NEAR(segs[0].length(), before.length(), 0.5) << "the extent stays";
}

TEST(SegmentRefiner, RefinesHalfResolutionLsdSegmentsOnTheFullImage) {
    // LSD at the processing scale (0.5, LSD's own 0.8), then the re-fit on the full image: the extremities end
    // nearer the true edge.
    const double th = 1.1, a = std::cos(th), b = std::sin(th), c = -(a * 300.4 + b * 250.2);
    const cv::Mat img = edge_image(a, b, c, 3.0, 2);
    wvs::LineSegmentDetector lsd;  // processing_scale 0.5
    auto segs = lsd.detect(img);
    ASSERT_FALSE(segs.empty());
    std::sort(segs.begin(), segs.end(), [](const auto& x, const auto& y) { return x.length() > y.length(); });
    segs.resize(1);
    const double e0 = std::max(distance_to(a, b, c, segs[0].u1, segs[0].v1), distance_to(a, b, c, segs[0].u2, segs[0].v2));
    wvs::refine_segments(segs, img, 1.0);
    const double e1 = std::max(distance_to(a, b, c, segs[0].u1, segs[0].v1), distance_to(a, b, c, segs[0].u2, segs[0].v2));
    EXPECT_LT(e1, 0.2) << "before " << e0;
    EXPECT_LE(e1, e0);
}

TEST(SegmentRefiner, WorksInTheCoordinatesOfADownscaledImage) {
    const double th = 0.7, a = std::cos(th), b = std::sin(th), c = -(a * 310.0 + b * 230.0);
    const cv::Mat img = edge_image(a, b, c, 1.0, 3);
    cv::Mat small;
    cv::resize(img, small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    const double tu = -b, tv = a, mu = 310.0 + 1.5 * a, mv = 230.0 + 1.5 * b;
    std::vector<wvs::LineSegment> segs{{mu - 100 * tu, mv - 100 * tv, mu + 100 * tu, mv + 100 * tv}};
    wvs::refine_segments(segs, small, 0.5);
    EXPECT_LT(distance_to(a, b, c, segs[0].u1, segs[0].v1), 0.3);
    EXPECT_LT(distance_to(a, b, c, segs[0].u2, segs[0].v2), 0.3);
}

TEST(SegmentRefiner, LeavesASegmentWithoutAnEdgeAlone) {
    const cv::Mat flat(480, 640, CV_8UC1, cv::Scalar(128));
    std::vector<wvs::LineSegment> segs{{100, 100, 300, 200}};
    wvs::refine_segments(segs, flat, 1.0);
    EXPECT_DOUBLE_EQ(segs[0].u1, 100);
    EXPECT_DOUBLE_EQ(segs[0].v2, 200);
}

TEST(SegmentRefiner, RejectsABadWindowByName) {
    wvs::SegmentRefinerParams p;
    p.half_width_px = 0.0;
    try {
        p.validate();
        FAIL() << "expected wvs::Error";
    } catch (const wvs::Error& e) {
        EXPECT_NE(std::string(e.what()).find("half_width_px"), std::string::npos);
    }
}

#include <gtest/gtest.h>

#include <cmath>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/segment_classifier.hpp"
#include "wheelchair_vs/perception/segment_merger.hpp"

using wvs::LineSegment;
using wvs::merge_segments;

TEST(SegmentMerger, JoinsCollinearPiecesAcrossASmallGap) {
    const std::vector<LineSegment> in{{0, 0, 100, 50}, {110, 55, 200, 100}};
    const auto out = merge_segments(in);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_NEAR(out[0].length(), std::hypot(200, 100), 1e-6);
    // spans the two farthest extremities
    const double umin = std::min(out[0].u1, out[0].u2), umax = std::max(out[0].u1, out[0].u2);
    EXPECT_NEAR(umin, 0.0, 1e-6);
    EXPECT_NEAR(umax, 200.0, 1e-6);
}

TEST(SegmentMerger, KeepsParallelLinesThatAreOffset) {
    const std::vector<LineSegment> in{{0, 0, 100, 0}, {20, 5, 120, 5}};
    EXPECT_EQ(merge_segments(in).size(), 2u);
}

TEST(SegmentMerger, KeepsSegmentsOfDifferentSlope) {
    const std::vector<LineSegment> in{{0, 0, 100, 0}, {100, 0, 200, 10}};  // 5.7° apart, touching
    EXPECT_EQ(merge_segments(in).size(), 2u);
}

TEST(SegmentMerger, KeepsCollinearSegmentsFarApart) {
    const std::vector<LineSegment> in{{0, 0, 100, 0}, {150, 0, 250, 0}};
    EXPECT_EQ(merge_segments(in).size(), 2u);
}

TEST(SegmentMerger, MergesNearlyHorizontalSegmentsAcrossTheAngleWrap) {
    // angles just above 0 and just below π (same undirected line direction)
    const std::vector<LineSegment> in{{0, 0, 100, 0.5}, {205, 0.6, 105, 0.5}};
    EXPECT_EQ(merge_segments(in).size(), 1u);
}

TEST(SegmentMerger, MergesAChainOfPiecesIntoOneLine) {
    std::vector<LineSegment> in;
    for (int k = 0; k < 6; ++k) in.push_back({k * 30.0, 2.0 * k * 30.0 / 10, k * 30.0 + 25, 2.0 * (k * 30.0 + 25) / 10});
    const auto out = merge_segments(in);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_NEAR(out[0].length(), std::hypot(175.0, 35.0), 1e-6);
}

TEST(SegmentMerger, RejectsNegativeTolerancesByName) {
    wvs::SegmentMergerParams p;
    p.max_gap_px = -1;
    try {
        merge_segments({}, p);
        FAIL() << "no error";
    } catch (const wvs::Error& e) {
        EXPECT_NE(std::string(e.what()).find("max_gap_px"), std::string::npos);
    }
}

TEST(SegmentClassifier, SplitsVerticalFromNonVertical) {
    const std::vector<LineSegment> in{{10, 0, 12, 100}, {0, 0, 100, 60}, {0, 0, 5, 100}};
    const auto c = wvs::classify_segments(in, 10.0 * M_PI / 180.0);
    EXPECT_EQ(c.vertical.size(), 2u);
    EXPECT_EQ(c.non_vertical.size(), 1u);
}

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "perception_scene.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/line_segment_detector.hpp"
#include "wheelchair_vs/perception/segment_classifier.hpp"
#include "wheelchair_vs/perception/segment_merger.hpp"
#include "wheelchair_vs/perception/vanishing_point_estimator.hpp"

namespace {

const wvs::CameraModel kCam = wvs::CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);

wvs::VanishingPointMeasurement measure(const cv::Mat& img, wvs::VanishingPointEstimator& est) {
    wvs::LineSegmentDetector lsd;
    const auto segs = wvs::merge_segments(lsd.detect(img));
    const auto c = wvs::classify_segments(segs, 10.0 * M_PI / 180.0);
    return est.measure(c.non_vertical, c.vertical);
}

// Lines radiating from (vu, vv) on a gray background, plus vertical edges.
cv::Mat radiating_lines(double vu, double vv) {
    cv::Mat img(480, 640, CV_8UC1, cv::Scalar(128));
    for (int k = 0; k < 16; ++k) {
        const double a = 2 * M_PI * k / 16 + 0.1;
        const cv::Point2d p1(vu + 60 * std::cos(a), vv + 60 * std::sin(a));
        const cv::Point2d p2(vu + 400 * std::cos(a), vv + 400 * std::sin(a));
        cv::line(img, p1, p2, cv::Scalar(k % 2 ? 30 : 230), 3, cv::LINE_AA);
    }
    for (int u = 40; u < 640; u += 150) cv::line(img, {u, 300}, {u, 470}, cv::Scalar(20), 4);
    return img;
}

}  // namespace

TEST(VanishingPoint, FindsThePointWhereTheNonVerticalLinesMeet) {
    wvs::VanishingPointEstimator est(kCam);
    const double vu = 350.0, vv = 220.0;
    const auto m = measure(radiating_lines(vu, vv), est);
    ASSERT_TRUE(m.found);
    EXPECT_NEAR(kCam.u_of_x(m.x), vu, 1.5);
    EXPECT_NEAR(kCam.v_of_y(m.y), vv, 1.5);
    EXPECT_GT(m.confidence, 0.5);
    EXPECT_GE(m.inliers, 8);
}

TEST(VanishingPoint, MatchesTheExactPointOfARenderedCorridorOverHeadings) {
    for (double yaw : {-0.3, -0.1, 0.0, 0.15, 0.3}) {
        wvs_test::Scene s;
        s.yaw = yaw;
        s.d_left = 0.6;
        s.d_right = 1.2;
        wvs::VanishingPointEstimator est(kCam);
        const auto m = measure(wvs_test::render(kCam, s), est);
        ASSERT_TRUE(m.found) << "yaw " << yaw;
        const Eigen::Vector2d f = wvs_test::exact_vp(s);
        const double err = std::acos(std::min(1.0, m.direction.dot(Eigen::Vector3d(f.x(), f.y(), 1).normalized())));
        EXPECT_LT(err, 0.3 * M_PI / 180.0) << "yaw " << yaw;
    }
}

TEST(VanishingPoint, FindsNothingInAnImageWithoutLines) {
    wvs::VanishingPointEstimator est(kCam);
    const auto m = measure(cv::Mat(480, 640, CV_8UC1, cv::Scalar(100)), est);
    EXPECT_FALSE(m.found);
}

TEST(VanishingPoint, TemporalFilterBlendsWithAlphaF) {
    wvs::VanishingPointParams p;
    p.alpha_f = 0.1;
    wvs::VanishingPointEstimator est(kCam, p);
    wvs::VanishingPointMeasurement m;
    m.found = true;
    m.x = 0.2;
    m.y = -0.1;
    m.confidence = 0.8;
    est.update(m);
    EXPECT_DOUBLE_EQ(est.state().x, 0.2);  // the first measurement initializes
    m.x = 0.3;
    m.y = 0.0;
    const auto& st = est.update(m);
    EXPECT_NEAR(st.x, 0.1 * 0.2 + 0.9 * 0.3, 1e-12);  // f_t = α f_{t-1} + (1 - α) f_measured
    EXPECT_NEAR(st.y, 0.1 * -0.1 + 0.9 * 0.0, 1e-12);
}

TEST(VanishingPoint, ALostFrameIsNotHeldByDefault) {
    wvs::VanishingPointEstimator est(kCam);
    wvs::VanishingPointMeasurement m;
    m.found = true;
    est.update(m);
    ASSERT_TRUE(est.state().valid);
    est.update(wvs::VanishingPointMeasurement{});
    EXPECT_FALSE(est.state().valid);
}

TEST(VanishingPoint, HoldsForTheConfiguredFramesOnly) {
    wvs::VanishingPointParams p;
    p.max_held_frames = 2;
    wvs::VanishingPointEstimator est(kCam, p);
    wvs::VanishingPointMeasurement m;
    m.found = true;
    m.confidence = 1.0;
    est.update(m);
    est.update({});
    EXPECT_TRUE(est.state().valid);
    EXPECT_DOUBLE_EQ(est.state().confidence, 0.5);
    est.update({});
    EXPECT_TRUE(est.state().valid);
    est.update({});
    EXPECT_FALSE(est.state().valid);
}

TEST(VanishingPoint, DoesNotLockOntoAPersonWalkingThroughTheCorridor) {
    // Paper Fig. 5: a tracked corridor, then a "person" (a dense bundle of lines converging elsewhere)
    // covers part of the image; the vanishing point must stay on the corridor.
    wvs_test::Scene s;
    s.d_left = 0.7;
    s.d_right = 1.1;
    const cv::Mat corridor = wvs_test::render(kCam, s);
    wvs::VanishingPointEstimator est(kCam);
    est.update(measure(corridor, est));
    ASSERT_TRUE(est.state().valid);
    const Eigen::Vector2d f = wvs_test::exact_vp(s);
    cv::Mat occluded = corridor.clone();
    // The person: a dark body with striped clothes whose lines converge at (520, 120).
    cv::rectangle(occluded, {380, 120}, {470, 470}, cv::Scalar(60), cv::FILLED);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    for (int k = 0; k < 25; ++k) {
        const cv::Point2d a(380 + 90 * U(rng), 150 + 320 * U(rng));
        const cv::Point2d target(520, 120);
        const cv::Point2d b = a + 0.35 * (target - a);
        cv::line(occluded, a, b, cv::Scalar(k % 2 ? 220 : 0), 3, cv::LINE_AA);
    }
    for (int frame = 0; frame < 5; ++frame) {
        const auto& st = est.update(measure(occluded, est));
        ASSERT_TRUE(st.valid) << "frame " << frame;
        EXPECT_NEAR(kCam.u_of_x(st.x), kCam.u_of_x(f.x()), 4.0) << "frame " << frame;
        EXPECT_NEAR(kCam.v_of_y(st.y), kCam.v_of_y(f.y()), 4.0) << "frame " << frame;
    }
}

TEST(VanishingPoint, RejectsABadAlphaByName) {
    wvs::VanishingPointParams p;
    p.alpha_f = 1.5;
    try {
        wvs::VanishingPointEstimator est(kCam, p);
        FAIL() << "no error";
    } catch (const wvs::Error& e) {
        EXPECT_NE(std::string(e.what()).find("alpha_f"), std::string::npos);
    }
}

TEST(VanishingPoint, TwoLinesCrossingAreNotAVanishingPoint) {
    // Two thick lines crossing: LSD gives several pieces each (both edges, split at the crossing), enough
    // inliers, but only two distinct directions.
    cv::Mat img(480, 640, CV_8UC1, cv::Scalar(128));
    cv::line(img, {40, 60}, {600, 420}, cv::Scalar(20), 4, cv::LINE_AA);
    cv::line(img, {60, 420}, {580, 80}, cv::Scalar(230), 4, cv::LINE_AA);
    wvs::VanishingPointEstimator est(kCam);
    const auto m = measure(img, est);
    EXPECT_LE(m.directions, 2);
    EXPECT_FALSE(m.found);
}

TEST(VanishingPoint, ConfirmationNeedsConsecutiveAgreeingMeasurements) {
    wvs::VanishingPointParams p;
    p.min_confirmed_frames = 2;
    wvs::VanishingPointEstimator est(kCam, p);
    wvs::VanishingPointMeasurement m;
    m.found = true;
    m.x = 0.1;
    est.update(m);
    EXPECT_FALSE(est.state().valid);  // one frame is not enough
    m.x = 0.4;                        // elsewhere: starts over
    est.update(m);
    EXPECT_FALSE(est.state().valid);
    m.x = 0.405;                      // agrees with the previous one (within the gate)
    est.update(m);
    EXPECT_TRUE(est.state().valid);
    EXPECT_DOUBLE_EQ(est.state().x, 0.405);
    est.update({});                   // lost: invalid, and the count starts again
    m.x = 0.4;
    est.update(m);
    EXPECT_FALSE(est.state().valid);
}

// Level-camera prior: with no vertical edges (a turning chair's blur erases them first) a denser bundle of
// lines 16° below the horizon (the floor corner of an end wall) outvotes the corridor's point on the
// horizon; the prior (v = (0, 1, 0), the level mount of eq 1-2) keeps the vote on the horizon.
TEST(VanishingPoint, TheLevelCameraPriorKeepsTheVoteOnTheHorizonWithoutVerticals) {
    auto bundle = [](cv::Mat& img, double vu, double vv, int n, double phase) {
        for (int k = 0; k < n; ++k) {
            const double a = 2 * M_PI * k / n + phase;
            if (std::abs(std::cos(a)) < std::sin(20.0 * M_PI / 180.0)) continue;  // no vertical edges at all
            const cv::Point2d p1(vu + 50 * std::cos(a), vv + 50 * std::sin(a));
            const cv::Point2d p2(vu + 400 * std::cos(a), vv + 400 * std::sin(a));
            cv::line(img, p1, p2, cv::Scalar(k % 2 ? 30 : 230), 3, cv::LINE_AA);
        }
    };
    cv::Mat img(480, 640, CV_8UC1, cv::Scalar(128));
    const double horizon_v = kCam.v_of_y(0.0), true_u = 430.0, corner_u = 200.0, corner_v = horizon_v + 100.0;
    bundle(img, true_u, horizon_v, 8, 0.2);
    bundle(img, corner_u, corner_v, 20, 0.05);
    for (const bool prior : {false, true}) {
        wvs::VanishingPointParams p;
        p.level_camera_prior = prior;
        wvs::VanishingPointEstimator est(kCam, p);
        const auto m = measure(img, est);
        ASSERT_TRUE(m.found) << "prior " << prior;
        EXPECT_FALSE(m.vertical_found);
        const double u = kCam.u_of_x(m.x), v = kCam.v_of_y(m.y);
        if (prior) {
            EXPECT_NEAR(u, true_u, 3.0);
            EXPECT_NEAR(v, horizon_v, 3.0);
        } else {
            EXPECT_NEAR(u, corner_u, 3.0) << "without the prior the denser corner wins";
            EXPECT_NEAR(v, corner_v, 3.0);
        }
    }
}

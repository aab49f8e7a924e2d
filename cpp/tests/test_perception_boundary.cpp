#include <gtest/gtest.h>

#include <cmath>

#include "perception_scene.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/boundary_detector.hpp"
#include "wheelchair_vs/perception/feature_extractor.hpp"
#include "wheelchair_vs/perception/floor_end_detector.hpp"

namespace {

const wvs::CameraModel kCam = wvs::CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);

wvs::CorridorFeatures features_of(const wvs_test::Scene& s) {
    wvs::FeatureParams p;
    p.camera_height = s.h;
    p.corridor_width = s.d_left + s.d_right;
    wvs::FeatureExtractor ex(kCam, p);
    return ex.extract(wvs_test::render(kCam, s));
}

}  // namespace

TEST(BoundaryDetector, PicksTheLineThroughTheVanishingPointAndTheVerticalFeet) {
    // Two candidates through the vanishing point on the left: the one with door-frame feet wins over a
    // longer one with none.
    const double vu = 320, vv = 200;
    std::vector<wvs::LineSegment> cands{{vu - 20, vv + 20, vu - 200, vv + 200},  // 45°, feet on it
                                        {vu - 10, vv + 20, vu - 150, vv + 300}}; // steeper, longer, no feet
    std::vector<wvs::LineSegment> vertical;
    for (double t : {80.0, 130.0, 170.0}) vertical.push_back({vu - t, vv + t - 120, vu - t, vv + t});
    const auto b = wvs::detect_boundaries(cands, vertical, vu, vv, kCam);
    ASSERT_TRUE(b.left.found);
    EXPECT_FALSE(b.right.found);
    EXPECT_EQ(b.left.feet, 3);
    // direction (-1, 1) in pixels: θ = atan2(1/fx, 1/fy) = 45° (fx = fy)
    EXPECT_NEAR(b.left.theta, M_PI / 4, 1e-6);
}

TEST(BoundaryDetector, IgnoresLinesThatMissTheVanishingPoint) {
    std::vector<wvs::LineSegment> cands{{300, 250, 100, 450}};  // its line passes 20+ px from (320, 200)
    const auto b = wvs::detect_boundaries(cands, {}, 320, 200, kCam);
    EXPECT_FALSE(b.left.found);
    EXPECT_FALSE(b.right.found);
}

TEST(BoundaryDetector, FeaturesMatchTheExactGeometryOverLateralPositionsAndHeadings) {
    // Sweep: lateral position (distance to the left wall) and heading; corridor 1.8 m, h = 0.8 m.
    for (double dl : {0.6, 0.9, 1.2}) {
        for (double yaw : {-0.15, 0.0, 0.15}) {
            wvs_test::Scene s;
            s.d_left = dl;
            s.d_right = 1.8 - dl;
            s.yaw = yaw;
            const auto f = features_of(s);
            ASSERT_TRUE(f.valid_vp) << dl << " " << yaw;
            ASSERT_TRUE(f.valid_left && f.valid_right) << dl << " " << yaw;
            const Eigen::Vector2d vp = wvs_test::exact_vp(s);
            const double tl = std::tan(wvs_test::exact_theta(s, -s.d_left));
            const double tr = std::tan(wvs_test::exact_theta(s, s.d_right));
            const double theta_m = std::atan(0.5 * (tl + tr));  // eq (5)
            EXPECT_NEAR(f.x_f, vp.x(), 0.004) << dl << " " << yaw;
            EXPECT_NEAR(f.theta_m, theta_m, 0.01) << dl << " " << yaw;
            EXPECT_NEAR(f.rho_m, f.x_f * std::cos(f.theta_m) + f.y_f * std::sin(f.theta_m), 1e-12);  // eq (4)
            if (yaw == 0.0) {
                EXPECT_NEAR(f.width_m, 1.8, 0.05) << dl;  // h |tan θ_l - tan θ_r|
            }
            EXPECT_FALSE(f.theta_m_from_width);
        }
    }
}

TEST(BoundaryDetector, TurnedTowardsAWallReportsTheOneVisibleSideAndStillGivesThetaM) {
    // Turned 43° towards the left wall (85° lens): the vanishing point leaves the image on the right and the
    // right boundary with it; only the left one is visible. (46° was used before the integrity checks: its
    // vanishing point is 6 % of the width outside the image, beyond the 5 % of corridor_check.hpp, so that
    // frame is now not_a_corridor; test_perception_integrity.cpp checks it.)
    wvs_test::Scene s;
    s.d_left = 0.5;
    s.d_right = 1.3;
    s.yaw = -0.75;
    const auto f = features_of(s);
    ASSERT_TRUE(f.valid_vp);
    EXPECT_GT(f.vp_u, kCam.width);
    EXPECT_TRUE(f.valid_left);
    EXPECT_FALSE(f.valid_right);
    EXPECT_TRUE(f.valid()) << f.check_reason << " vp_u " << f.vp_u;
    EXPECT_TRUE(f.theta_m_from_width);
    EXPECT_TRUE(std::isnan(f.width_m));
    const double tl = std::tan(wvs_test::exact_theta(s, -s.d_left));
    const double tr = std::tan(wvs_test::exact_theta(s, s.d_right));
    EXPECT_NEAR(f.theta_l, std::atan(tl), 0.01);
    EXPECT_NEAR(f.theta_m, std::atan(0.5 * (tl + tr)), 0.01);  // the right one inferred from W
}

TEST(BoundaryDetector, TakesTheFloorEdgeOfADarkSkirtingNotItsTop) {
    wvs_test::Scene s;
    s.d_left = 0.7;
    s.d_right = 1.1;
    s.skirting = 0.1;
    wvs::FeatureParams p;
    p.camera_height = s.h;
    p.corridor_width = 1.8;
    wvs::FeatureExtractor ex(kCam, p);
    wvs::FeatureDetails det;
    const auto f = ex.extract(wvs_test::render(kCam, s), nullptr, &det);
    ASSERT_TRUE(f.valid_left && f.valid_right);
    EXPECT_TRUE(det.boundaries.left.skirting_corrected || det.boundaries.right.skirting_corrected);
    // the floor line X = -d_left, not the skirting's top (tan θ = d_left / (h - 0.1))
    EXPECT_NEAR(f.theta_l, wvs_test::exact_theta(s, -s.d_left), 0.01);
    EXPECT_NEAR(f.theta_r, wvs_test::exact_theta(s, s.d_right), 0.01);
    EXPECT_NEAR(f.width_m, 1.8, 0.05);
}

TEST(FloorEnd, FindsTheBaseOfTheWallClosingTheCorridor) {
    wvs_test::Scene s;
    s.d_left = 0.8;
    s.d_right = 1.0;
    s.end_z = 6.0;
    const auto f = features_of(s);
    ASSERT_TRUE(f.valid());
    EXPECT_NEAR(f.floor_end_v, kCam.v_of_y(s.h / s.end_z), 2.0);  // the end wall meets the floor at y = h / Z
}

TEST(FloorEnd, IsAbsentInAnOpenCorridor) {
    wvs_test::Scene s;
    const auto f = features_of(s);
    ASSERT_TRUE(f.valid());
    EXPECT_TRUE(std::isnan(f.floor_end_v));
}

TEST(FloorEnd, ALineAcrossTheFloorWithFloorOnBothSidesIsNotTheEnd) {
    // Two boundaries through (320, 200); a horizontal joint across the floor at v = 400, uniform floor around.
    cv::Mat gray(480, 640, CV_8UC1, cv::Scalar(90));
    wvs::Boundaries b;
    b.left.found = b.right.found = true;
    b.left.segment = {320, 200, 40, 479};
    b.right.segment = {320, 200, 600, 479};
    const std::vector<wvs::LineSegment> joint{{130, 400, 510, 400}};
    EXPECT_TRUE(std::isnan(wvs::detect_floor_end(joint, 320, 200, b, kCam, {}, &gray)));
    // A wall standing above it (darker) makes it the end of the floor.
    gray(cv::Rect(0, 0, 640, 400)).setTo(30);
    EXPECT_NEAR(wvs::detect_floor_end(joint, 320, 200, b, kCam, {}, &gray), 400.0, 1e-9);
}

TEST(BoundaryDetector, HysteresisKeepsTheLastFramesLineUnlessAnotherClearlyWins) {
    // BoundaryParams::hold_gain: two floor-parallel candidates on the left, no feet, so scored by length / 100 px:
    // A 2.83, B 1.57, 4.6° apart. Alone A wins; with the last frame's boundary on B and hold_gain 3 (σ 1.5°),
    // B scores 1.57 (1 + 3) = 6.3 against A's 2.83 (1 + 3 e^(-½ (4.6/1.5)²)) = 2.9 and wins; with hold_gain 0,
    // or the last boundary 10° away from both, A wins.
    const double vu = 320, vv = 200;
    const wvs::LineSegment A{vu - 20, vv + 20, vu - 220, vv + 220};   // 45°, 283 px
    const wvs::LineSegment B{vu - 17, vv + 20, vu - 119, vv + 140};   // 40.4° from the v axis, 157 px
    const std::vector<wvs::LineSegment> cands{A, B};
    auto left_phi_deg = [&](const wvs::Boundaries& b) {
        const double du = b.left.segment[2] - b.left.segment[0], dv = b.left.segment[3] - b.left.segment[1];
        return std::atan2(std::abs(du), dv) * 180.0 / M_PI;
    };
    wvs::BoundaryParams p;
    EXPECT_EQ(p.hold_gain, 3.0) << "the default: the hysteresis is on";
    p.hold_gain = 0.0;
    const auto alone = wvs::detect_boundaries(cands, {}, vu, vv, kCam, p);
    ASSERT_TRUE(alone.left.found);
    EXPECT_NEAR(left_phi_deg(wvs::detect_boundaries(cands, {}, vu, vv, kCam, wvs::BoundaryParams{})), 45.0, 0.1)
        << "no last frame (a first frame, or after a reset): the default hysteresis changes nothing";
    EXPECT_NEAR(left_phi_deg(alone), 45.0, 0.1);
    wvs::Boundaries last;
    last.left.found = true;
    const double phi_b = std::atan2(119.0 - 17.0, 140.0 - 20.0);  // B's direction from the point
    last.left.segment = {vu, vv, vu - 300.0 * std::sin(phi_b), vv + 300.0 * std::cos(phi_b)};
    EXPECT_NEAR(left_phi_deg(wvs::detect_boundaries(cands, {}, vu, vv, kCam, p, nullptr, &last)), 45.0, 0.1)
        << "hold_gain 0: no hysteresis";
    p.hold_gain = 3.0;
    EXPECT_NEAR(left_phi_deg(wvs::detect_boundaries(cands, {}, vu, vv, kCam, p, nullptr, &last)),
                phi_b * 180.0 / M_PI, 0.1);
    wvs::Boundaries far = last;
    const double phi_far = phi_b - 10.0 * M_PI / 180.0;
    far.left.segment = {vu, vv, vu - 300.0 * std::sin(phi_far), vv + 300.0 * std::cos(phi_far)};
    EXPECT_NEAR(left_phi_deg(wvs::detect_boundaries(cands, {}, vu, vv, kCam, p, nullptr, &far)), 45.0, 0.1);
    wvs::BoundaryParams bad;
    bad.hold_gain = -1.0;
    EXPECT_THROW(bad.validate(), wvs::Error);
    bad.hold_gain = 1.0;
    bad.hold_sigma_rad = 0.0;
    EXPECT_THROW(bad.validate(), wvs::Error);
}

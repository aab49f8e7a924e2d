// Integrity checks of the corridor features (corridor_check.hpp, manhattan_horizon.hpp) on rendered scenes:
// each status triggered by a scene that shows it, and the corridor ahead staying valid.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "perception_scene.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/corridor_check.hpp"
#include "wheelchair_vs/perception/feature_extractor.hpp"
#include "wheelchair_vs/perception/manhattan_horizon.hpp"
#include "wheelchair_vs/pipeline.hpp"

namespace {

const wvs::CameraModel kCam = wvs::CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);

wvs::CorridorFeatures features_of(const wvs_test::Scene& s, double known_width) {
    wvs::FeatureParams p;
    p.camera_height = s.h;
    p.corridor_width = known_width;
    wvs::FeatureExtractor ex(kCam, p);
    return ex.extract(wvs_test::render(kCam, s));
}

double deg(double rad) { return rad * 180.0 / M_PI; }

}  // namespace

TEST(CorridorIntegrity, ACorridorAheadPassesWithItsForwardAxisFoundOverTheWholeHorizon) {
    for (double yaw : {-0.3, 0.0, 0.2}) {
        wvs_test::Scene s;
        s.yaw = yaw;
        const auto f = features_of(s, s.d_left + s.d_right);
        ASSERT_TRUE(f.valid_vp) << yaw;
        EXPECT_EQ(f.check, wvs::CorridorCheck::Passed) << yaw << ": " << f.check_reason;
        EXPECT_TRUE(f.valid()) << yaw;
        EXPECT_LT(deg(f.forward_agreement_rad), 1.0) << yaw;
        EXPECT_GT(f.confidence, 0.5) << yaw;
        // The forward axis projects where the corridor's vanishing point is.
        EXPECT_NEAR(f.forward_u, kCam.u_of_x(wvs_test::exact_vp(s).x()), 6.0) << yaw;
    }
}

TEST(CorridorIntegrity, TurnedBeyondTheFieldOfViewIsNotACorridor) {
    // 46° and 49° towards the left wall with an 85° lens: the corridor's vanishing point is 41 and 78 px
    // outside the image, inside the vote's window (25 %) but beyond the check's margin (5 %, 32 px). Past 45°
    // the corridor is the scene's direction farther from the optical axis: its lateral one.
    for (double yaw : {-0.8, -0.85}) {
        wvs_test::Scene s;
        s.d_left = 0.5;
        s.d_right = 1.3;
        s.yaw = yaw;
        const auto f = features_of(s, s.d_left + s.d_right);
        ASSERT_TRUE(std::isfinite(f.vp_u)) << yaw << ": the measured point is kept for display";
        EXPECT_FALSE(f.valid_vp) << yaw << ": but it is not a corridor's vanishing point";
        EXPECT_GT(f.vp_u, kCam.width + 0.05 * kCam.width) << yaw;
        EXPECT_EQ(f.check, wvs::CorridorCheck::NotACorridor) << yaw << ": " << f.check_reason;
        EXPECT_FALSE(f.valid()) << yaw;
        EXPECT_NE(f.check_reason.find("to the side"), std::string::npos) << f.check_reason;
        EXPECT_EQ(f.confidence, 0.0);
        EXPECT_TRUE(f.valid_left) << "the boundary is still drawn";
    }
}

TEST(CorridorIntegrity, ThePipelineStopsWithTheReasonWhenTheChecksFail) {
    wvs_test::Scene s;
    s.yaw = -0.96;
    wvs::ControlParams c;
    c.mount.h = s.h;
    c.corridor_width = s.d_left + s.d_right;
    wvs::Pipeline pipe(kCam, c);
    cv::Mat img = wvs_test::render(kCam, s);
    const auto r = pipe.step(img, 0.0, 0.5, 0.1);
    EXPECT_EQ(r.status, wvs::PipelineStatus::NotACorridor);
    EXPECT_STREQ(wvs::to_string(r.status), "not_a_corridor");
    EXPECT_NE(r.message.find("features not valid"), std::string::npos) << r.message;
    EXPECT_EQ(r.control.u, 0.0);
    EXPECT_EQ(r.control.omega, 0.0);
}

TEST(CorridorIntegrity, AWidthOtherThanTheKnownOneIsInconsistent) {
    wvs_test::Scene s;  // 1.8 m wide, camera 0.8 m high
    const auto ok = features_of(s, 1.8);
    EXPECT_EQ(ok.check, wvs::CorridorCheck::Passed) << ok.check_reason;
    EXPECT_NEAR(ok.width_m, 1.8, 0.1);
    const auto wide = features_of(s, 4.0);  // told 4 m: the boundaries say 1.8 m
    EXPECT_EQ(wide.check, wvs::CorridorCheck::InconsistentWidth) << wide.check_reason;
    EXPECT_FALSE(wide.valid());
    EXPECT_TRUE(wide.valid_vp);
    EXPECT_FALSE(wide.valid_left || wide.valid_right) << "the boundaries are what disagrees";
    EXPECT_NE(wide.check_reason.find("1.8"), std::string::npos) << wide.check_reason;
}

TEST(CorridorIntegrity, WidthFromTheBoundaryAnglesAndTheCameraHeight) {
    // Aligned camera (x_f = 0), h = 0.8 m: walls at X = -0.9 and +0.9 m have tan θ = -X / h.
    wvs::CorridorCheckParams p;
    const double h = 0.8, tl = std::atan(0.9 / h), tr = std::atan(-0.9 / h);
    EXPECT_EQ(wvs::check_corridor_width(0.0, tl, tr, h, 1.8, p).check, wvs::CorridorCheck::Passed);
    EXPECT_EQ(wvs::check_corridor_width(0.0, tl, tr, h, 4.0, p).check, wvs::CorridorCheck::InconsistentWidth);
    // Turned by ψ (x_f = tan ψ): tan θ = -X / (h cos ψ), so the same walls still give 1.8 m.
    const double psi = 0.3, c = std::cos(psi);
    EXPECT_EQ(wvs::check_corridor_width(std::tan(psi), std::atan(0.9 / (h * c)), std::atan(-0.9 / (h * c)), h, 1.8, p)
                  .check,
              wvs::CorridorCheck::Passed);
    // One boundary: a wall 3.5 m to the side cannot bound a 1.8 m corridor the chair is in.
    const auto far = wvs::check_corridor_width(0.0, std::atan(3.5 / h), NAN, h, 1.8, p);
    EXPECT_EQ(far.check, wvs::CorridorCheck::InconsistentWidth);
    EXPECT_NE(far.reason.find("left"), std::string::npos) << far.reason;
    p.width_tolerance = 0.0;  // unknown geometry: no width check
    EXPECT_EQ(wvs::check_corridor_width(0.0, tl, tr, h, 4.0, p).check, wvs::CorridorCheck::Passed);
}

TEST(CorridorIntegrity, TheLateralDirectionIsNamedAsSuch) {
    wvs::ManhattanHorizon h;
    h.found = true;
    h.forward_azimuth = 0.1;
    h.forward = Eigen::Vector3d(std::sin(0.1), 0, std::cos(0.1));
    h.lateral = Eigen::Vector3d(std::cos(0.1), 0, -std::sin(0.1));
    const wvs::CorridorCheckParams p;
    const auto v = wvs::check_forward_direction(h.lateral, h, kCam, p);
    EXPECT_EQ(v.check, wvs::CorridorCheck::NotACorridor);
    EXPECT_NE(v.reason.find("lateral"), std::string::npos) << v.reason;
    EXPECT_EQ(wvs::check_forward_direction(h.forward, h, kCam, p).check, wvs::CorridorCheck::Passed);
    // The forward axis 60° to the side: out of view, whatever was measured.
    h.forward_azimuth = 1.05;
    h.forward = Eigen::Vector3d(std::sin(1.05), 0, std::cos(1.05));
    const auto out = wvs::check_forward_direction(h.forward, h, kCam, p);
    EXPECT_EQ(out.check, wvs::CorridorCheck::NotACorridor);
    EXPECT_NE(out.reason.find("outside the view"), std::string::npos) << out.reason;
}

TEST(CorridorIntegrity, ManhattanHorizonPairsTheTwoHorizontalDirections) {
    // Segments towards two perpendicular horizontal directions (azimuths 20° and -70°) on a level camera.
    std::vector<wvs::LineSegment> segs;
    auto towards = [&](double az, double x0, double y0) {
        const Eigen::Vector3d d(std::sin(az), 0, std::cos(az));
        const Eigen::Vector3d p0(x0, y0, 3.0);
        const Eigen::Vector3d a = p0, b = p0 + 1.5 * d;
        segs.push_back({kCam.u_of_x(a.x() / a.z()), kCam.v_of_y(a.y() / a.z()), kCam.u_of_x(b.x() / b.z()),
                        kCam.v_of_y(b.y() / b.z())});
    };
    for (double y : {-1.0, -0.5, 0.6, 1.2, 1.5, -1.3}) towards(20.0 * M_PI / 180.0, -0.5, y);
    for (double y : {-0.8, 0.9}) towards(-70.0 * M_PI / 180.0, 0.4, y);
    const auto h = wvs::estimate_manhattan_horizon(segs, Eigen::Vector3d(0, 1, 0), kCam);
    ASSERT_TRUE(h.found);
    EXPECT_NEAR(deg(h.forward_azimuth), 20.0, 0.5);
    EXPECT_GT(h.forward_support, h.lateral_support);
    EXPECT_GT(h.lateral_support, 0.0);
}

namespace {

// Segments on a level camera towards the horizontal direction at azimuth az (0: straight ahead, > 0 right),
// one per height y, each 1.5 m long from (x0, y, 3 m).
void add_towards(std::vector<wvs::LineSegment>* segs, double az, double x0, std::initializer_list<double> ys) {
    const Eigen::Vector3d d(std::sin(az), 0, std::cos(az));
    for (double y : ys) {
        const Eigen::Vector3d a(x0, y, 3.0), b = a + 1.5 * d;
        segs->push_back({kCam.u_of_x(a.x() / a.z()), kCam.v_of_y(a.y() / a.z()), kCam.u_of_x(b.x() / b.z()),
                         kCam.v_of_y(b.y() / b.z())});
    }
}

double total_length(const std::vector<wvs::LineSegment>& segs, size_t from, size_t to) {
    double s = 0.0;
    for (size_t i = from; i < to; ++i) s += segs[i].length();
    return s;
}

}  // namespace

TEST(CorridorIntegrity, TwoManhattanFramesVotedAlikeAreAmbiguousAndNotACorridor) {
    // Frame A: axes at 10.2° and -79.8°; frame B: 44.2° and -45.8° (a building corner seen diagonally), 34°
    // from A. (Azimuths off the 0.5° bins' edges, so that each pencil votes in one bin.)
    std::vector<wvs::LineSegment> segs;
    add_towards(&segs, 10.2 * M_PI / 180.0, -0.5, {-1.0, -0.5, 0.6, 1.2, -1.3, -0.2, 0.9, 1.5});
    const size_t a_end = segs.size();
    add_towards(&segs, 44.2 * M_PI / 180.0, 0.3, {-1.1, -0.4, 0.7});
    add_towards(&segs, -45.8 * M_PI / 180.0, -0.3, {-0.9, 1.0});
    const size_t b_end = segs.size();
    const auto h = wvs::estimate_manhattan_horizon(segs, Eigen::Vector3d(0, 1, 0), kCam);
    ASSERT_TRUE(h.found);
    // Independent count: each frame's score is the length of its segments over the voting length (every
    // segment votes: none lies along the horizon), less what the 5-tap smoothing spreads out of its peak bin.
    const double la = total_length(segs, 0, a_end), lb = total_length(segs, a_end, b_end);
    const double best = std::max(la, lb), other = std::min(la, lb);
    EXPECT_NEAR(h.voting_length, la + lb, 1e-6 * (la + lb));
    EXPECT_NEAR(h.rival_score / h.frame_score, other / best, 0.15) << la << " " << lb;
    EXPECT_DOUBLE_EQ(h.rival_ratio(), h.rival_score / h.frame_score);
    EXPECT_NEAR(std::abs(std::remainder(h.rival_azimuth - h.forward_azimuth, M_PI / 2)), 34.0 * M_PI / 180.0,
                1.0 * M_PI / 180.0);
    ASSERT_GT(h.rival_score, 0.6 * h.frame_score) << "the scene is built to be ambiguous";
    wvs::CorridorCheckParams p;
    const Eigen::Vector3d ahead = h.forward;  // even the frame's own forward axis is not trusted
    const auto v = wvs::check_forward_direction(ahead, h, kCam, p);
    EXPECT_EQ(v.check, wvs::CorridorCheck::NotACorridor);
    EXPECT_NE(v.reason.find("ambiguous"), std::string::npos) << v.reason;
    EXPECT_NE(v.reason.find("34 deg"), std::string::npos) << v.reason;
    // max_rival_ratio 1: never ambiguous (a rival never outscores the best frame).
    p.max_rival_ratio = 1.0;
    EXPECT_EQ(wvs::check_forward_direction(ahead, h, kCam, p).check, wvs::CorridorCheck::Passed)
        << wvs::check_forward_direction(ahead, h, kCam, p).reason;
    p.max_rival_ratio = 1.5;
    EXPECT_THROW(p.validate(), wvs::Error);
}

TEST(CorridorIntegrity, ADominantFrameWithAWeakRivalPasses) {
    // The corridor's frame (0° / 90°) and a few clutter lines at 30° / -60°: rival well below 0.6.
    std::vector<wvs::LineSegment> segs;
    add_towards(&segs, 0.0, -0.5, {-1.2, -0.8, -0.4, 0.5, 0.9, 1.3});
    add_towards(&segs, 0.0, 0.5, {-1.0, 0.7});
    add_towards(&segs, 30.0 * M_PI / 180.0, 0.2, {0.3});
    const auto h = wvs::estimate_manhattan_horizon(segs, Eigen::Vector3d(0, 1, 0), kCam);
    ASSERT_TRUE(h.found);
    EXPECT_LT(h.rival_score, 0.3 * h.frame_score);
    EXPECT_EQ(wvs::check_forward_direction(h.forward, h, kCam, wvs::CorridorCheckParams{}).check,
              wvs::CorridorCheck::Passed);
    // Shoulders of the frame's own peak are no rival: a second pencil 5° from the first (inside the 20° gap).
    add_towards(&segs, 5.0 * M_PI / 180.0, -0.4, {-1.1, -0.6, 0.6, 1.1, 1.4, -0.2});
    const auto h2 = wvs::estimate_manhattan_horizon(segs, Eigen::Vector3d(0, 1, 0), kCam);
    EXPECT_LT(h2.rival_score, 0.3 * h2.frame_score);
    EXPECT_EQ(wvs::check_forward_direction(h2.forward, h2, kCam, wvs::CorridorCheckParams{}).check,
              wvs::CorridorCheck::Passed);
}

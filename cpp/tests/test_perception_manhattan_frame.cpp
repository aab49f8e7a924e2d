#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/manhattan_frame.hpp"
#include "wheelchair_vs/perception/segment_classifier.hpp"
#include "wheelchair_vs/perception/vanishing_point_estimator.hpp"

namespace {

// YUD's camera (640x480, f = 675 px).
wvs::CameraModel yud_camera() {
    wvs::CameraModel c;
    c.fx = c.fy = 674.918;
    c.cx = 307.551;
    c.cy = 251.454;
    return c;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / M_PI;
}

// A Manhattan scene seen by a camera turned by yaw, pitch, roll: R's columns are the scene's lateral,
// vertical and forward directions in the camera frame.
Eigen::Matrix3d scene_rotation(double yaw_deg, double pitch_deg, double roll_deg) {
    const double k = M_PI / 180.0;
    return (Eigen::AngleAxisd(roll_deg * k, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch_deg * k, Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(yaw_deg * k, Eigen::Vector3d::UnitY()))
        .toRotationMatrix();
}

// Segments of the three directions (count each: lateral, vertical, forward) with their midpoints uniform in
// the image, lengths 15 px + an exponential of mean `mean_extra_px` (at most 300 px; YUD's merged segments:
// quartiles 23 / 33 / 58 px), each extremity moved by Gaussian noise of sigma_px; plus `clutter` random
// segments of 30-90 px.
std::vector<wvs::LineSegment> manhattan_segments(const wvs::CameraModel& cam, const Eigen::Matrix3d& R,
                                                 const int count[3], int clutter, double sigma_px,
                                                 std::mt19937& rng, double mean_extra_px = 40.0) {
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::exponential_distribution<double> E(1.0);
    std::normal_distribution<double> noise(0.0, sigma_px);
    std::vector<wvs::LineSegment> out;
    for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d d = R.col(k);
        for (int i = 0; i < count[k]; ++i) {
            const double u = 20 + U(rng) * (cam.width - 40), v = 20 + U(rng) * (cam.height - 40);
            const Eigen::Vector3d p(cam.x_of_u(u), cam.y_of_v(v), 1.0);
            // Image direction towards the vanishing point of d: the derivative of the projection of p + t d.
            double du = cam.fx * (d.x() - p.x() * d.z()), dv = cam.fy * (d.y() - p.y() * d.z());
            const double n = std::hypot(du, dv);
            du /= n;
            dv /= n;
            const double half = 0.5 * std::min(300.0, 15.0 + mean_extra_px * E(rng));
            out.push_back({u - half * du + noise(rng), v - half * dv + noise(rng), u + half * du + noise(rng),
                           v + half * dv + noise(rng)});
        }
    }
    for (int i = 0; i < clutter; ++i) {
        const double u = U(rng) * cam.width, v = U(rng) * cam.height, a = U(rng) * M_PI, half = 15 + U(rng) * 30;
        out.push_back({u - half * std::cos(a), v - half * std::sin(a), u + half * std::cos(a), v + half * std::sin(a)});
    }
    return out;
}

}  // namespace

TEST(ManhattanFrame, RecoversTheExactFrameFromNoiseFreeLines) {
    const wvs::CameraModel cam = yud_camera();
    const Eigen::Matrix3d R = scene_rotation(6.0, -3.0, 1.5);
    std::mt19937 rng(3);
    const int count[3] = {10, 20, 8};
    const auto segs = manhattan_segments(cam, R, count, 0, 0.0, rng);
    // Started about 0.6° off on the forward axis and 1° off on the vertical one (inside their bands).
    const Eigen::Vector3d f0 = scene_rotation(6.5, -2.7, 1.5).col(2);
    const Eigen::Vector3d v0 = scene_rotation(6.0, -4.0, 1.5).col(1);
    const wvs::ManhattanFrame fr = wvs::refine_manhattan_frame(segs, cam, f0, v0);
    ASSERT_TRUE(fr.found);
    EXPECT_LT(angle_deg(fr.forward, R.col(2)), 1e-3);
    EXPECT_LT(angle_deg(fr.vertical, R.col(1)), 1e-3);
    EXPECT_LT(angle_deg(fr.lateral, R.col(0)), 1e-3);
    EXPECT_NEAR(fr.forward.dot(fr.vertical), 0.0, 1e-12);
    EXPECT_EQ(fr.forward_inliers, 8);
    EXPECT_EQ(fr.vertical_inliers, 20);
    EXPECT_EQ(fr.lateral_inliers, 10);
}

namespace {

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

// Forward errors [deg] of the estimator without and with the frame refinement over `trials` random scenes:
// `count` segments per axis, and `biased` more lines converging to a point `bias_deg` above the forward one
// (a structure that is not Manhattan: a ramp, a railing, stair nosings seen near the vanishing point).
void forward_errors(int trials, const int count[3], int biased, double bias_deg, std::vector<double>& alone,
                    std::vector<double>& joint, unsigned seed) {
    const wvs::CameraModel cam = yud_camera();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    wvs::VanishingPointParams pa;
    pa.frame.enabled = false;
    const wvs::VanishingPointEstimator est_alone(cam, pa), est_joint(cam);  // the default: refinement on
    for (int trial = 0; trial < trials; ++trial) {
        const double yaw = 10.0 * U(rng), pitch = 4.0 * U(rng), roll = 2.0 * U(rng);
        const Eigen::Matrix3d R = scene_rotation(yaw, pitch, roll);
        auto segs = manhattan_segments(cam, R, count, 40, 1.0, rng);
        const int extra[3] = {0, 0, biased};
        const auto b = manhattan_segments(cam, scene_rotation(yaw, pitch + bias_deg, roll), extra, 0, 1.0, rng);
        segs.insert(segs.end(), b.begin(), b.end());
        const auto c = wvs::classify_segments(segs, 10.0 * M_PI / 180.0);
        const auto ma = est_alone.measure(c.non_vertical, c.vertical);
        const auto mj = est_joint.measure(c.non_vertical, c.vertical);
        ASSERT_TRUE(ma.found && mj.found) << "trial " << trial;
        EXPECT_LT(angle_deg(mj.vote_direction, ma.direction), 1e-9) << "the vote's point is the same";
        alone.push_back(angle_deg(ma.direction, R.col(2)));
        joint.push_back(angle_deg(mj.direction, R.col(2)));
    }
}

}  // namespace

// Independent checks on synthetic Manhattan scenes with YUD's counts of segments per photograph (about 90
// vertical, 37 through the forward point, 30 lateral; 40 clutter), extremities with 1 px of noise.
TEST(ManhattanFrame, IsNoWorseThanTheVoteAloneOnNoisyLines) {
    const int count[3] = {30, 90, 37};
    std::vector<double> alone, joint;
    forward_errors(40, count, 0, 0.0, alone, joint, 11);
    EXPECT_LT(median(joint), 1.1 * median(alone)) << "median " << median(joint) << " vs " << median(alone);
    EXPECT_LT(median(joint), 0.25);
}

TEST(ManhattanFrame, HoldsTheForwardPointAgainstABiasedGroupOfLines) {
    // 10 of the 37 lines meet 1° above the forward point: the vote refined alone is pulled up; the vertical
    // and lateral lines, through the frame's orthogonality, hold the joint estimate's elevation.
    const int count[3] = {30, 90, 27};
    std::vector<double> alone, joint;
    forward_errors(40, count, 10, 1.0, alone, joint, 13);
    // Measured (seed 13): median 0.30° against 0.34°: the vertical lines' hold on the elevation is weak in
    // this scene (short, noisy verticals); on YUD the joint refinement gained more (docs/perception-integrity.md).
    EXPECT_LT(median(joint), median(alone)) << "median " << median(joint) << " vs " << median(alone);
    double sj = 0, sa = 0;
    for (size_t k = 0; k < joint.size(); ++k) {
        sj += joint[k];
        sa += alone[k];
    }
    EXPECT_LT(sj, sa) << "sum " << sj << " vs " << sa;
}

TEST(ManhattanFrame, DoesNotRefineAPairFarFromPerpendicular) {
    const wvs::CameraModel cam = yud_camera();
    const Eigen::Matrix3d R = scene_rotation(0.0, 0.0, 0.0);
    std::mt19937 rng(5);
    const int count[3] = {10, 20, 8};
    const auto segs = manhattan_segments(cam, R, count, 0, 0.0, rng);
    // A "vertical" 5° from perpendicular to the forward axis (max_skew_rad is 3°).
    const Eigen::Vector3d v0 = scene_rotation(0.0, 5.0, 0.0).col(1);
    EXPECT_FALSE(wvs::refine_manhattan_frame(segs, cam, R.col(2), v0).found);
    EXPECT_TRUE(wvs::refine_manhattan_frame(segs, cam, R.col(2), R.col(1)).found);
}

TEST(ManhattanFrame, NeedsVerticalAndForwardSegments) {
    const wvs::CameraModel cam = yud_camera();
    const Eigen::Matrix3d R = scene_rotation(3.0, 1.0, 0.0);
    std::mt19937 rng(7);
    const int no_vertical[3] = {10, 0, 8};
    EXPECT_FALSE(wvs::refine_manhattan_frame(manhattan_segments(cam, R, no_vertical, 0, 0.0, rng), cam, R.col(2),
                                             R.col(1))
                     .found);
    const int two_forward[3] = {10, 20, 2};
    EXPECT_FALSE(wvs::refine_manhattan_frame(manhattan_segments(cam, R, two_forward, 0, 0.0, rng), cam, R.col(2),
                                             R.col(1))
                     .found);
}

TEST(ManhattanFrame, RejectsABadBandByName) {
    wvs::ManhattanFrameParams p;
    p.forward_band_rad = 0.0;
    try {
        p.validate();
        FAIL() << "expected wvs::Error";
    } catch (const wvs::Error& e) {
        EXPECT_NE(std::string(e.what()).find("forward_band_rad"), std::string::npos);
    }
}

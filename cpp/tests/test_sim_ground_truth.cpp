// Ground-truth features against a numeric projection of the 3-D corridor lines.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "wheelchair_vs/sim/ground_truth_features.hpp"

using namespace wvs;
using namespace wvs::sim;

namespace {

// Normal angle θ (cos θ >= 0) and ρ of the image line through the projections of two 3-D points.
void project_line(const CameraPose& pose, const Eigen::Vector3d& P1, const Eigen::Vector3d& P2, double* theta,
                  double* rho) {
    const Eigen::Vector3d a = pose.world_R_cam.transpose() * (P1 - pose.position);
    const Eigen::Vector3d b = pose.world_R_cam.transpose() * (P2 - pose.position);
    Eigen::Vector3d n = a.cross(b);  // n . (x, y, 1) = 0 for every image point of the line
    if (n.x() < 0) n = -n;
    const double s = std::hypot(n.x(), n.y());
    *theta = std::atan2(n.y() / s, n.x() / s);
    *rho = -n.z() / s;
}

Eigen::Vector3d on_leg(const CorridorAxis& ax, double along, double lateral) {
    const Eigen::Vector3d dir(std::cos(ax.heading), std::sin(ax.heading), 0);
    const Eigen::Vector3d left(-dir.y(), dir.x(), 0);
    return Eigen::Vector3d(ax.x, ax.y, 0) + along * dir + lateral * left;
}

}  // namespace

TEST(SimGroundTruth, AlignedCentredChairGivesTheDesiredFeatures) {
    // Chair on the centre line, aligned: x_f = 0 and θ_m = θ_m* = atan(-w/h) (paper-notes item 4).
    const CameraModel cam = CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);
    CorridorSpec spec;
    const CorridorWorld world(spec);
    const CameraMount mount;
    const CorridorFeatures f = ground_truth_features(cam, camera_pose(ChairPose{2.0, 0.0, 0.0}, mount), world);
    EXPECT_NEAR(f.x_f, 0.0, 1e-12);
    EXPECT_NEAR(f.theta_m, std::atan(-mount.w / mount.h), 1e-12);
    EXPECT_NEAR(f.width_m, spec.width, 1e-12);
    EXPECT_NEAR(std::tan(f.theta_l), (spec.width / 2 - mount.w) / mount.h, 1e-12);  // tan θ = -X/h, X = -(W/2 - w)
    EXPECT_NEAR(f.vp_u, cam.cx, 1e-9);
    EXPECT_TRUE(f.valid());
}

TEST(SimGroundTruth, AgreesWithANumericProjectionOverRandomPoses) {
    const CameraModel cam = CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    for (int i = 0; i < 500; ++i) {
        CorridorSpec spec;
        spec.width = 1.2 + 1.2 * U(rng);
        spec.turn = i % 2 ? Turn::Left : Turn::Right;
        const CorridorWorld world(spec);
        const CorridorAxis ax = i % 4 < 2 ? world.first_leg() : world.second_leg();
        const double along = 1.0 + 5.0 * U(rng);
        const double lateral = (U(rng) - 0.5) * (spec.width - 0.2);
        const double yaw = ax.heading + (U(rng) - 0.5) * 2.0;  // within ±1 rad of the leg
        const Eigen::Vector3d p = on_leg(ax, along, lateral) + Eigen::Vector3d(0, 0, 0.5 + 0.6 * U(rng));
        const CameraPose pose = CameraPose::level(p, yaw);
        const CorridorFeatures f = ground_truth_features(cam, pose, ax);

        // Vanishing point: projection of a point very far along the leg.
        const Eigen::Vector3d far = pose.world_R_cam.transpose() * (on_leg(ax, 1e7, 0) - pose.position);
        EXPECT_NEAR(f.x_f, far.x() / far.z(), 1e-6);
        EXPECT_NEAR(f.y_f, far.y() / far.z(), 1e-6);

        double th, rho;
        project_line(pose, on_leg(ax, along + 3, spec.width / 2), on_leg(ax, along + 9, spec.width / 2), &th, &rho);
        EXPECT_NEAR(f.theta_l, th, 1e-9);
        project_line(pose, on_leg(ax, along + 3, -spec.width / 2), on_leg(ax, along + 9, -spec.width / 2), &th, &rho);
        EXPECT_NEAR(f.theta_r, th, 1e-9);
        // Eq (5) is exactly the projection of the corridor's median line, and eq (4) its ρ.
        project_line(pose, on_leg(ax, along + 3, 0), on_leg(ax, along + 9, 0), &th, &rho);
        EXPECT_NEAR(f.theta_m, th, 1e-9);
        EXPECT_NEAR(f.rho_m, rho, 1e-9);
    }
}

TEST(SimGroundTruth, VanishingPointPixelFollowsTheDistortionModel) {
    CameraModel cam = CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);
    cam.dist = {-0.3, 0.1, 0.0, 0.0, 0.0};
    const CorridorWorld world{CorridorSpec{}};
    const CorridorFeatures f = ground_truth_features(cam, CameraPose::level({2.0, 0.0, 0.8}, 0.4), world);
    const double x = std::tan(0.4);
    const double r2 = x * x;
    EXPECT_NEAR(f.vp_u, cam.fx * x * (1 - 0.3 * r2 + 0.1 * r2 * r2) + cam.cx, 1e-9);
    EXPECT_NEAR(f.vp_v, cam.cy, 1e-9);
}

TEST(SimGroundTruth, FacingAwayOrAtAWallInvalidatesWhatCannotBeSeen) {
    const CameraModel cam = CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);
    const CorridorWorld world{CorridorSpec{}};
    EXPECT_FALSE(ground_truth_features(cam, CameraPose::level({2.0, 0.0, 0.8}, M_PI), world).valid_vp);
    // Turned 80° to the left next to the left wall: the right boundary is behind the image edge.
    const CorridorFeatures f = ground_truth_features(cam, CameraPose::level({2.0, 0.5, 0.8}, 1.4), world);
    EXPECT_TRUE(f.valid_vp);
    EXPECT_FALSE(f.valid_left);
}

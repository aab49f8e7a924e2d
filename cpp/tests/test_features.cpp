// The one implementation of eq (4)-(5) (features.hpp) against an independent computation: the image of the
// corridor's centre line, projected numerically, for cameras that are turned and pitched (y_f != 0), and the
// intersection of the two boundary lines (the vanishing point lies on both).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "wheelchair_vs/features.hpp"

using namespace wvs;

namespace {

// Camera looking along the corridor's x axis, turned by yaw ψ (left positive) and pitched down by φ, at
// lateral offset Y (left positive) and height h. Camera frame: x right, y down, z forward.
struct Camera {
    Eigen::Matrix3d R;  // columns: camera axes in the world (x forward, y left, z up)
    Eigen::Vector3d c;
};

Camera make_camera(double yaw, double pitch, double Y, double h) {
    const Eigen::Vector3d fwd(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch));
    const Eigen::Vector3d right(std::sin(yaw), -std::cos(yaw), 0.0);  // no roll: camera x stays horizontal
    const Eigen::Vector3d down = fwd.cross(right);
    Camera cam;
    cam.R.col(0) = right;
    cam.R.col(1) = down;
    cam.R.col(2) = fwd;
    cam.c = Eigen::Vector3d(0.0, Y, h);
    return cam;
}

// (θ, ρ) of the image of the floor line y = Yw (cos θ > 0), from two projected points.
void image_line(const Camera& cam, double Yw, double* theta, double* rho) {
    const Eigen::Vector3d a = cam.R.transpose() * (Eigen::Vector3d(4.0, Yw, 0.0) - cam.c);
    const Eigen::Vector3d b = cam.R.transpose() * (Eigen::Vector3d(9.0, Yw, 0.0) - cam.c);
    Eigen::Vector3d n = a.cross(b);  // n . (x, y, 1) = 0 on the line
    if (n.x() < 0) n = -n;
    const double s = std::hypot(n.x(), n.y());
    *theta = std::atan2(n.y() / s, n.x() / s);
    *rho = -n.z() / s;
}

}  // namespace

TEST(Features, DefaultIsNotMeasured) {
    const Features s;
    for (double v : {s.x_f, s.y_f, s.theta_l, s.theta_r, s.theta_m, s.rho_m}) EXPECT_TRUE(std::isnan(v));
}

TEST(Features, MedianLineIsTheImageOfTheCorridorCentreLineForTurnedAndPitchedCameras) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int k = 0; k < 500; ++k) {
        const double W = 1.8 + 0.8 * U(rng), h = 0.8 + 0.3 * U(rng);
        const Camera cam = make_camera(0.6 * U(rng), 0.2 * U(rng), 0.4 * U(rng) * W, h);
        // Vanishing point of the corridor direction (1, 0, 0).
        const Eigen::Vector3d d = cam.R.transpose() * Eigen::Vector3d(1.0, 0.0, 0.0);
        const double x_f = d.x() / d.z(), y_f = d.y() / d.z();
        double tl, rl, tr, rr, tm, rm;
        image_line(cam, W / 2, &tl, &rl);
        image_line(cam, -W / 2, &tr, &rr);
        image_line(cam, 0.0, &tm, &rm);
        // The boundaries meet at the vanishing point (eq 4 holds for each of them).
        EXPECT_NEAR(line_rho_through(x_f, y_f, tl), rl, 1e-9) << k;
        EXPECT_NEAR(line_rho_through(x_f, y_f, tr), rr, 1e-9) << k;
        const MedianLine m = median_line(x_f, y_f, tl, tr);
        EXPECT_NEAR(m.theta_m, tm, 1e-9) << "eq (5), sample " << k;
        EXPECT_NEAR(m.rho_m, rm, 1e-9) << "eq (4), sample " << k;
        Features s;
        s.x_f = x_f;
        s.y_f = y_f;
        s.theta_l = tl;
        s.theta_r = tr;
        set_median_line(s);
        EXPECT_EQ(s.theta_m, m.theta_m);
        EXPECT_EQ(s.rho_m, m.rho_m);
    }
}

TEST(Features, AlignedCameraOnTheCentreLineSeesThetaStar) {
    // paper-notes item 4: a camera w to the left of a centred chair has θ_m* = atan(-w / h), ρ_m = 0.
    const double h = 0.8, w = 0.32, W = 1.8;
    const double tl = std::atan((W / 2 - w) / h), tr = std::atan((-W / 2 - w) / h);  // tan θ = -X / h
    const MedianLine m = median_line(0.0, 0.0, tl, tr);
    EXPECT_NEAR(m.theta_m, std::atan(-w / h), 1e-12);
    EXPECT_NEAR(m.rho_m, 0.0, 1e-12);
}

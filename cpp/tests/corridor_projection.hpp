// Test helper: an independent pinhole projection of corridor floor lines for a chair pose, used to
// check the Jacobian by finite differences and eq (5) against ground truth.
#pragma once
#include <Eigen/Dense>
#include <cmath>

#include "wheelchair_vs/camera_mount.hpp"
#include "wheelchair_vs/features.hpp"

namespace wvs_test {

using wvs::CameraMount;

// The features the law reads (boundaries left NaN).
inline wvs::Features law_features(double x_f, double y_f, double theta_m, double rho_m) {
    wvs::Features s;
    s.x_f = x_f;
    s.y_f = y_f;
    s.theta_m = theta_m;
    s.rho_m = rho_m;
    return s;
}

struct Pose {
    double x, y, psi;  // chair mid-axle on the floor, world frame (x along the corridor, y left), heading [rad]
};

// Camera-frame coordinates (x right, y down, z forward) of a world point.
inline Eigen::Vector3d to_camera(const Pose& p, const CameraMount& m, const Eigen::Vector3d& Pw) {
    const double c = std::cos(p.psi), s = std::sin(p.psi);
    // Camera centre: robot frame (l, w, h) -> world.
    const Eigen::Vector3d C(p.x + c * m.l - s * m.w, p.y + s * m.l + c * m.w, m.h);
    const Eigen::Vector3d d = Pw - C;
    // World -> robot (rotate by -psi), then eq (1): camera = (-y_r, -z_r, x_r).
    const Eigen::Vector3d r(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
    return Eigen::Vector3d(-r.y(), -r.z(), r.x());
}

// Normalized image of the vanishing point of the corridor direction (1, 0, 0).
inline Eigen::Vector2d vanishing_point(const Pose& p) {
    // direction in camera frame = (sin psi, 0, cos psi)
    return Eigen::Vector2d(std::tan(p.psi), 0.0);
}

// (rho, theta) of the image of the floor line y_world = Y, theta in (-pi/2, pi/2].
inline Eigen::Vector2d floor_line(const Pose& p, const CameraMount& m, double Y) {
    const Eigen::Vector3d a = to_camera(p, m, Eigen::Vector3d(p.x + 5.0, Y, 0.0));
    const Eigen::Vector3d b = to_camera(p, m, Eigen::Vector3d(p.x + 9.0, Y, 0.0));
    const Eigen::Vector2d ia(a.x() / a.z(), a.y() / a.z()), ib(b.x() / b.z(), b.y() / b.z());
    const Eigen::Vector2d dir = (ib - ia).normalized();
    double theta = std::atan2(dir.x(), -dir.y());  // normal = (-dir.y, dir.x) rotated: n = (cos, sin)
    Eigen::Vector2d n(std::cos(theta), std::sin(theta));
    if (theta > M_PI / 2) theta -= M_PI;
    if (theta <= -M_PI / 2) theta += M_PI;
    n = Eigen::Vector2d(std::cos(theta), std::sin(theta));
    return Eigen::Vector2d(n.dot(ia), theta);
}

}  // namespace wvs_test

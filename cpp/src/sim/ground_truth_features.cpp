#include "wheelchair_vs/sim/ground_truth_features.hpp"

#include <cmath>

#include "wheelchair_vs/error.hpp"

namespace wvs::sim {

void distort_point(const CameraModel& c, double x, double y, double* u, double* v) {
    double xd, yd;
    c.distort(x, y, &xd, &yd);
    *u = c.fx * xd + c.cx;
    *v = c.fy * yd + c.cy;
}

namespace {

// Visible part of the floor line `lateral` (from the centre line, left positive) of a leg, in distorted
// pixels; false if no sample of it from the camera to the far wall lands inside the image.
bool visible_segment(const CameraModel& cam, const CameraPose& pose, const CorridorAxis& axis, double along_cam,
                     double lateral, std::array<double, 4>* seg) {
    const Eigen::Vector3d dir(std::cos(axis.heading), std::sin(axis.heading), 0.0);
    const Eigen::Vector3d left(-dir.y(), dir.x(), 0.0);
    const Eigen::Vector3d c(axis.x, axis.y, 0.0);
    const double s_hi = axis.end;
    const double s_lo = along_cam + 0.05;
    if (s_hi <= s_lo) return false;
    // Undistorted extent the pinhole image can reach (with a 20 % margin for barrel distortion); a fisheye's
    // reaches far wider (θ_d ≈ θ: x up to tan of the half field), so any ray ahead of the camera is tried.
    const double wide = std::tan(85.0 * M_PI / 180.0);
    const double xmax = cam.fisheye ? wide : 1.2 * std::max(cam.cx, cam.width - cam.cx) / cam.fx;
    const double ymax = cam.fisheye ? wide : 1.2 * std::max(cam.cy, cam.height - cam.cy) / cam.fy;
    bool any = false;
    const int n = 96;
    for (int i = 0; i <= n; ++i) {
        // Denser near the camera, where the line sweeps across the image fastest.
        const double f = static_cast<double>(i) / n;
        const double s = s_lo + (s_hi - s_lo) * f * f;
        const Eigen::Vector3d P = c + s * dir + lateral * left;
        const Eigen::Vector3d q = pose.world_R_cam.transpose() * (P - pose.position);
        if (q.z() < 0.05) continue;
        const double x = q.x() / q.z(), y = q.y() / q.z();
        if (std::abs(x) > xmax || std::abs(y) > ymax) continue;
        double u, v;
        distort_point(cam, x, y, &u, &v);
        if (u < 0 || v < 0 || u > cam.width - 1 || v > cam.height - 1) continue;
        if (!any) {
            (*seg)[0] = u;
            (*seg)[1] = v;
            any = true;
        }
        (*seg)[2] = u;
        (*seg)[3] = v;
    }
    return any;
}

}  // namespace

CorridorFeatures ground_truth_features(const CameraModel& camera, const CameraPose& pose, const CorridorAxis& axis) {
    camera.validate();
    require_positive("ground truth: camera height", pose.position.z());
    require_positive("ground truth: corridor width", axis.width);
    CorridorFeatures f;
    const Eigen::Vector2d dir(std::cos(axis.heading), std::sin(axis.heading));
    const Eigen::Vector2d r(pose.position.x() - axis.x, pose.position.y() - axis.y);
    const double along = r.dot(dir);
    const double Y = -r.x() * dir.y() + r.y() * dir.x();  // lateral offset, left positive
    const double psi = std::remainder(pose.yaw() - axis.heading, 2.0 * M_PI);
    const double c = std::cos(psi);
    if (c < 1e-6) return f;  // facing away from the leg: no vanishing point ahead
    const double h = pose.position.z();
    f.x_f = std::tan(psi);
    f.y_f = 0.0;
    const double D_l = axis.width / 2 - Y, D_r = -axis.width / 2 - Y;
    f.theta_l = std::atan(D_l / (h * c));
    f.theta_r = std::atan(D_r / (h * c));
    set_median_line(f);  // θ_m, ρ_m: eq (4)-(5)
    f.width_m = h * (std::tan(f.theta_l) - std::tan(f.theta_r));
    distort_point(camera, f.x_f, f.y_f, &f.vp_u, &f.vp_v);
    f.valid_vp = true;
    f.valid_left = visible_segment(camera, pose, axis, along, axis.width / 2, &f.left_boundary);
    f.valid_right = visible_segment(camera, pose, axis, along, -axis.width / 2, &f.right_boundary);
    if (!f.valid_left) f.left_boundary = {CorridorFeatures::nan, CorridorFeatures::nan, CorridorFeatures::nan, CorridorFeatures::nan};
    if (!f.valid_right) f.right_boundary = {CorridorFeatures::nan, CorridorFeatures::nan, CorridorFeatures::nan, CorridorFeatures::nan};
    f.confidence = 1.0;
    return f;
}

CorridorFeatures ground_truth_features(const CameraModel& camera, const CameraPose& pose, const CorridorWorld& world) {
    return ground_truth_features(camera, pose, world.axis_at(pose.position.x(), pose.position.y()));
}

}  // namespace wvs::sim

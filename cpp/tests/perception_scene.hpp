// Test helper: a ray-cast straight corridor seen by a level camera, with its exact features, for the
// perception tests. Corridor frame: X right, Y down, Z along the corridor; the floor is Y = h, the walls
// X = -d_left and X = +d_right, the ceiling Y = h - 2.5. The camera sits at the origin, turned by `yaw`
// about Y (positive: looking to the right), so a camera point is P_cam = R_y(yaw)^T P.
#pragma once
#include <cmath>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "wheelchair_vs/camera_model.hpp"

namespace wvs_test {

struct Scene {
    double h = 0.8;        // camera height, in [m]
    double d_left = 0.9;   // camera to the left wall, in [m]
    double d_right = 0.9;  // camera to the right wall, in [m]
    double yaw = 0.0;      // heading relative to the corridor, in [rad], positive to the right
    bool doors = true;     // dark door frames (vertical edges ending on the floor) on both walls
    bool floor_stripes = true;  // lines along the corridor on the floor
    double skirting = 0.0;  // height of a dark skirting board along both walls, in [m] (0: none)
    double end_z = 0.0;     // distance to a wall closing the corridor, in [m] (0: open corridor)
};

inline Eigen::Matrix3d corridor_to_camera(double yaw) {
    // Columns of R_y(yaw) are the camera axes in the corridor frame; camera = R^T corridor.
    Eigen::Matrix3d R;
    R << std::cos(yaw), 0, std::sin(yaw), 0, 1, 0, -std::sin(yaw), 0, std::cos(yaw);
    return R.transpose();
}

inline Eigen::Vector2d project(const Scene& s, const Eigen::Vector3d& P) {
    const Eigen::Vector3d c = corridor_to_camera(s.yaw) * P;
    return {c.x() / c.z(), c.y() / c.z()};
}

// Exact vanishing point (normalized) of the corridor direction.
inline Eigen::Vector2d exact_vp(const Scene& s) { return project(s, Eigen::Vector3d(0, 0, 1e9)); }

// Exact normal angle θ of the image of the floor line X = X0 (x cos θ + y sin θ = ρ).
inline double exact_theta(const Scene& s, double X0) {
    const Eigen::Vector2d a = project(s, {X0, s.h, 3.0}), b = project(s, {X0, s.h, 30.0});
    Eigen::Vector2d d = a - b;  // pointing down, away from the vanishing point
    if (d.y() < 0) d = -d;
    return std::atan2(-d.x(), d.y());
}

inline cv::Mat render(const wvs::CameraModel& cam, const Scene& s) {
    cv::Mat img(cam.height, cam.width, CV_8UC1);
    const Eigen::Matrix3d R = corridor_to_camera(s.yaw).transpose();  // camera -> corridor
    const double ceiling = s.h - 2.5;
    for (int v = 0; v < cam.height; ++v) {
        for (int u = 0; u < cam.width; ++u) {
            const Eigen::Vector3d r = R * Eigen::Vector3d(cam.x_of_u(u + 0.0), cam.y_of_v(v + 0.0), 1.0);
            double t = 1e9;
            int surface = 0;  // 1 floor, 2 left, 3 right, 4 ceiling
            auto hit = [&](double tt, int id) {
                if (tt > 1e-6 && tt < t) {
                    t = tt;
                    surface = id;
                }
            };
            if (r.y() > 1e-9) hit(s.h / r.y(), 1);
            if (r.y() < -1e-9) hit(ceiling / r.y(), 4);
            if (r.x() < -1e-9) hit(-s.d_left / r.x(), 2);
            if (r.x() > 1e-9) hit(s.d_right / r.x(), 3);
            if (s.end_z > 0 && r.z() > 1e-9) hit(s.end_z / r.z(), 5);
            const Eigen::Vector3d P = t * r;
            int g = 0;
            switch (surface) {
                case 1: {
                    g = 70;
                    if (s.floor_stripes && std::fmod(std::abs(P.x() + 10.0), 0.6) < 0.04) g = 110;
                    break;
                }
                case 2:
                case 3: {
                    g = surface == 2 ? 175 : 200;
                    // doors: 1 m wide, 2 m high, every 4 m (offset per side), frames 8 cm
                    const double z = P.z() + (surface == 2 ? 0.0 : 2.0);
                    const double m = std::fmod(z + 400.0, 4.0);
                    if (s.doors && P.y() > s.h - 2.0 && m > 1.0 && m < 2.0) g = 120;
                    if (s.doors && P.y() > s.h - 2.0 && ((m > 0.92 && m < 1.0) || (m > 2.0 && m < 2.08))) g = 40;
                    if (P.y() > s.h - s.skirting) g = 25;
                    break;
                }
                case 5: g = 150; break;
                case 4: g = 235; break;
                default: g = 0;
            }
            img.at<uint8_t>(v, u) = static_cast<uint8_t>(g);
        }
    }
    return img;
}

}  // namespace wvs_test

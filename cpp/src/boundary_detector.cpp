#include "wheelchair_vs/boundary_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void BoundaryParams::validate() const {
    require_positive("boundary vp_distance_px", vp_distance_px);
    require_positive("boundary foot_distance_px", foot_distance_px);
    require_in_range("boundary min_angle_from_vertical_rad", min_angle_from_vertical_rad, 0.0, M_PI / 2);
    require_in_range("boundary min_angle_from_horizontal_rad", min_angle_from_horizontal_rad, 0.0, M_PI / 2);
    require_finite("boundary min_length_px", min_length_px);
    require_positive("boundary length_norm_px", length_norm_px);
}

namespace {

// Parameter t > 0 where the ray (u0, v0) + t (du, dv) leaves the image [0, W-1] x [0, H-1].
double exit_parameter(double u0, double v0, double du, double dv, int width, int height) {
    double t = std::numeric_limits<double>::infinity();
    if (du > 1e-12) t = std::min(t, (width - 1 - u0) / du);
    if (du < -1e-12) t = std::min(t, (0.0 - u0) / du);
    if (dv > 1e-12) t = std::min(t, (height - 1 - v0) / dv);
    if (dv < -1e-12) t = std::min(t, (0.0 - v0) / dv);
    return std::max(t, 0.0);
}

}  // namespace

Boundaries detect_boundaries(const std::vector<LineSegment>& segments, const std::vector<LineSegment>& vertical,
                             double vp_u, double vp_v, const CameraModel& camera, const BoundaryParams& p) {
    p.validate();
    require_finite("vanishing point u", vp_u);
    require_finite("vanishing point v", vp_v);
    Boundaries out;
    for (const auto& s : segments) {
        const double len = s.length();
        if (len < p.min_length_px) continue;
        const double a = s.angle_from_vertical();
        if (a < p.min_angle_from_vertical_rad || a > M_PI / 2 - p.min_angle_from_horizontal_rad) continue;
        // First criterion: it contributes to the vanishing point and lies below it.
        if (s.line_distance(vp_u, vp_v) > p.vp_distance_px) continue;
        if (std::max(s.v1, s.v2) <= vp_v + p.vp_distance_px) continue;
        // Its direction re-drawn through the vanishing point: least squares over both extremities.
        const Eigen::Vector2d q1(s.u1 - vp_u, s.v1 - vp_v), q2(s.u2 - vp_u, s.v2 - vp_v);
        Eigen::Matrix2d M = q1 * q1.transpose() + q2 * q2.transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(M);
        Eigen::Vector2d d = es.eigenvectors().col(1);
        if (d.y() < 0) d = -d;  // pointing down, away from the vanishing point
        if (d.y() < 1e-9) continue;
        const bool left = d.x() < 0;
        // Second criterion: bottom ends of the vertical segments near it, on its side of the point.
        int feet = 0;
        for (const auto& v : vertical) {
            const double bu = v.bottom_u() - vp_u, bv = v.bottom_v() - vp_v;
            if (bv <= 0) continue;
            if (bu * d.x() + bv * d.y() <= 0) continue;
            if (std::abs(bu * d.y() - bv * d.x()) <= p.foot_distance_px) ++feet;
        }
        const double score = feet + len / p.length_norm_px;
        Boundary& b = left ? out.left : out.right;
        if (b.found && score <= b.score) continue;
        b.found = true;
        b.score = score;
        b.feet = feet;
        const double t = exit_parameter(vp_u, vp_v, d.x(), d.y(), camera.width, camera.height);
        b.segment = {vp_u, vp_v, vp_u + t * d.x(), vp_v + t * d.y()};
        // Normalized: direction (dx/fx, dy/fy), θ = atan2(-dx, dy), ρ = x_f cos θ + y_f sin θ.
        const double dx = d.x() / camera.fx, dy = d.y() / camera.fy;
        b.theta = std::atan2(-dx, dy);
        b.rho = camera.x_of_u(vp_u) * std::cos(b.theta) + camera.y_of_v(vp_v) * std::sin(b.theta);
    }
    return out;
}

}  // namespace wvs

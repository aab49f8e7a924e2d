#include "wheelchair_vs/perception/boundary_detector.hpp"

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
    require_in_range("boundary floor_edge_max_angle_rad", floor_edge_max_angle_rad, 0.0, M_PI / 4);
    require_in_range("boundary floor_edge_min_length", floor_edge_min_length, 0.0, 1.0);
    require_finite("boundary floor_edge_contrast", floor_edge_contrast);
    require_in_range("boundary hold_gain", hold_gain, 0.0, 100.0);
    require_in_range("boundary hold_sigma_rad", hold_sigma_rad, 1e-4, M_PI / 4);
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

struct Candidate {
    Eigen::Vector2d d;  // unit direction from the vanishing point, pointing down, in [px]
    double phi;         // angle from the image v axis, in [rad] (smaller = steeper)
    double len;         // in [px]
    double r_near, r_far;  // distances of its extremities from the vanishing point, in [px]
    int feet;
    double score;
};

// Mean intensity along the ray from (u0, v0) at angle phi from the v axis on `side` (-1 left, +1 right),
// between distances r0 and r1 (full-resolution [px]; the image may be a downscaled copy, `scale` = its
// size / the camera's); NaN when no sample falls inside the image.
double ray_mean(const cv::Mat& gray, double scale, double u0, double v0, double phi, int side, double r0, double r1) {
    double sum = 0.0;
    int n = 0;
    const int samples = 24;
    for (int k = 0; k < samples; ++k) {
        const double r = r0 + (r1 - r0) * (k + 0.5) / samples;
        const int u = static_cast<int>(std::lround(scale * (u0 + side * r * std::sin(phi) + 0.5) - 0.5));
        const int v = static_cast<int>(std::lround(scale * (v0 + r * std::cos(phi) + 0.5) - 0.5));
        if (u < 0 || v < 0 || u >= gray.cols || v >= gray.rows) continue;
        sum += gray.at<uint8_t>(v, u);
        ++n;
    }
    return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

Boundary make_boundary(const Candidate& c, double vp_u, double vp_v, const CameraModel& camera) {
    Boundary b;
    b.found = true;
    b.score = c.score;
    b.feet = c.feet;
    const double t = exit_parameter(vp_u, vp_v, c.d.x(), c.d.y(), camera.width, camera.height);
    b.segment = {vp_u, vp_v, vp_u + t * c.d.x(), vp_v + t * c.d.y()};
    // Normalized: direction (dx/fx, dy/fy), θ = atan2(-dx, dy), ρ = x_f cos θ + y_f sin θ.
    const double dx = c.d.x() / camera.fx, dy = c.d.y() / camera.fy;
    b.theta = std::atan2(-dx, dy);
    b.rho = camera.x_of_u(vp_u) * std::cos(b.theta) + camera.y_of_v(vp_v) * std::sin(b.theta);
    return b;
}

}  // namespace

Boundaries detect_boundaries(const std::vector<LineSegment>& segments, const std::vector<LineSegment>& vertical,
                             double vp_u, double vp_v, const CameraModel& camera, const BoundaryParams& p,
                             const cv::Mat* gray, const Boundaries* previous) {
    p.validate();
    require_finite("vanishing point u", vp_u);
    require_finite("vanishing point v", vp_v);
    std::vector<Candidate> side[2];  // 0 left, 1 right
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
        const Eigen::Matrix2d M = q1 * q1.transpose() + q2 * q2.transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(M);
        Eigen::Vector2d d = es.eigenvectors().col(1);
        if (d.y() < 0) d = -d;  // pointing down, away from the vanishing point
        if (d.y() < 1e-9) continue;
        const bool left = d.x() < 0;
        // Second criterion: bottom ends of the vertical segments near it, on its side of the point.
        int feet = 0;
        // A foot is a segment that ends on the line and rises away from it: a steep piece of the line itself
        // (a floor joint classified vertical) is not one.
        for (const auto& v : vertical) {
            const double bu = v.bottom_u() - vp_u, bv = v.bottom_v() - vp_v;
            if (bv <= 0) continue;
            if (bu * d.x() + bv * d.y() <= 0) continue;
            if (std::abs(bu * d.y() - bv * d.x()) > p.foot_distance_px) continue;
            const double tu = (v.v1 < v.v2 ? v.u1 : v.u2) - vp_u, tv = std::min(v.v1, v.v2) - vp_v;
            if (std::abs(tu * d.y() - tv * d.x()) <= 2.0 * p.foot_distance_px) continue;
            ++feet;
        }
        const double r1 = q1.dot(d), r2 = q2.dot(d);
        side[left ? 0 : 1].push_back({d, std::atan2(std::abs(d.x()), d.y()), len, std::min(r1, r2),
                                      std::max(r1, r2), feet, feet + len / p.length_norm_px});
    }
    // Hysteresis: the last frame's boundary on each side, as an angle φ from the v axis (its segment runs from
    // its vanishing point down to the border).
    for (int k = 0; k < 2 && previous && p.hold_gain > 0.0; ++k) {
        const Boundary& pb = k == 0 ? previous->left : previous->right;
        if (!pb.found) continue;
        const double du = pb.segment[2] - pb.segment[0], dv = pb.segment[3] - pb.segment[1];
        if (!(dv > 1e-9)) continue;
        const double phi_prev = std::atan2(std::abs(du), dv);
        for (auto& c : side[k]) {
            const double z = (c.phi - phi_prev) / p.hold_sigma_rad;
            c.score *= 1.0 + p.hold_gain * std::exp(-0.5 * z * z);
        }
    }
    Boundaries out;
    for (int k = 0; k < 2; ++k) {
        const auto& cands = side[k];
        if (cands.empty()) continue;
        const Candidate* best = &*std::max_element(cands.begin(), cands.end(), [](const Candidate& a,
                                                                                 const Candidate& b) {
            return a.score < b.score;
        });
        bool corrected = false;
        if (gray && !gray->empty() && gray->type() == CV_8UC1) {
            // Skirting: the nearest steeper candidate within the angle gap, long enough.
            const Candidate* steeper = nullptr;
            for (const auto& c : cands) {
                const double gap = best->phi - c.phi;
                if (gap <= 0.25 * M_PI / 180.0 || gap > p.floor_edge_max_angle_rad) continue;
                if (c.len < p.floor_edge_min_length * best->len) continue;
                if (!steeper || c.phi > steeper->phi) steeper = &c;
            }
            if (steeper) {
                const int sgn = k == 0 ? -1 : 1;
                const double gap = best->phi - steeper->phi;
                const double r0 = std::max(best->r_near, steeper->r_near), r1 = std::max(best->r_far, steeper->r_far);
                const double sc = static_cast<double>(gray->cols) / camera.width;
                const double band = ray_mean(*gray, sc, vp_u, vp_v, steeper->phi + 0.5 * gap, sgn, r0, r1);
                // The floor beyond, one and a half gaps away: past a narrow painted stripe, if that is what it is.
                const double floor = ray_mean(*gray, sc, vp_u, vp_v, steeper->phi - 1.5 * gap, sgn, r0, r1);
                if (std::isfinite(band) && std::isfinite(floor) && std::abs(band - floor) > p.floor_edge_contrast) {
                    best = steeper;
                    corrected = true;
                }
            }
        }
        Boundary b = make_boundary(*best, vp_u, vp_v, camera);
        b.skirting_corrected = corrected;
        (k == 0 ? out.left : out.right) = b;
    }
    return out;
}

}  // namespace wvs

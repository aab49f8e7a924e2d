#include "wheelchair_vs/perception/line_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/segment_classifier.hpp"

namespace wvs {

void LineTrackerParams::validate() const {
    require_in_range("tracking band_px", band_px, 1.0, 200.0);
    require_in_range("tracking band_angle_rad", band_angle_rad, 0.0, 0.3);
    require_in_range("tracking extent_margin_px", extent_margin_px, 0.0, 1e4);
    require_in_range("tracking vp_window_px", vp_window_px, 0.0, 1e4);
    require_in_range("tracking extra_lines", extra_lines, 0, 64);
    require_in_range("tracking extra_min_length_px", extra_min_length_px, 0.0, 1e4);
    require_in_range("tracking extra_spacing_rad", extra_spacing_rad, 0.0, M_PI / 2);
    require_in_range("tracking max_vp_jump_rad", max_vp_jump_rad, 1e-4, 0.5);
    require_in_range("tracking max_boundary_jump_rad", max_boundary_jump_rad, 1e-4, 0.5);
    require_in_range("tracking min_support_px", min_support_px, 0.0, 1e4);
    require_in_range("tracking select_sigma_rad", select_sigma_rad, 1e-4, 0.5);
    require_in_range("tracking piece_fit_px", piece_fit_px, 0.1, 50.0);
    require_in_range("tracking strip_scale_along", strip_scale_along, 0.25, 4.0);
    require_in_range("tracking strip_scale_across", strip_scale_across, 0.25, 4.0);
    require_in_range("tracking revalidate_frames", revalidate_frames, 1, 1e6);
    require_in_range("tracking velocity_gain", velocity_gain, 0.0, 1.0);
    require_in_range("tracking revalidate_missing_frames", revalidate_missing_frames, 0, 1e6);
}

const char* to_string(TrackLoss l) {
    switch (l) {
        case TrackLoss::None: return "none";
        case TrackLoss::NotReady: return "not_ready";
        case TrackLoss::Revalidate: return "revalidate";
        case TrackLoss::VpSupport: return "vp_support";
        case TrackLoss::VpJump: return "vp_jump";
        case TrackLoss::BoundaryLost: return "boundary_lost";
        case TrackLoss::BoundaryJump: return "boundary_jump";
        case TrackLoss::BoundarySupport: return "boundary_support";
        case TrackLoss::InconsistentWidth: return "inconsistent_width";
        case TrackLoss::Unconfirmed: return "unconfirmed";
    }
    return "unknown";
}

namespace {

// Angle between two unit directions, in [rad] (a vanishing point's jump).
double angle_rad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::acos(std::min(1.0, a.dot(b))); }

double wrap_pi(double a) {
    while (a > M_PI) a -= 2 * M_PI;
    while (a < -M_PI) a += 2 * M_PI;
    return a;
}

// Normal angle θ (normalized coordinates, boundary_detector.hpp) of a ray of image angle α: direction
// (dx, dy) = (cos α / fx, sin α / fy), θ = atan2(-dx, dy).
double theta_of_angle(double alpha, const CameraModel& c) {
    return std::atan2(-std::cos(alpha) / c.fx, std::sin(alpha) / c.fy);
}

// Support of the ray from (u0, v0) along unit (au, av): segments with both extremities within `tol` px of it
// and in front of the point; returns the summed length and the extent [r_near, r_far] along the ray.
double ray_support(const std::vector<LineSegment>& segs, double u0, double v0, double au, double av, double tol,
                   double* r_near, double* r_far) {
    double sum = 0.0, lo = 1e18, hi = -1e18;
    for (const auto& s : segs) {
        const double r1 = (s.u1 - u0) * au + (s.v1 - v0) * av, r2 = (s.u2 - u0) * au + (s.v2 - v0) * av;
        const double p1 = (s.u1 - u0) * av - (s.v1 - v0) * au, p2 = (s.u2 - u0) * av - (s.v2 - v0) * au;
        if (std::abs(p1) > tol || std::abs(p2) > tol || std::min(r1, r2) < -tol) continue;
        sum += s.length();
        lo = std::min(lo, std::min(r1, r2));
        hi = std::max(hi, std::max(r1, r2));
    }
    if (r_near) *r_near = sum > 0 ? std::max(0.0, lo) : 0.0;
    if (r_far) *r_far = sum > 0 ? hi : 0.0;
    return sum;
}

// Distance t > 0 along the unit ray (u0, v0) + t (au, av) to where it leaves the image [0, W-1] x [0, H-1],
// in [px] (0 when the point is outside).
double exit_distance(double u0, double v0, double au, double av, const CameraModel& c) {
    double t = 1e9;
    if (au > 1e-12) t = std::min(t, (c.width - 1 - u0) / au);
    if (au < -1e-12) t = std::min(t, -u0 / au);
    if (av > 1e-12) t = std::min(t, (c.height - 1 - v0) / av);
    if (av < -1e-12) t = std::min(t, -v0 / av);
    return std::max(t, 0.0);
}

}  // namespace

LineTracker::LineTracker(const CameraModel& camera, const LineTrackerParams& params,
                         const LineSegmentDetectorParams& lsd, const SegmentMergerParams& merger,
                         double vertical_tolerance_rad, const VanishingPointParams& vp, const BoundaryParams& boundary)
    : camera_(camera),
      params_(params),
      lsd_params_(lsd),
      merger_(merger),
      vertical_tolerance_rad_(vertical_tolerance_rad),
      vp_params_(vp),
      boundary_params_(boundary) {
    params_.validate();
    lsd_params_.validate();
    lsd_ = cv::createLineSegmentDetector(lsd_params_.refine ? cv::LSD_REFINE_STD : cv::LSD_REFINE_NONE,
                                         lsd_params_.lsd_scale);
}

void LineTracker::reset() {
    ready_ = false;
    tracked_in_row_ = 0;
    loss_ = TrackLoss::NotReady;
    lines_.clear();
    vel_u_ = vel_v_ = 0.0;
    clear_calibration();
}

void LineTracker::clear_calibration() {
    bias_x_ = bias_y_ = 0.0;
    ref_support_[0] = ref_support_[1] = params_.min_support_px;
    untrackable_ = TrackLoss::None;
}

bool LineTracker::lose(TrackLoss why) {
    loss_ = why;
    return false;
}

bool LineTracker::measure_strips(const cv::Mat& gray, double pu, double pv, const std::vector<TrackedLine>& pred,
                                 std::vector<LineSegment>* segments, std::vector<LineSegment>* vertical,
                                 std::vector<LineSegment>* non_vertical, VanishingPointMeasurement* measurement,
                                 int* raw_segments, TrackFrame* frame) {
    if (gray.empty() || gray.type() != CV_8UC1) throw Error("line tracker: image must be 8-bit single channel");
    // s = LSD image / full image (the image may be the processing-scale one); pixel centres map as
    // u_img = s (u + 0.5) - 0.5.
    const double sx = static_cast<double>(gray.cols) / camera_.width, sy = static_cast<double>(gray.rows) / camera_.height;
    const double tan_band = std::tan(params_.band_angle_rad);
    std::vector<LineSegment> raw;
    std::vector<cv::Vec4f> found;
    std::vector<BandStrip> strips;
    auto keep = [&](double u1, double v1, double u2, double v2) {
        LineSegment seg{u1, v1, u2, v2};
        if (seg.length() >= lsd_params_.min_length_px) raw.push_back(seg);
    };
    // One strip per line: the band resampled along the line (bilinear), so that LSD sees the line whole, in
    // the middle of its image, and the strip's borders run beside it (an axis-aligned crop cuts a slanted
    // line into pieces, each bent by the crop's border: 0.17° of VP height bias measured on the sequence).
    // Strip pixel (x, y) samples the full-resolution point p = f̂ + (r0 + x / s) a + (y / s - w) n,
    // a = (cos α̂, sin α̂), n = (-sin α̂, cos α̂), w the half-width at the strip's far end.
    for (const auto& l : pred) {
        const double au = std::cos(l.angle), av = std::sin(l.angle);
        const double r0 = std::max(0.0, l.r_near - params_.extent_margin_px);
        // A boundary's strip runs on to the image border (the chair driving on brings its near part into view).
        const double border = exit_distance(pu, pv, au, av, camera_);
        const double r1 = l.kind == TrackedLine::Kind::Other ? std::min(l.r_far + params_.extent_margin_px, border) : border;
        if (r1 - r0 < 16.0) continue;
        const double w = params_.band_px + r1 * tan_band;
        // Strip pixels per full-resolution pixel along (sa) and across (sn) the line.
        const double s = 0.5 * (sx + sy), sa = params_.strip_scale_along * s, sn = params_.strip_scale_across * s;
        const int cols = static_cast<int>(std::ceil((r1 - r0) * sa)), rows = static_cast<int>(std::ceil(2.0 * w * sn)) + 1;
        // Inverse map (strip -> LSD image): q = s (p + 0.5) - 0.5.
        const double ox = sx * (pu + r0 * au + w * av + 0.5) - 0.5, oy = sy * (pv + r0 * av - w * au + 0.5) - 0.5;
        const cv::Matx23d M(sx / sa * au, -sx / sn * av, ox, sy / sa * av, sy / sn * au, oy);
        cv::warpAffine(gray, strip_, M, cv::Size(cols, rows), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                       cv::BORDER_REPLICATE);
        found.clear();
        lsd_->detect(strip_, found);
        for (const auto& f : found) {
            // Strip (x, y) -> full resolution: p = f̂ + (r0 + x / sa) a + (y / sn - w) n.
            auto to_full = [&](double x, double y, double* u, double* v) {
                const double r = r0 + x / sa, t = y / sn - w;
                *u = pu + r * au - t * av;
                *v = pv + r * av + t * au;
            };
            double u1, v1, u2, v2;
            to_full(f[0], f[1], &u1, &v1);
            to_full(f[2], f[3], &u2, &v2);
            keep(u1, v1, u2, v2);
        }
        strips.push_back({pu + r0 * au, pv + r0 * av, l.angle, r1 - r0, w});
    }
    // The window around the predicted vanishing point: an axis-aligned crop.
    cv::Rect window;
    if (params_.vp_window_px > 0) {
        const int x0 = std::max(0, static_cast<int>(std::floor(sx * (pu - params_.vp_window_px))));
        const int x1 = std::min(gray.cols, static_cast<int>(std::ceil(sx * (pu + params_.vp_window_px))));
        const int y0 = std::max(0, static_cast<int>(std::floor(sy * (pv - params_.vp_window_px))));
        const int y1 = std::min(gray.rows, static_cast<int>(std::ceil(sy * (pv + params_.vp_window_px))));
        if (x1 - x0 >= 8 && y1 - y0 >= 8) {
            window = cv::Rect(x0, y0, x1 - x0, y1 - y0);
            found.clear();
            lsd_->detect(gray(window), found);
            for (const auto& f : found)
                keep((double(f[0]) + x0 + 0.5) / sx - 0.5, (double(f[1]) + y0 + 0.5) / sy - 0.5,
                     (double(f[2]) + x0 + 0.5) / sx - 0.5, (double(f[3]) + y0 + 0.5) / sy - 0.5);
        }
    }
    if (frame) {
        frame->strips = strips;
        frame->window = window;
        frame->vp_u = pu;
        frame->vp_v = pv;
        frame->predicted = pred;
    }
    *raw_segments = static_cast<int>(raw.size());
    *segments = merge_segments(raw, merger_);
    auto cls = classify_segments(*segments, vertical_tolerance_rad_);
    *vertical = std::move(cls.vertical);
    *non_vertical = std::move(cls.non_vertical);

    // Vanishing point: weighted least squares on the great circles near the predicted direction.
    const Eigen::Vector3d d_pred = direction_of(pu, pv);
    std::vector<Eigen::Vector3d> n(non_vertical->size());
    std::vector<double> w(non_vertical->size(), 0.0);
    double total = 0.0;
    for (size_t i = 0; i < non_vertical->size(); ++i) {
        const LineSegment& s = (*non_vertical)[i];
        const Eigen::Vector3d p1(camera_.x_of_u(s.u1), camera_.y_of_v(s.v1), 1.0);
        const Eigen::Vector3d p2(camera_.x_of_u(s.u2), camera_.y_of_v(s.v2), 1.0);
        const Eigen::Vector3d c = p1.cross(p2);
        if (c.norm() < 1e-12) continue;
        n[i] = c.normalized();
        w[i] = s.length();
        total += w[i];
    }
    Eigen::Vector3d d = d_pred;
    const double s_in = std::sin(vp_params_.inlier_rad);
    double band = std::sin(params_.max_vp_jump_rad + vp_params_.inlier_rad);
    for (int it = 0; it < std::max(1, vp_params_.refine_iterations); ++it) {
        Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
        int k = 0;
        for (size_t i = 0; i < n.size(); ++i)
            if (w[i] > 0 && std::abs(n[i].dot(d)) < band) {
                M += w[i] * n[i] * n[i].transpose();
                ++k;
            }
        if (k < 2) break;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
        Eigen::Vector3d dn = es.eigenvectors().col(0);
        if (dn.dot(d) < 0) dn = -dn;
        d = dn.normalized();
        band = s_in;
    }
    VanishingPointMeasurement& m = *measurement;
    m = VanishingPointMeasurement{};
    m.inlier.assign(non_vertical->size(), false);
    double support = 0.0;
    std::vector<double> orient;
    for (size_t i = 0; i < n.size(); ++i) {
        if (w[i] <= 0 || std::abs(n[i].dot(d)) >= s_in) continue;
        m.inlier[i] = true;
        ++m.inliers;
        support += w[i];
        orient.push_back((*non_vertical)[i].orientation());
    }
    // Distinct lines among the inliers, counted as the full detection counts them.
    const int directions = distinct_directions(std::move(orient), vp_params_.distinct_direction_rad);
    if (d.z() <= 1e-6) return false;
    m.direction = d;
    m.x = d.x() / d.z();
    m.y = d.y() / d.z();
    m.directions = directions;
    m.confidence = total > 0 ? support / total : 0.0;
    m.found = m.inliers >= vp_params_.min_inliers && directions >= vp_params_.min_distinct_directions &&
              m.confidence >= vp_params_.min_confidence;
    return m.found;
}

TrackLoss LineTracker::measure_boundary(const TrackedLine& l, double fu, double fv,
                                       const std::vector<LineSegment>& segments,
                                       const std::vector<LineSegment>& vertical, Boundary* out, double* on_line,
                                       TrackFrame* frame) const {
    const int side = l.kind == TrackedLine::Kind::Left ? 0 : 1;
    const double angle_window = params_.max_boundary_jump_rad + params_.select_sigma_rad;
    // Candidates: segments through the filtered point (within vp_distance_px), below it, long enough, whose
    // ray angle α — the least-squares direction of their extremities q1, q2 about the point,
    // α = ½ atan2(2 Mxy, Mxx - Myy) with M = q1 q1ᵀ + q2 q2ᵀ — is within max_boundary_jump_rad +
    // select_sigma_rad of the predicted one. The winner maximises length · exp(-½ (Δα / select_sigma)²):
    // the tracked line keeps its identity. Its pieces (within 0.5° of it) give the boundary.
    std::vector<std::pair<double, const LineSegment*>> cand;  // (ray angle, segment)
    double best_w = 0.0, best_a = 0.0;
    for (const auto& s : segments) {
        if (s.length() < lsd_params_.min_length_px) continue;
        const double q1u = s.u1 - fu, q1v = s.v1 - fv, q2u = s.u2 - fu, q2v = s.v2 - fv;
        if (std::max(q1v, q2v) <= boundary_params_.vp_distance_px) continue;  // not below the point
        const double mxx = q1u * q1u + q2u * q2u, myy = q1v * q1v + q2v * q2v, mxy = q1u * q1v + q2u * q2v;
        double a = 0.5 * std::atan2(2.0 * mxy, mxx - myy);
        // Pointing away from the point, towards the segment (a nearly horizontal boundary's sign of sin α
        // is noise).
        if ((q1u + q2u) * std::cos(a) + (q1v + q2v) * std::sin(a) < 0) a = wrap_pi(a + M_PI);
        // A piece of the line: its own line passes within vp_distance_px of the point (the boundary
        // detector's rule, which a long piece meets), or both its extremities lie within piece_fit_px of the
        // ray at α (a piece of length L turned by δ off the ray has its ends ±(L/2) sin δ from it): a 20 px
        // piece 500 px away would need to point at the point within 0.7° for the first, which LSD's pieces of
        // a real floor edge broken by furniture do not.
        const double nu = -std::sin(a), nv = std::cos(a);
        const bool through = s.line_distance(fu, fv) <= boundary_params_.vp_distance_px;  // a long piece
        if (!through && std::max(std::abs(q1u * nu + q1v * nv), std::abs(q2u * nu + q2v * nv)) > params_.piece_fit_px)
            continue;
        const double da = wrap_pi(a - l.angle);
        if (std::abs(da) > angle_window) continue;
        cand.emplace_back(a, &s);
        const double z = da / params_.select_sigma_rad, wgt = s.length() * std::exp(-0.5 * z * z);
        if (wgt > best_w) {
            best_w = wgt;
            best_a = a;
        }
    }
    std::vector<LineSegment> line;
    for (const auto& [a, sp] : cand)
        if (std::abs(wrap_pi(a - best_a)) <= 0.5 * M_PI / 180.0) line.push_back(*sp);
    if (frame) frame->band[side] = line;
    // The pieces' ray through the point: the direction d maximising Σ_i L_i (d·q_i)² over their
    // extremities q_i about the point (the least-squares ray, as the boundary detector fits one segment),
    // handed to the boundary detector as one segment of their extent along it (it passes through the point
    // exactly; the detector counts the vertical feet on it and applies its angle limits).
    std::vector<LineSegment> fitted;
    if (!line.empty()) {
        Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
        for (const auto& q : line) {
            const Eigen::Vector2d e1(q.u1 - fu, q.v1 - fv), e2(q.u2 - fu, q.v2 - fv);
            M += q.length() * (e1 * e1.transpose() + e2 * e2.transpose());
        }
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(M);
        Eigen::Vector2d ray = es.eigenvectors().col(1);  // image direction away from the point
        if (ray.x() * std::cos(best_a) + ray.y() * std::sin(best_a) < 0) ray = -ray;
        double r_min = std::numeric_limits<double>::infinity(), r_max = 0.0;
        for (const auto& q : line)
            for (const Eigen::Vector2d& e : {Eigen::Vector2d(q.u1 - fu, q.v1 - fv), Eigen::Vector2d(q.u2 - fu, q.v2 - fv)}) {
                r_min = std::min(r_min, e.dot(ray));
                r_max = std::max(r_max, e.dot(ray));
            }
        if (r_max > r_min)
            fitted.push_back({fu + r_min * ray.x(), fv + r_min * ray.y(), fu + r_max * ray.x(), fv + r_max * ray.y()});
    }
    // No skirting correction (gray = nullptr): the full detection chose the floor edge, the band follows it.
    const Boundaries b = detect_boundaries(fitted, vertical, fu, fv, camera_, boundary_params_, nullptr);
    const Boundary& got = side == 0 ? b.left : b.right;
    if (!got.found) return TrackLoss::BoundaryLost;
    if (std::abs(wrap_pi(got.theta - theta_of_angle(l.angle, camera_))) > params_.max_boundary_jump_rad)
        return TrackLoss::BoundaryJump;
    *on_line = 0.0;
    for (const auto& s : line) *on_line += s.length();
    *out = got;
    return TrackLoss::None;
}

bool LineTracker::track(const cv::Mat& gray, const VanishingPointState& vp, double alpha_f,
                        std::vector<LineSegment>* segments, std::vector<LineSegment>* vertical,
                        std::vector<LineSegment>* non_vertical, VanishingPointMeasurement* measurement,
                        Boundaries* boundaries, int* raw_segments, TrackFrame* frame) {
    if (!ready_ || !vp.valid || lines_.empty()) return lose(TrackLoss::NotReady);
    if (untrackable_ != TrackLoss::None) return lose(untrackable_);
    if (tracked_in_row_ >= params_.revalidate_frames) return lose(TrackLoss::Revalidate);
    // A boundary not tracked (hidden, or not found by the last full detection) is looked for sooner.
    const bool both = std::count_if(lines_.begin(), lines_.end(),
                                    [](const TrackedLine& l) { return l.kind != TrackedLine::Kind::Other; }) == 2;
    if (!both && tracked_in_row_ >= params_.revalidate_missing_frames) return lose(TrackLoss::Revalidate);

    // Prediction (constant velocity), rectified full-resolution pixels.
    const double g = params_.velocity_gain;
    const double pu = vp_u_ + g * vel_u_, pv = vp_v_ + g * vel_v_;
    std::vector<TrackedLine> pred = lines_;
    for (auto& l : pred) l.angle = wrap_pi(l.angle + g * l.rate);
    VanishingPointMeasurement& m = *measurement;
    if (!measure_strips(gray, pu, pv, pred, segments, vertical, non_vertical, measurement, raw_segments, frame))
        return lose(TrackLoss::VpSupport);
    // The strips' point, corrected by the offset measured on the full detection's own frame (calibrate()).
    m.x += bias_x_;
    m.y += bias_y_;
    m.direction = Eigen::Vector3d(m.x, m.y, 1.0).normalized();
    if (angle_rad(m.direction, direction_of(pu, pv)) > params_.max_vp_jump_rad) return lose(TrackLoss::VpJump);

    // The point the temporal filter will hold (§4.1, f_t = α_f f_{t-1} + (1 - α_f) f_measured).
    const double fx = alpha_f * vp.x + (1.0 - alpha_f) * m.x, fy = alpha_f * vp.y + (1.0 - alpha_f) * m.y;
    const double fu = camera_.u_of_x(fx), fv = camera_.v_of_y(fy);

    // Boundaries: each tracked one re-measured on its own line (see the header).
    *boundaries = Boundaries{};
    for (const auto& l : pred) {
        if (l.kind == TrackedLine::Kind::Other) continue;
        const int side = l.kind == TrackedLine::Kind::Left ? 0 : 1;
        Boundary got;
        double on_line = 0.0;
        const TrackLoss why = measure_boundary(l, fu, fv, *segments, *vertical, &got, &on_line, frame);
        if (why != TrackLoss::None) return lose(why);
        // Support: min_support_px, or 3/4 of what the line had in the strips of its detection frame when
        // that was less (calibrate(): the full detection accepted it with that much).
        const double ref = ref_support_[side];
        const double need = ref < params_.min_support_px ? 0.75 * ref : params_.min_support_px;
        if (on_line < need) return lose(TrackLoss::BoundarySupport);
        (side == 0 ? boundaries->left : boundaries->right) = got;
    }
    loss_ = TrackLoss::None;
    return true;
}

void LineTracker::calibrate(const cv::Mat& gray, double x_detected, double y_detected) {
    if (untrackable_ == TrackLoss::Unconfirmed) return;  // observe(): not tracked from, nothing to calibrate
    clear_calibration();
    if (!ready_) return;
    std::vector<LineSegment> segments, vertical, non_vertical;
    VanishingPointMeasurement m;
    int raw = 0;
    if (!measure_strips(gray, vp_u_, vp_v_, lines_, &segments, &vertical, &non_vertical, &m, &raw, nullptr)) {
        untrackable_ = TrackLoss::VpSupport;  // the strips of this very frame do not give a point
        return;
    }
    const Eigen::Vector3d det = Eigen::Vector3d(x_detected, y_detected, 1.0).normalized();
    if (angle_rad(det, m.direction) > params_.max_vp_jump_rad) {
        untrackable_ = TrackLoss::VpJump;  // the tracked lines do not meet where the full detection's point is
        return;
    }
    bias_x_ = x_detected - m.x;
    bias_y_ = y_detected - m.y;
    // The boundaries through the detection's own point, as a tracked frame would measure them. A boundary the
    // strips cannot find there while the other one is found stays a line of the vanishing point (kind Other:
    // its strip keeps voting, so the offset above still holds) and is not tracked as a boundary; the other is,
    // and the missing-boundary rule (revalidate_missing_frames) looks for it again with a full detection.
    TrackedLine* unfound = nullptr;
    TrackLoss unfound_why = TrackLoss::None;
    int found = 0;
    for (auto& l : lines_) {
        if (l.kind == TrackedLine::Kind::Other) continue;
        Boundary got;
        double on_line = 0.0;
        const TrackLoss why = measure_boundary(l, vp_u_, vp_v_, segments, vertical, &got, &on_line, nullptr);
        if (why != TrackLoss::None) {
            if (!unfound) {
                unfound = &l;
                unfound_why = why;
            }
            continue;
        }
        ++found;
        ref_support_[l.kind == TrackedLine::Kind::Left ? 0 : 1] = on_line;
    }
    if (!unfound) return;
    if (found == 0) {
        untrackable_ = unfound_why;  // no boundary to track: the next frame is detected
        return;
    }
    unfound->kind = TrackedLine::Kind::Other;
}

void LineTracker::observe(const CorridorFeatures& f, const std::vector<LineSegment>& segments,
                          const std::vector<LineSegment>& non_vertical, const std::vector<bool>& vp_inlier,
                          const Boundaries& boundaries, bool tracked) {
    if (!f.valid() || !std::isfinite(f.vp_u) || !std::isfinite(f.vp_v)) {
        const TrackLoss why = loss_;  // this frame's reason stays readable
        reset();
        loss_ = why;
        return;
    }
    const double u = f.vp_u, v = f.vp_v;
    // confirm_detection: a full detection continues the last valid frame (its point within max_vp_jump_rad).
    const bool continues = tracked || !params_.confirm_detection ||
                           (ready_ && angle_rad(direction_of(vp_u_, vp_v_), direction_of(u, v)) <=
                                          params_.max_vp_jump_rad);
    if (ready_) {
        vel_u_ = u - vp_u_;
        vel_v_ = v - vp_v_;
    } else {
        vel_u_ = vel_v_ = 0.0;
    }
    const std::vector<TrackedLine> old = lines_;
    lines_.clear();
    // The nearest previous line of the same kind within 3°: its rate (none: 0).
    auto rate_of = [&](const TrackedLine& l) {
        const TrackedLine* best = nullptr;
        for (const auto& o : old) {
            if (o.kind != l.kind) continue;
            const double gap = std::abs(wrap_pi(o.angle - l.angle));
            // A boundary too: a full detection may pick another line for it (on P1080092 of yud-indoor the left
            // one alternated between two lines 9° apart), whose difference is no rate.
            if (gap > 3.0 * M_PI / 180.0) continue;
            if (!best || gap < std::abs(wrap_pi(best->angle - l.angle))) best = &o;
        }
        return best ? wrap_pi(l.angle - best->angle) : 0.0;
    };
    for (int side = 0; side < 2; ++side) {
        const Boundary& b = side == 0 ? boundaries.left : boundaries.right;
        if (!b.found) continue;
        TrackedLine l;
        l.kind = side == 0 ? TrackedLine::Kind::Left : TrackedLine::Kind::Right;
        const double du = b.segment[2] - b.segment[0], dv = b.segment[3] - b.segment[1];
        const double len = std::hypot(du, dv);
        if (len < 1e-6) continue;
        l.angle = std::atan2(dv, du);
        // On a tracked frame the extent along the ray stays the detection's (the strips, and so calibrate()'s
        // offset, stay those of the detection frame, but for the motion).
        const TrackedLine* prev = nullptr;
        if (tracked)
            for (const auto& o : old)
                if (o.kind == l.kind) prev = &o;
        if (prev) {
            l.r_near = prev->r_near;
            l.r_far = prev->r_far;
        } else {
            ray_support(segments, u, v, du / len, dv / len, boundary_params_.vp_distance_px, &l.r_near, &l.r_far);
            if (l.r_far <= l.r_near) {  // no segment on it (inferred geometry): the whole ray
                l.r_near = 0.0;
                l.r_far = len;
            }
        }
        l.rate = rate_of(l);
        lines_.push_back(l);
    }
    // Extra lines: the longest vanishing-point inliers, spread in angle (extra_spacing_rad apart from every
    // line kept): lines on all sides of the point pin it down (floor lines alone leave its height loose).
    // On a tracked frame they keep their identity, as the boundaries do (calibrate()'s offset is that of
    // these lines' strips): each is re-measured on the longest inlier within 3° of it, or kept as it was.
    std::vector<size_t> order;
    for (size_t i = 0; i < non_vertical.size() && i < vp_inlier.size(); ++i)
        if (vp_inlier[i] && non_vertical[i].length() >= params_.extra_min_length_px) order.push_back(i);
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return non_vertical[a].length() > non_vertical[b].length(); });
    std::vector<const TrackedLine*> old_extra;
    for (const auto& o : old)
        if (o.kind == TrackedLine::Kind::Other) old_extra.push_back(&o);
    std::vector<bool> matched(old_extra.size(), false);
    int extras = 0;
    for (size_t i : order) {
        if (extras >= params_.extra_lines) break;
        const LineSegment& s = non_vertical[i];
        // The segment's direction from the vanishing point: towards its farther extremity.
        const double d1 = std::hypot(s.u1 - u, s.v1 - v), d2 = std::hypot(s.u2 - u, s.v2 - v);
        const double eu = (d2 > d1 ? s.u2 : s.u1) - u, ev = (d2 > d1 ? s.v2 : s.v1) - v;
        TrackedLine l;
        l.angle = std::atan2(ev, eu);
        int match = -1;
        if (tracked) {
            int k = -1;
            for (size_t j = 0; j < old_extra.size(); ++j) {
                const double gap = std::abs(wrap_pi(old_extra[j]->angle - l.angle));
                if (!matched[j] && gap <= 3.0 * M_PI / 180.0 &&
                    (k < 0 || gap < std::abs(wrap_pi(old_extra[static_cast<size_t>(k)]->angle - l.angle))))
                    k = static_cast<int>(j);
            }
            if (k < 0) continue;
            matched[static_cast<size_t>(k)] = true;
            match = k;
        } else {
            bool distinct = true;
            for (const auto& o : lines_)
                if (std::abs(wrap_pi(o.angle - l.angle)) < params_.extra_spacing_rad) distinct = false;
            if (!distinct) continue;
        }
        const double en = std::max(1e-9, std::hypot(eu, ev));
        const double r1 = ((s.u1 - u) * eu + (s.v1 - v) * ev) / en, r2 = ((s.u2 - u) * eu + (s.v2 - v) * ev) / en;
        l.r_near = std::max(0.0, std::min(r1, r2));
        l.r_far = std::max(r1, r2);
        if (tracked) {
            l.r_near = old_extra[static_cast<size_t>(match)]->r_near;
            l.r_far = old_extra[static_cast<size_t>(match)]->r_far;
        }
        l.rate = rate_of(l);
        lines_.push_back(l);
        ++extras;
    }
    if (tracked)
        for (size_t j = 0; j < old_extra.size(); ++j)
            if (!matched[j]) {
                TrackedLine l = *old_extra[j];
                l.rate = 0.0;
                lines_.push_back(l);
            }
    vp_u_ = u;
    vp_v_ = v;
    if (!tracked) {
        clear_calibration();  // calibrate() measures the new lines' offset
        if (!continues) untrackable_ = TrackLoss::Unconfirmed;
    }
    tracked_in_row_ = tracked ? tracked_in_row_ + 1 : 0;
    ready_ = !lines_.empty();
}

}  // namespace wvs

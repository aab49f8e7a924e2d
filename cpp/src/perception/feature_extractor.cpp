#include "wheelchair_vs/perception/feature_extractor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/segment_classifier.hpp"
#include "wheelchair_vs/perception/vp_confidence.hpp"

namespace wvs {

void FeatureParams::validate() const {
    require_positive("camera_height", camera_height);
    require_positive("corridor_width", corridor_width);
    require_in_range("vertical_tolerance_rad", vertical_tolerance_rad, 1e-3, M_PI / 4);
    lsd.validate();
    merger.validate();
    refiner.validate();
    vp.validate();
    boundary.validate();
    floor_end.validate();
    check.validate();
    tracking.validate();
    width_memory.validate();
    if (working_width != 0 && (working_width < 160 || working_width > 8192))
        throw Error("working_width = " + std::to_string(working_width) + " must be 0 (off) or in [160, 8192] px");
}

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point& t0) {
    const auto t1 = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    t0 = t1;
    return ms;
}

}  // namespace

FeatureExtractor::FeatureExtractor(const CameraModel& camera, const FeatureParams& params)
    : camera_(camera),
      params_(params),
      lsd_(params.lsd),
      vp_(camera, params.vp),
      tracker_(camera, params.tracking, params.lsd, params.merger, params.vertical_tolerance_rad, params.vp,
               params.boundary),
      width_memory_(params.width_memory) {
    camera_.validate();
    params_.validate();
}

void FeatureExtractor::set_corridor_width(double width_m) {
    require_positive("corridor_width", width_m);
    params_.corridor_width = width_m;
}

cv::Size FeatureExtractor::processing_size() const {
    const double s = params_.lsd.processing_scale;
    return {cvRound(camera_.width * s), cvRound(camera_.height * s)};
}

CorridorFeatures FeatureExtractor::extract(const cv::Mat& gray, StageTimings* timings, FeatureDetails* details,
                                           const cv::Mat* fine, double t) {
    const cv::Size full(camera_.width, camera_.height), small = processing_size();
    const bool downscaled = gray.size() == small && small != full;
    if (gray.size() != full && !downscaled)
        throw Error("feature extractor: image size " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) +
                    " is neither the camera's " + std::to_string(camera_.width) + "x" +
                    std::to_string(camera_.height) + " nor its processing size " + std::to_string(small.width) + "x" +
                    std::to_string(small.height));
    FeatureDetails local;
    FeatureDetails& det = details ? *details : local;
    auto t0 = Clock::now();
    auto record = [&](const char* stage) {
        const double ms = ms_since(t0);
        if (timings) timings->emplace_back(stage, ms);
    };

    // Tracking (line_tracker.hpp): segments from strips along the predicted lines, the vanishing point and
    // the boundaries measured there; on loss the frame is fully detected below.
    tracked_ = false;
    if (params_.tracking.enabled) {
        tracked_ = tracker_.track(gray, vp_.state(), params_.vp.alpha_f, &det.segments, &det.vertical,
                                  &det.non_vertical, &det.measurement, &det.boundaries, &det.raw_segments);
        if (tracked_ && params_.check.enabled) {
            // The integrity width check on the tracked boundaries, at the point the filter will hold.
            const VanishingPointState& s0 = vp_.state();
            const double a = params_.vp.alpha_f, x = a * s0.x + (1.0 - a) * det.measurement.x;
            const Boundary& L = det.boundaries.left;
            const Boundary& R = det.boundaries.right;
            const CorridorVerdict w = check_corridor_width(x, L.found ? L.theta : CorridorFeatures::nan,
                                                           R.found ? R.theta : CorridorFeatures::nan,
                                                           params_.camera_height, params_.corridor_width,
                                                           params_.check);
            if (w.check != CorridorCheck::Passed) {
                tracker_.refuse(TrackLoss::InconsistentWidth);
                tracked_ = false;
            }
        }
        const TrackLoss why = tracker_.loss();
        if (why != TrackLoss::NotReady && why != TrackLoss::Revalidate && why != TrackLoss::Unconfirmed)
            record("track");  // attempted
    }
    if (!tracked_) {
        const auto raw = downscaled ? lsd_.detect_downscaled(gray, full) : lsd_.detect(gray);
        det.raw_segments = static_cast<int>(raw.size());
        record("lsd");
        det.segments = merge_segments(raw, params_.merger);
        if (params_.refiner.enabled) {
            // The integrity check's horizon vote keeps the segments as detected (its margins were tuned on
            // them: re-fitted, two out-of-frame photographs of yud-more moved inside the margin and were
            // answered ok, 8° and 16° off); the vanishing point and the boundaries use the re-fitted ones.
            horizon_input_ = classify_segments(det.segments, params_.vertical_tolerance_rad).non_vertical;
            // Sub-pixel re-fit on the finest image at hand (the full-size frame when given).
            if (fine && fine->cols != full.width)
                throw Error("feature extractor: fine image width " + std::to_string(fine->cols) + " is not the camera's " +
                            std::to_string(full.width));
            const cv::Mat& img = fine && !fine->empty() ? *fine : gray;
            refine_segments(det.segments, img, static_cast<double>(img.cols) / full.width, params_.refiner);
        }
        auto cls = classify_segments(det.segments, params_.vertical_tolerance_rad);
        det.vertical = std::move(cls.vertical);
        det.non_vertical = std::move(cls.non_vertical);
        if (!params_.refiner.enabled) horizon_input_ = det.non_vertical;
        record("merge");
        det.measurement = vp_.measure(det.non_vertical, det.vertical);
    }
    // Integrity: the scene's Manhattan frame over the whole horizon (about the vertical the vote used). A
    // tracked frame has no whole horizon: it keeps the verdict of the full detection it is tracked from
    // (which passed, or there would be nothing to track) and its horizon figures; the width check below runs
    // on every frame.
    CorridorVerdict verdict;
    bool second_vote = false;
    det.horizon = ManhattanHorizon{};
    if (params_.check.enabled && det.measurement.found && !tracked_) {
        det.horizon = estimate_manhattan_horizon(horizon_input_, det.measurement.prior_vertical, camera_,
                                                 params_.check.manhattan);
        verdict = check_forward_direction(det.measurement.direction, det.horizon, camera_, params_.check);
        if (verdict.check != CorridorCheck::Passed && forward_in_view(det.horizon, camera_, params_.check)) {
            // The first vote disagrees with a forward axis in view: vote again, gated around that axis.
            const VanishingPointMeasurement m2 = vp_.measure(det.non_vertical, det.vertical, &det.horizon.forward,
                                                             params_.check.prior_gate_rad);
            if (m2.found) {
                const CorridorVerdict v2 = check_forward_direction(m2.direction, det.horizon, camera_, params_.check);
                if (v2.check == CorridorCheck::Passed) {
                    det.measurement = m2;
                    verdict = v2;
                    second_vote = true;
                }
            }
        }
    }
    det.vp_inlier = det.measurement.inlier;
    const bool rejected = verdict.check != CorridorCheck::Passed;
    VanishingPointMeasurement for_filter = det.measurement;
    if (rejected) for_filter.found = false;  // a wrong point must not anchor the tracking gate
    const VanishingPointState& st = vp_.update(for_filter);
    if (!tracked_) record("vanishing_point");

    CorridorFeatures f;
    f.vp_lines = static_cast<int>(det.non_vertical.size());
    f.vp_inliers = det.measurement.inliers;
    f.vp_directions = det.measurement.directions;
    f.inlier_share = det.measurement.confidence;
    f.second_vote = second_vote;
    if (tracked_) {
        f.forward_support = held_.forward_support;
        f.lateral_support = held_.lateral_support;
        f.frame_rival = held_.frame_rival;
        f.forward_agreement_rad = held_.forward_agreement_rad;
        f.measured_support = held_.measured_support;
        f.forward_u = held_.forward_u;
    } else if (det.horizon.found) {
        f.forward_support = det.horizon.forward_support;
        f.lateral_support = det.horizon.lateral_support;
        if (det.horizon.frame_score > 0) f.frame_rival = det.horizon.rival_ratio();
        f.forward_agreement_rad =
            azimuth_gap(det.horizon.azimuth(det.measurement.direction), det.horizon.forward_azimuth);
        f.measured_support = det.horizon.support_at(det.measurement.direction);
        const Eigen::Vector3d& fw = det.horizon.forward;
        if (fw.z() > 1e-6) f.forward_u = camera_.u_of_x(fw.x() / fw.z());
    }
    if (rejected) {
        // Not a corridor's vanishing point: valid_vp false (so no consumer of the flags alone takes it), the
        // measured point kept in x_f, y_f, vp_u, vp_v and its boundaries found, for display and evaluation.
        f.valid_vp = false;
        f.check = verdict.check;
        f.check_reason = verdict.reason;
        f.x_f = det.measurement.x;
        f.y_f = det.measurement.y;
    } else {
        f.valid_vp = st.valid;
        if (!st.valid) {
            det.boundaries = Boundaries{};
            last_boundaries_ = Boundaries{};
            record("boundaries");
            tracker_.observe(f, det.segments, det.non_vertical, det.vp_inlier, det.boundaries, tracked_);
            return f;
        }
        f.x_f = st.x;
        f.y_f = st.y;
    }
    f.vp_u = camera_.u_of_x(f.x_f);
    f.vp_v = camera_.v_of_y(f.y_f);

    // §4.2 boundaries: candidates are all merged segments (a boundary near a wall is steep, it can be
    // classified vertical), feet are the vertical segments.
    // Tracked: the boundaries were found on their lines through the filtered point (unless it moved).
    const auto& tb = det.boundaries.left.found ? det.boundaries.left.segment : det.boundaries.right.segment;
    if (!tracked_ || std::hypot(tb[0] - f.vp_u, tb[1] - f.vp_v) > 0.5)
        det.boundaries =
            detect_boundaries(det.segments, det.vertical, f.vp_u, f.vp_v, camera_, params_.boundary, &gray,
                              &last_boundaries_);
    const Boundary& L = det.boundaries.left;
    const Boundary& R = det.boundaries.right;
    f.valid_left = L.found;
    f.valid_right = R.found;
    if (L.found) {
        f.theta_l = L.theta;
        f.left_boundary = L.segment;
    }
    if (R.found) {
        f.theta_r = R.theta;
        f.right_boundary = R.segment;
    }
    // Level camera turned by ψ from the corridor (x_f = tan ψ): a floor line at lateral offset X has
    // tan θ = -X / (h cos ψ), cos ψ = 1/sqrt(1 + x_f²); aligned (x_f = 0) this is paper-notes item 2.
    // A hidden boundary is inferred from the width: X_r = X_l + W, W the one the last frames measured with
    // both boundaries (corridor_width_memory.hpp) or, when none is remembered, the configured W_cor.
    const double h = params_.camera_height, W_cor = params_.corridor_width;
    const double W_seen = width_memory_.width(t);
    const double W = std::isfinite(W_seen) ? W_seen : W_cor;
    const double sec_psi = std::sqrt(1.0 + f.x_f * f.x_f);
    double theta_l = L.theta, theta_r = R.theta;
    if (L.found && R.found) {
        f.width_m = h * std::abs(std::tan(theta_l) - std::tan(theta_r)) / sec_psi;  // W = h |tan θ_l - tan θ_r| cos ψ
    } else if (L.found) {
        theta_r = std::atan(std::tan(theta_l) - W * sec_psi / h);
        f.theta_m_from_width = true;
    } else if (R.found) {
        theta_l = std::atan(std::tan(theta_r) + W * sec_psi / h);
        f.theta_m_from_width = true;
    }
    if (f.theta_m_from_width) {
        f.inferred_width_m = W;
        f.inferred_width_measured = std::isfinite(W_seen);
    }
    if (L.found || R.found) {
        f.floor_end_v =
            detect_floor_end(det.non_vertical, f.vp_u, f.vp_v, det.boundaries, camera_, params_.floor_end, &gray);
        const MedianLine median = median_line(f.x_f, f.y_f, theta_l, theta_r);  // eq (4)-(5)
        f.theta_m = median.theta_m;
        f.rho_m = median.rho_m;
        const CorridorVerdict w = check_corridor_width(f.x_f, L.found ? L.theta : CorridorFeatures::nan,
                                                       R.found ? R.theta : CorridorFeatures::nan, h, W_cor,
                                                       params_.check);
        if (w.check != CorridorCheck::Passed && f.check == CorridorCheck::Passed) {
            // The boundaries are what disagrees: not valid (their segments stay for display).
            f.check = w.check;
            f.check_reason = w.reason;
            f.valid_left = f.valid_right = false;
        }
    }
    if (!f.valid()) {
        f.confidence = 0.0;
    } else if (tracked_) {
        // The strips hold few lines (their distinct-line count would understate q_lines): the confidence of
        // the full detection tracked from, with this frame's sides (q_sides: 1 with both, 0.7 with one).
        f.confidence = held_.confidence * ((f.valid_left && f.valid_right) ? 1.0 : 0.7) /
                       ((held_.valid_left && held_.valid_right) ? 1.0 : 0.7);
        f.confidence = std::min(1.0, f.confidence);
    } else {
        f.confidence = corridor_confidence(f, params_.check.agree_rad);
    }
    if (!tracked_ && f.valid()) held_ = f;
    if (f.valid() && f.valid_left && f.valid_right) width_memory_.observe(t, f.width_m);
    f.recent_width_m = width_memory_.width(t);
    last_boundaries_ = f.valid() ? det.boundaries : Boundaries{};  // a frame without a corridor holds nothing
    record("boundaries");
    tracker_.observe(f, det.segments, det.non_vertical, det.vp_inlier, det.boundaries, tracked_);
    if (params_.tracking.enabled && !tracked_ && f.valid()) {
        tracker_.calibrate(gray, det.measurement.x, det.measurement.y);  // line_tracker.hpp
        record("track_calibrate");
    }
    return f;
}

}  // namespace wvs

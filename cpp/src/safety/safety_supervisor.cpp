#include "wheelchair_vs/safety/safety_supervisor.hpp"

#include <algorithm>
#include <cmath>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/control/feature_prediction.hpp"
#include "wheelchair_vs/control/measured_corridor_width.hpp"

namespace wvs {

namespace {
// Moves `value` toward `target` by at most `max_step`.
double ramp(double value, double target, double max_step) {
    return value + std::clamp(target - value, -max_step, max_step);
}
}  // namespace

void SafetyParams::validate() const {
    using C = SafetyCaps;
    require_in_range("frame_timeout", frame_timeout, 1e-3, C::frame_timeout);
    require_in_range("joystick_timeout", joystick_timeout, 1e-3, C::joystick_timeout);
    require_in_range("neutral_u", neutral_u, 0.0, 1.0);
    require_in_range("neutral_omega", neutral_omega, 0.0, 1.0);
    require_in_range("u_max", u_max, 0.0, C::u_max);
    require_in_range("u_reverse_max", u_reverse_max, 0.0, C::u_reverse_max);
    require_in_range("omega_max", omega_max, 0.0, C::omega_max);
    require_in_range("accel_max", accel_max, 1e-3, C::accel_max);
    require_in_range("stop_decel", stop_decel, C::stop_decel_min, 20.0);
    require_in_range("omega_accel_max", omega_accel_max, 1e-3, C::omega_accel_max);
    require_in_range("force_max", force_max, 0.0, C::force_max);
    require_in_range("force_rate_max", force_rate_max, 1e-3, C::force_rate_max);
    require_in_range("feature_hold_time", feature_hold_time, 0.0, 10.0);
    require_in_range("feature_predict_time", feature_predict_time, 0.0, 60.0);
    require_in_range("min_confidence", min_confidence, 0.0, 1.0);
    require_in_range("degraded_u_max", degraded_u_max, 0.0, std::min(u_max, C::degraded_u_max));
    require_in_range("degraded_omega_max", degraded_omega_max, 0.0, std::min(omega_max, C::degraded_omega_max));
    require_in_range("blind_crawl_time", blind_crawl_time, 0.0, C::blind_crawl_time);
    require_in_range("cue_force", cue_force, 0.0, force_max);
    require_in_range("cue_hz", cue_hz, 0.1, 100.0);
    require_in_range("absurd_command", absurd_command, 1e-3, C::absurd_command);
    require_in_range("max_abs_theta_m", max_abs_theta_m, 0.0, M_PI / 2);
    require_positive("max_abs_x_f", max_abs_x_f);
    require_in_range("feature_jump", feature_jump, 0.0, 10.0);
    require_in_range("feature_rate", feature_rate, 0.0, 100.0);
    require_in_range("prediction_rate", prediction_rate, 0.0, 100.0);
    require_in_range("feature_confirm_time", feature_confirm_time, C::feature_confirm_time_min, 10.0);
    require_in_range("feature_reanchor_time", feature_reanchor_time,
                     std::max(feature_hold_time, C::feature_confirm_time_min), 60.0);
    require_in_range("reanchor_time", reanchor_time, 0.1, 60.0);
    require_in_range("bad_clock_dt", bad_clock_dt, 0.01, 0.5);
    require_in_range("odom_timeout", odom_timeout, 1e-3, 1.0);
}

SafetyParams SafetyParams::for_frame_rate(double fps) {
    require_in_range("fps", fps, 0.1, 10000.0);
    SafetyParams p;
    p.frame_timeout = std::min(3.0 / fps, 0.3);
    p.validate();
    return p;
}

namespace {
const SafetyParams& validated(const SafetyParams& p) {
    p.validate();
    return p;
}
}  // namespace

SafetySupervisor::SafetySupervisor(const AssistanceController& controller, const SafetyParams& params)
    : controller_(controller),
      params_(validated(params)),
      frame_clock_(params.frame_timeout, params.reanchor_time),
      joystick_clock_(params.joystick_timeout, params.reanchor_time) {
    configured_width_ = controller.params().corridor_width;
}

void SafetySupervisor::reset() {
    armed_ = false;
    have_time_ = false;
    u_ = omega_ = 0.0;
    force_.setZero();
    have_features_ = false;
    held_width_ = NAN;
    have_candidate_ = false;
    ever_trusted_ = false;
    blind_ = false;
    last_h_ = 0.0;
    frame_clock_.reset();
    joystick_clock_.reset();
    have_frame_ = false;
    fresh_frame_t_ = -INFINITY;
    last_digest_ = 0;
}

void SafetySupervisor::set_control_params(const ControlParams& control) {
    AssistanceController next(control);  // validates (throws naming the field) before anything changes
    controller_ = next;
    configured_width_ = control.corridor_width;  // the measured one, if any, is applied again at the next law run
}


SafetyOutput SafetySupervisor::step(const SafetyInput& in) {
    const SafetyParams& p = params_;
    SafetyOutput out;
    std::uint32_t why = 0;

    // Time: the loop's monotonic clock. A non-finite or backwards clock is a fault; braking then advances
    // by bad_clock_dt per tick (nothing may ramp up, and no clock can freeze a command).
    double dt = 0.0;
    const bool bad_time = !std::isfinite(in.t) || (have_time_ && in.t < last_t_);
    if (bad_time) {
        why |= kBadTime;
        dt = p.bad_clock_dt;
    } else {
        dt = have_time_ ? std::min(in.t - last_t_, 0.5) : 0.0;
        last_t_ = in.t;
        have_time_ = true;
    }
    const double now = have_time_ ? last_t_ : 0.0;

    // Rule 1: device faults.
    const bool bad_user = !std::isfinite(in.u_op) || !std::isfinite(in.omega_op) ||
                          std::abs(in.u_op) > p.absurd_command || std::abs(in.omega_op) > p.absurd_command;
    if (bad_user) why |= kBadUserInput;
    const double u_op = bad_user ? 0.0 : in.u_op, omega_op = bad_user ? 0.0 : in.omega_op;

    // Rule 2: stale inputs, on the loop's clock. A new frame identical to the one before is not received.
    const bool frame_is_new = std::isfinite(in.frame_t) && (!have_frame_ || in.frame_t > last_frame_t_);
    bool new_frame = frame_is_new;
    if (frame_is_new) {
        have_frame_ = true;
        last_frame_t_ = in.frame_t;
        if (in.frame_digest != 0 && in.frame_digest == last_digest_) {
            why |= kFrozenFrame;
            new_frame = false;
        } else {
            fresh_frame_t_ = in.frame_t;
        }
        last_digest_ = in.frame_digest;
    }
    out.frame_freshness =
        frame_clock_.update(now, fresh_frame_t_, new_frame ? in.frame_stamp : std::optional<double>{});
    out.joystick_freshness = joystick_clock_.update(now, in.joystick_t, in.joystick_stamp);
    auto stamp_fault = [](InputFreshness f) {
        return f == InputFreshness::BadStamp || f == InputFreshness::StampBackwards ||
               f == InputFreshness::StampAhead || f == InputFreshness::StampBehind;
    };
    if (stamp_fault(out.frame_freshness)) why |= kFrameStampFault;
    if (stamp_fault(out.joystick_freshness)) why |= kJoystickStampFault;
    const bool stale_frame = bad_time || !frame_clock_.fresh();
    const bool stale_joy = bad_time || !joystick_clock_.fresh();
    if (stale_frame) why |= kStaleFrame;
    if (stale_joy) why |= kStaleJoystick;
    if (!in.enabled) why |= kDeadman;
    const bool fault = bad_user || stale_frame || stale_joy || bad_time || !in.enabled;

    // Rule 3: interlock.
    const bool neutral = std::abs(u_op) < p.neutral_u && std::abs(omega_op) < p.neutral_omega;
    if (fault) armed_ = false;
    else if (!armed_ && neutral) armed_ = true;
    if (!armed_) why |= kNotArmed;

    // Features: good ones are remembered for the hold time (rule 5), and follow the chair's motion
    // commanded over the last tick until a good frame replaces them.
    // The velocity the chair had over the last tick: measured (odometry) when fresh and plausible, else commanded.
    const bool odom_fresh = std::isfinite(in.odom_t) && in.odom_t <= now + 1e-9 && now - in.odom_t <= p.odom_timeout &&
                            std::isfinite(in.odom_u) && std::isfinite(in.odom_omega) &&
                            std::abs(in.odom_u) <= p.absurd_command && std::abs(in.odom_omega) <= p.absurd_command;
    const double u_moved = odom_fresh ? in.odom_u : u_, omega_moved = odom_fresh ? in.odom_omega : omega_;
    out.odom_used = odom_fresh && have_features_;
    if (have_features_ && p.predict_held_features && dt > 0.0 && !bad_time &&
        !predict_features(held_, u_moved, omega_moved, dt, controller_.params().mount))
        have_features_ = false;
    const Features& reading = in.s;
    const bool finite_features = std::isfinite(reading.x_f) && std::isfinite(reading.y_f) &&
                                 std::isfinite(reading.theta_m) && std::isfinite(reading.rho_m) &&
                                 std::isfinite(in.confidence);
    if (in.features_valid && !finite_features) why |= kBadFeatures;
    bool plausible = finite_features && std::abs(reading.theta_m) <= p.max_abs_theta_m &&
                     std::abs(reading.x_f) <= p.max_abs_x_f;
    if (in.features_valid && finite_features && !plausible) why |= kFeatureOutlier;
    const double in_use_for = p.predict_held_features ? std::max(p.feature_hold_time, p.feature_predict_time)
                                                      : p.feature_hold_time;
    const bool anchored = have_features_ && now - features_t_ <= in_use_for;
    bool continuous = true;
    if (plausible && anchored) {
        // Continuity with the held (predicted) features: the chair cannot move them faster than this.
        const double rate = p.predict_held_features ? p.prediction_rate : p.feature_rate;
        const double allowed = p.feature_jump + rate * (now - features_t_);
        continuous =
            std::abs(reading.x_f - held_.x_f) <= allowed && std::abs(reading.theta_m - held_.theta_m) <= allowed;
    }
    const bool good_reading =
        new_frame && !stale_frame && in.features_valid && plausible && in.confidence >= p.min_confidence;
    if (have_candidate_ && now - candidate_t_ > p.feature_hold_time) have_candidate_ = false;  // a gap ends it
    if (good_reading && anchored && continuous) {
        held_ = reading;
        held_width_ = in.corridor_width_m;
        features_t_ = now;
        have_candidate_ = false;  // the features in use are confirmed again
    } else if (good_reading) {
        // A candidate track: extended by a reading that agrees with its newest one (what the chair can
        // move the features in the time between), else started again from this reading.
        const double allowed = p.feature_jump + p.feature_rate * (now - candidate_t_);
        if (have_candidate_ && std::abs(reading.x_f - candidate_x_f_) <= allowed &&
            std::abs(reading.theta_m - candidate_theta_m_) <= allowed) {
            ++candidate_n_;
        } else {
            have_candidate_ = true;
            candidate_t0_ = now;
            candidate_n_ = 1;
        }
        candidate_t_ = now;
        candidate_x_f_ = reading.x_f;
        candidate_theta_m_ = reading.theta_m;
        const double needed = anchored ? p.feature_reanchor_time : p.feature_confirm_time;
        if (now - candidate_t0_ >= needed) {
            if (anchored) why |= kFeaturesReanchored;
            held_ = reading;
            held_width_ = in.corridor_width_m;
            have_features_ = true;
            ever_trusted_ = true;
            features_t_ = now;
            have_candidate_ = false;
        } else {
            why |= anchored ? kFeatureOutlier : kFeaturesUnconfirmed;
        }
    }
    // Two self-consistent stories (features past their hold, a track of >= 2 readings against them):
    // neither is trusted until one wins.
    const bool conflict = have_features_ && have_candidate_ && candidate_n_ >= 2 &&
                          now - features_t_ > p.feature_hold_time && now - features_t_ <= in_use_for;
    if (conflict) why |= kFeatureConflict;
    if (have_candidate_ && !have_features_) why |= kFeaturesUnconfirmed;
    out.feature_age = have_features_ ? now - features_t_ : INFINITY;
    const bool features_usable = have_features_ && out.feature_age <= p.feature_hold_time;
    const bool features_predicted =
        have_features_ && p.predict_held_features && out.feature_age <= p.feature_predict_time && !conflict;
    if (have_features_ && out.feature_age > 0.0 && features_usable) why |= kFeaturesHeld;

    Eigen::Vector2d target(0.0, 0.0);
    Eigen::Vector2d force_target(0.0, 0.0);
    bool stopping = !armed_;
    if (armed_) {
        const bool run_law = features_usable || features_predicted;
        if (run_law) {
            // the θ_m limits at the width measured with the features in use (measured_corridor_width.hpp)
            apply_law_corridor_width(controller_, configured_width_, held_width_);
            ControlInput ci;
            ci.s = held_;
            ci.u_op = u_op;
            ci.omega_op = omega_op;
            try {
                out.control = controller_.step(ci);
                out.law_ran = true;
                target = Eigen::Vector2d(out.control.u, out.control.omega);
                force_target = out.control.force;
                const double h = std::max(out.control.h(0), out.control.h(1));
                last_h_ = std::isfinite(h) ? std::clamp(h, 0.0, 1.0) : 1.0;  // unknown: as if at the wall
            } catch (const std::exception&) {
                why |= kControllerError;
                stopping = true;
            }
        }
        out.state = features_usable ? SafetyState::Active : SafetyState::Degraded;
        if (features_usable || features_predicted) blind_ = false;
        if (!ever_trusted_) {
            // Rule 5: no corridor trusted since start-up: nothing is known of the walls, so no motion (a
            // chair turning in place in a 1.0 m corridor hits a wall within 0.25 rad).
            why |= kFeaturesUnconfirmed;
            target.setZero();
            force_target.setZero();
            stopping = true;
        } else if (!features_usable) {
            // Rule 5: features lost past the hold: slow (the law on predicted features, or without
            // correction and slower the nearer the wall was), and a pulse cue instead of the guidance force.
            why |= kFeaturesLost;
            const double limit = features_predicted ? p.degraded_u_max : p.degraded_u_max * (1.0 - last_h_);
            if (!features_predicted) {
                // Blind: the user's command, slower the nearer the wall was, and so is turning (a 0.65 m
                // chair turning in place in a 1.0 m corridor touches a wall within 0.25 rad); for
                // blind_crawl_time at most, then a stop until a corridor is seen again (a low-vision user
                // drifting at 0.04 rad/s crawled into a 1.0 m corridor's wall after 2 s blind).
                if (!blind_) {
                    blind_ = true;
                    blind_t_ = now;
                }
                target = Eigen::Vector2d(u_op, omega_op);
                const double omega_limit = p.degraded_omega_max * (1.0 - last_h_);
                target(1) = std::clamp(target(1), -omega_limit, omega_limit);
                if (now - blind_t_ > p.blind_crawl_time) {
                    why |= kBlindStop;
                    target.setZero();
                    stopping = true;
                }
            }
            target(0) = std::clamp(target(0), -limit, limit);
            const double phase = std::fmod(now * p.cue_hz, 1.0);
            force_target = Eigen::Vector2d(phase < 0.5 ? -p.cue_force : 0.0, 0.0);
        }
        // Rule 4: neutral stick -> stop, no force.
        if (neutral && !p.allow_correction_at_standstill) {
            why |= kNeutralStick;
            target.setZero();
            force_target.setZero();
            stopping = true;
        }
    } else {
        out.state = fault ? SafetyState::Stopping : SafetyState::WaitingForNeutral;
    }
    if (stopping && !armed_) target.setZero();

    // Rule 6: no surprise reversal (and no correction turning a reverse into forward motion).
    if ((u_op >= 0.0 && target(0) < 0.0) || (u_op < 0.0 && target(0) > 0.0)) {
        why |= kReversalBlocked;
        target(0) = 0.0;
    }
    // An opposite stick brakes through zero at the stop deceleration, like a release; u may follow the
    // stick's sign only from standstill.
    const bool against = (u_ > 0.0 && target(0) < 0.0) || (u_ < 0.0 && target(0) > 0.0) ||
                         (u_ > 0.0 && u_op < -p.neutral_u) || (u_ < 0.0 && u_op > p.neutral_u);
    if (against) {
        why |= kReversalBlocked;
        target(0) = 0.0;
    }
    if (!target.allFinite()) {
        why |= kControllerError;
        target.setZero();
        stopping = true;
    }

    // Rule 7: limits, then acceleration ramps (stopping uses the stop deceleration).
    const Eigen::Vector2d unclamped = target;
    target(0) = std::clamp(target(0), -p.u_reverse_max, p.u_max);
    target(1) = std::clamp(target(1), -p.omega_max, p.omega_max);
    if (target != unclamped) why |= kLimited;
    const double omega_rate = stopping ? p.stop_decel * p.omega_max / std::max(p.u_max, 1e-6) : p.omega_accel_max;
    // Slowing to the degraded speed is a safety reaction too: the stop deceleration.
    const bool brake =
        stopping || against || (out.state == SafetyState::Degraded && std::abs(target(0)) < std::abs(u_));
    u_ = ramp(u_, target(0), (brake ? p.stop_decel : p.accel_max) * dt);
    omega_ = ramp(omega_, target(1), omega_rate * dt);
    if (std::abs(u_) < 1e-12) u_ = 0.0;
    if (std::abs(omega_) < 1e-12) omega_ = 0.0;

    // Force: capped norm; its norm rises at most force_rate_max, and may always drop at once.
    if (!force_target.allFinite()) force_target.setZero();
    const double n = force_target.norm(), rise_cap = force_.norm() + p.force_rate_max * dt;
    const double cap = std::min(p.force_max, rise_cap);
    force_ = n > cap ? Eigen::Vector2d(force_target * (cap / n)) : force_target;
    if (!armed_ || (neutral && !p.allow_correction_at_standstill)) force_.setZero();

    out.u = u_;
    out.omega = omega_;
    out.force = force_;
    out.reasons = why;
    out.must_stop = !armed_ || stopping;
    out.corridor_width_m = controller_.params().corridor_width;
    return out;
}

const char* to_string(SafetyState s) {
    switch (s) {
        case SafetyState::WaitingForNeutral: return "waiting_for_neutral";
        case SafetyState::Active: return "active";
        case SafetyState::Degraded: return "degraded";
        case SafetyState::Stopping: return "stopping";
    }
    return "?";
}

std::string SafetyOutput::reasons_string() const {
    static const char* names[] = {"stale_frame",    "stale_joystick",  "bad_user_input", "bad_time",
                                  "bad_features",   "features_held",   "features_lost",  "neutral_stick",
                                  "reversal_blocked", "limited",       "controller_error", "not_armed",
                                  "feature_outlier", "frozen_frame", "frame_stamp_fault",
                                  "joystick_stamp_fault", "deadman_released", "features_unconfirmed",
                                  "feature_conflict", "features_reanchored", "blind_stop"};
    std::string s;
    for (unsigned i = 0; i < sizeof(names) / sizeof(names[0]); ++i)
        if (reasons & (1u << i)) s += (s.empty() ? "" : ",") + std::string(names[i]);
    return s;
}

}  // namespace wvs

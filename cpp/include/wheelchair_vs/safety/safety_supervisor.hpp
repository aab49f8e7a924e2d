// Safety layer between the assistance law and the motors (ISO 7176-14 practice). It wraps an
// AssistanceController from outside: the law stays the paper's, the rules below are applied to its
// inputs and outputs only.
//
// Rules, in the order they are applied each tick:
//  1. Fault: a non-finite or absurd user command, time or feature -> treated as neutral, logged in
//     `reasons`, and the supervisor disarms.
//  2. Stale inputs: judged on the loop's own monotonic clock (`t`, and the receipt times frame_t and
//     joystick_t on it), never on the sources' stamps: no camera frame received for frame_timeout, no
//     joystick reading for joystick_timeout, a frame identical to the one before (frame_digest: a frozen
//     driver), or a source stamp that is non-finite, goes backwards, or moves against the receipt time by more
//     than the timeout (input_clock.hpp) -> disarm and stop with the bounded deceleration stop_decel. A loop
//     clock that is non-finite or goes backwards is a fault too, and braking then advances by bad_clock_dt per
//     tick, so that no clock can freeze a command. A released dead-man switch (enabled = false) disarms.
//  3. Interlock: after start-up or a disarm, no motion until fresh inputs AND a neutral stick are seen.
//  4. Neutral stick -> stop, and no force (a pushed, released stick would otherwise move itself),
//     unless allow_correction_at_standstill.
//  5. Feature loss: the last good features are held for feature_hold_time, then the chair is Degraded:
//     speed <= degraded_u_max (reached with the stop deceleration) and a distinct force cue (a pulse on
//     f_x) instead of the guidance force. Held features are predicted from the commanded motion,
//     ṡ = J_s (u, ω) of eq (7)-(8) (ρ_m from eq 4), (u, ω) the measured velocity when odometry is fresh
//     (odom_timeout), else the command, unless predict_held_features is off: a chair turning
//     at 0.7 rad/s moves x_f by 0.3 in 0.4 s, and the law must see that, not a frozen safe-looking value.
//     While Degraded and the prediction is younger than feature_predict_time, the law keeps running on
//     it (the correction still stops a turn into the wall); beyond that the correction is off and the
//     speed limit is degraded_u_max (1 - h), the turn-rate limit degraded_omega_max (1 - h), h the
//     largest activation the law last saw: a chair that went blind next to a wall stops, one that went
//     blind mid-corridor crawls and turns slowly, for blind_crawl_time, then stops until a corridor is
//     seen (and trusted) again. (SAFETY.md, measured.)
//     Good means valid, finite, confident, physically plausible (|θ_m| <= max_abs_theta_m) and, while
//     earlier good features are in use (held, or predicted), not further from them than
//     feature_jump + rate * age, rate = prediction_rate for predicted features (what the prediction can
//     miss), feature_rate for frozen ones (what the chair can move them): an outlier is never held.
//     Trust needs time (issue 13): a reading the chair has no good features to compare with (at start-up,
//     or once the last good ones are older than that) starts a candidate track; the law acts on it only
//     once consecutive good readings have agreed with each other (feature_jump + feature_rate * Δt) for
//     feature_confirm_time. Until a first track is trusted after start-up (or reset) the chair does not move
//     (Degraded, must_stop: nothing is known of the walls, and a chair turning in place in a 1.0 m corridor
//     hits one within 0.25 rad); a track after a later loss is the blind crawl above. Readings that
//     disagree with the features in use form a candidate track the same way: once that track has agreed with itself for feature_reanchor_time it replaces them (the old
//     anchor was the wrong one); while such a track contradicts features past their hold time, neither is
//     trusted: no law on the prediction, the crawl degraded_u_max (1 - h). So a wrong corridor seen first
//     (a burst of wrong readings at start-up) is never acted on for longer than it stays self-consistent
//     beyond feature_confirm_time, and cannot lock out the right one after it.
//  6. No surprise reversal: the command never accelerates against the user's u_op; a stick pulled to the
//     opposite side brakes to zero at stop_decel (like a release), and only then may u follow it.
//  7. Limits: |u| <= u_max (u_reverse_max backwards), |ω| <= omega_max, acceleration limits, force
//     norm <= force_max, force rise rate <= force_rate_max (it may always drop at once).
#pragma once
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "wheelchair_vs/control/assistance_controller.hpp"
#include "wheelchair_vs/features.hpp"
#include "wheelchair_vs/safety/input_clock.hpp"

namespace wvs {

// Bounds that no configuration can loosen (SafetyParams::validate): a chair YAML or a ROS parameter may
// tighten them only. Timeouts in [s], speeds in [m/s] and [rad/s], accelerations in [m/s²], [rad/s²], forces
// in [N], rates in [N/s].
struct SafetyCaps {
    static constexpr double frame_timeout = 0.3;
    static constexpr double joystick_timeout = 0.2;
    static constexpr double u_max = 0.8;
    static constexpr double u_reverse_max = 0.3;
    static constexpr double omega_max = 1.0;
    static constexpr double accel_max = 1.0;
    static constexpr double stop_decel_min = 2.0;   // braking may be harder, never softer than this
    static constexpr double omega_accel_max = 4.0;
    static constexpr double force_max = 2.31;       // α f_max of the paper, 0.7 * 3.3
    static constexpr double force_rate_max = 30.0;
    static constexpr double degraded_u_max = 0.15;
    static constexpr double degraded_omega_max = 0.5;
    static constexpr double blind_crawl_time = 3.0;
    static constexpr double absurd_command = 10.0;
    static constexpr double feature_confirm_time_min = 0.5;  // at least the mean wrong burst measured (0.53 s)
};

struct SafetyParams {
    double frame_timeout = 0.3;       // oldest usable camera frame, in [s] (3 frame periods, at most 0.3)
    double joystick_timeout = 0.2;    // oldest usable joystick reading, in [s]
    double neutral_u = 0.03;          // |u_op| below this is a neutral stick, in [m/s]
    double neutral_omega = 0.05;      // |ω_op| below this is a neutral stick, in [rad/s]
    bool allow_correction_at_standstill = false;
    double u_max = 0.8;               // forward speed limit, in [m/s]
    double u_reverse_max = 0.3;       // backward speed limit, in [m/s]
    double omega_max = 1.0;           // angular rate limit, in [rad/s]
    double accel_max = 1.0;           // |du/dt| when speeding up or slowing on command, in [m/s²]
    double stop_decel = 4.0;          // |du/dt| when stopping for a fault or a neutral stick, in [m/s²]
    double omega_accel_max = 4.0;     // |dω/dt|, in [rad/s²]
    double force_max = 2.31;          // force norm cap, in [N] (α f_max of the paper: 0.7 * 3.3)
    double force_rate_max = 30.0;     // force rise rate, in [N/s]
    double feature_hold_time = 0.4;   // how long lost features are held, in [s]
    bool predict_held_features = true;  // held features follow the commanded motion (eq 7), else frozen
    double feature_predict_time = 3.0;  // Degraded: the law runs on predicted features this long, in [s]
    double min_confidence = 0.2;      // features below this confidence count as lost, in [0, 1]
    double degraded_u_max = 0.15;     // speed limit once features are lost, in [m/s]
    double degraded_omega_max = 0.3;  // turn-rate limit once blind (no law), times (1 - h), in [rad/s]
    double blind_crawl_time = 1.0;    // blind (no law) this long -> stop until a corridor is seen, in [s]
    double cue_force = 0.8;           // amplitude of the feature-loss cue on f_x, in [N]
    double cue_hz = 4.0;              // its pulse rate, in [Hz]
    double absurd_command = 10.0;     // |u_op| or |ω_op| above this is a device fault, in SI units
    double max_abs_theta_m = 1.25;    // |θ_m| above this is not a corridor median line, in [rad]
    double max_abs_x_f = 2.0;         // |x_f| above this is not a usable vanishing point, normalized
    double feature_jump = 0.15;       // change of x_f or θ_m always accepted between frames (normalized, rad)
    double feature_rate = 2.0;        // plus this per second since the last good features, in [1/s], [rad/s]
    double prediction_rate = 0.25;    // the same for predicted held features, in [1/s], [rad/s]
    double feature_confirm_time = 1.0;   // a new feature track must agree with itself this long, in [s]
    double feature_reanchor_time = 1.0;  // a track contradicting the features in use replaces them after, in [s]
    double reanchor_time = 2.0;       // a new stamp-to-receipt offset must hold this long to be trusted, in [s]
    double bad_clock_dt = 0.1;        // braking step per tick while the loop clock is broken, in [s]
    double odom_timeout = 0.2;        // measured chair velocity older than this is not used, in [s]

    // Throws wvs::Error naming the first bad field (and the SafetyCaps bound it breaks).
    void validate() const;
    // frame_timeout = min(3 / fps, 0.3).
    static SafetyParams for_frame_rate(double fps);
};

enum class SafetyState : int {
    WaitingForNeutral = 0,  // interlock: fresh inputs needed, then a neutral stick
    Active = 1,             // features fresh (or held), the assistance law runs
    Degraded = 2,           // features lost beyond the hold time: slow, no correction, cue force
    Stopping = 3,           // stale input or fault: braking to zero, disarmed
};

// Bits of SafetyOutput::reasons.
enum SafetyReason : std::uint32_t {
    kStaleFrame = 1u << 0,
    kStaleJoystick = 1u << 1,
    kBadUserInput = 1u << 2,
    kBadTime = 1u << 3,
    kBadFeatures = 1u << 4,
    kFeaturesHeld = 1u << 5,
    kFeaturesLost = 1u << 6,
    kNeutralStick = 1u << 7,
    kReversalBlocked = 1u << 8,
    kLimited = 1u << 9,
    kControllerError = 1u << 10,
    kNotArmed = 1u << 11,
    kFeatureOutlier = 1u << 12,
    kFrozenFrame = 1u << 13,        // a new frame identical to the one before: not fresh
    kFrameStampFault = 1u << 14,    // the camera's stamps are non-finite, backwards or off the receipt clock
    kJoystickStampFault = 1u << 15, // the same for the joystick's stamps
    kDeadman = 1u << 16,            // the dead-man switch is released
    kFeaturesUnconfirmed = 1u << 17,  // a new feature track is not yet trusted (feature_confirm_time)
    kFeatureConflict = 1u << 18,      // readings agreeing with each other contradict the features held
    kFeaturesReanchored = 1u << 19,   // this tick a contradicting track replaced the features in use
    kBlindStop = 1u << 20,            // blind (no law) for longer than blind_crawl_time: stopped
};

struct SafetyInput {
    double t = 0.0;              // the loop's monotonic clock at this tick, in [s]
    double frame_t = -INFINITY;  // when the loop received the frame these features come from, loop clock, in [s]
    double joystick_t = -INFINITY;  // when the loop received the newest joystick reading, loop clock, in [s]
    std::optional<double> frame_stamp;     // the camera's stamp of that frame (capture time), its clock, in [s]
    std::optional<double> joystick_stamp;  // the device's stamp of that reading, its clock, in [s]
    std::uint64_t frame_digest = 0;  // a hash of the frame's pixels (0: not computed); equal to the last: frozen
    bool enabled = true;         // the dead-man switch is held (true for a device without one)
    // The chair's measured velocity (odometry), when there is one: held features are then predicted from
    // what the chair does, not from what it was told (a chair that lags, slips or is blocked).
    double odom_t = -INFINITY;   // when the loop received it, loop clock, in [s]
    double odom_u = 0.0;         // in [m/s]
    double odom_omega = 0.0;     // in [rad/s]
    double u_op = 0.0;         // user's forward command, in [m/s]
    double omega_op = 0.0;     // user's angular command, in [rad/s]
    Features s;                // the newest features (x_f, y_f, θ_m, ρ_m are read; NaN: not measured)
    bool features_valid = false;  // the newest frame gave both features of the law (x_f and θ_m)
    double confidence = 0.0;   // their confidence, in [0, 1]
    // The corridor width the perception measured over its last frames (CorridorFeatures.recent_width_m), in
    // [m]; NaN: none. Taken with the features it came with: the law's θ_m intervals then use it
    // (ControlParams.measured_width, measured_corridor_width.hpp), held and predicted features keep theirs.
    double corridor_width_m = NAN;
};

struct SafetyOutput {
    double u = 0.0;                 // command to the motors, in [m/s]
    double omega = 0.0;             // in [rad/s]
    Eigen::Vector2d force{0, 0};    // to the device, force frame, in [N]
    SafetyState state = SafetyState::WaitingForNeutral;
    std::uint32_t reasons = 0;      // SafetyReason bits
    bool must_stop = false;         // a rule requires the chair to be stopping or stopped
    bool law_ran = false;           // `control` holds this tick's law output
    ControlOutput control;          // the paper's law, before the safety rules
    double corridor_width_m = NAN;  // W_cor of the law's θ_m intervals this tick, in [m]
    double feature_age = 0.0;       // time since the last good features, in [s]
    bool odom_used = false;         // held features were predicted from the measured velocity this tick
    InputFreshness frame_freshness = InputFreshness::NoMessage;     // the camera stream's verdict
    InputFreshness joystick_freshness = InputFreshness::NoMessage;  // the joystick stream's verdict

    std::string reasons_string() const;
};

class SafetySupervisor {
public:
    SafetySupervisor(const AssistanceController& controller, const SafetyParams& params);

    // One tick. Never throws for bad input values; its outputs are always finite and within the limits.
    SafetyOutput step(const SafetyInput& in);

    // Forget everything: back to the start-up interlock.
    void reset();

    // Live tuning (a rehabilitation team's dynamic_reconfigure): the law's parameters (α, λ, margins, x_f
    // limits, the configured corridor_width, ...) are replaced between two ticks; the rules' state (armed, held
    // features and the width measured with them, ramps) is kept,
    // and every output stays within this supervisor's SafetyParams, which do not change. Throws wvs::Error
    // naming the bad field and keeps the parameters in force.
    void set_control_params(const ControlParams& control);

    const SafetyParams& params() const { return params_; }
    // The law as it ran last: its params().corridor_width is the one in use (measured or configured).
    const AssistanceController& controller() const { return controller_; }
    // The configured W_cor (ControlParams.corridor_width as given), in [m].
    double configured_corridor_width() const { return configured_width_; }
    bool armed() const { return armed_; }

private:
    AssistanceController controller_;
    SafetyParams params_;
    bool armed_ = false;
    bool have_time_ = false;
    double last_t_ = 0.0;
    double u_ = 0.0, omega_ = 0.0;
    Eigen::Vector2d force_{0, 0};
    bool have_features_ = false;
    bool ever_trusted_ = false;  // features have been trusted since start-up (or reset)
    bool blind_ = false;         // Degraded without the law (no prediction in use) since blind_t_
    double blind_t_ = 0.0;       // loop clock, in [s]
    double features_t_ = 0.0;
    Features held_;  // the last good features, predicted from the motion since (rule 5)
    double held_width_ = NAN;  // the corridor width measured with them (SafetyInput.corridor_width_m), in [m]
    double configured_width_ = 0.0;  // ControlParams.corridor_width as given, in [m]
    // Candidate track (rule 5): consecutive good readings not yet trusted.
    bool have_candidate_ = false;
    double candidate_t0_ = 0.0, candidate_t_ = 0.0;  // its first and newest reading, loop clock, in [s]
    int candidate_n_ = 0;                            // readings in it
    double candidate_x_f_ = 0.0, candidate_theta_m_ = 0.0;  // its newest reading
    double last_h_ = 0.0;  // largest activation max(h_xf, h_θm) of the law's last run, in [0, 1]
    InputClock frame_clock_, joystick_clock_;
    bool have_frame_ = false;
    double last_frame_t_ = 0.0;       // receipt time of the newest frame seen (frozen or not)
    double fresh_frame_t_ = -INFINITY;  // receipt time of the newest frame that was not frozen
    std::uint64_t last_digest_ = 0;
};

const char* to_string(SafetyState s);

}  // namespace wvs

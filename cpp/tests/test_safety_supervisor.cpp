// Each safety rule of safety_supervisor.hpp, with a test that fails when the rule is broken.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "corridor_projection.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/safety/safety_supervisor.hpp"

using namespace wvs;

namespace {
constexpr double kDt = 1.0 / 30.0;

struct Rig {
    AssistanceController ctl{ControlParams::paper_defaults()};
    SafetyParams sp{};
    SafetySupervisor sup{ctl, sp};
    double t = 0.0;
    // Features of a chair near the right wall (only θ_m active): the law alone would turn it.
    SafetyInput in() const {
        SafetyInput i;
        i.t = t;
        i.frame_t = t;
        i.joystick_t = t;
        i.features_valid = true;
        i.confidence = 1.0;
        const Interval& th = ctl.theta_interval();
        i.s.theta_m = 0.5 * (th.safe_max + th.max);
        i.s.x_f = 0.0;
        i.s.y_f = -0.05;
        i.s.rho_m = i.s.y_f * std::sin(i.s.theta_m);
        return i;
    }
    SafetyOutput tick(SafetyInput i) {
        i.t = t;
        t += kDt;
        return sup.step(i);
    }
    SafetyOutput tick(double u_op, double omega_op) {
        SafetyInput i = in();
        i.u_op = u_op;
        i.omega_op = omega_op;
        return tick(i);
    }
    // One tick of a frame without features, the user commanding u_op forward.
    SafetyOutput tick_without_features(double u_op) {
        SafetyInput i = in();
        i.u_op = u_op;
        i.features_valid = false;
        return tick(i);
    }
    // n such ticks; the last output.
    SafetyOutput lose_features(double u_op, int n) {
        SafetyOutput o;
        for (int k = 0; k < n; ++k) o = tick_without_features(u_op);
        return o;
    }
    // Neutral ticks with the features of `i` for feature_confirm_time: the supervisor arms and trusts them
    // (rule 5: a new feature track must agree with itself that long before the law acts on it).
    SafetyOutput confirm(SafetyInput i) {
        i.u_op = i.omega_op = 0.0;
        SafetyOutput o;
        for (double t0 = t; t <= t0 + sup.params().feature_confirm_time + 1e-9;) {
            i.frame_t = i.joystick_t = t;
            o = tick(i);
        }
        return o;
    }
    SafetyOutput confirm() { return confirm(in()); }
    // Neutral until the features are confirmed, then drive for n ticks.
    SafetyOutput arm_and_drive(double u_op, int n = 60) {
        confirm();
        SafetyOutput o;
        for (int k = 0; k < n; ++k) o = tick(u_op, 0.0);
        return o;
    }
};
}  // namespace

TEST(Safety, StartupInterlockNoMotionWithADeflectedStickUntilNeutralSeen) {
    Rig r;
    for (int k = 0; k < 90; ++k) {
        const SafetyOutput o = r.tick(0.6, 0.3);
        ASSERT_EQ(o.u, 0.0) << "tick " << k;
        ASSERT_EQ(o.omega, 0.0);
        ASSERT_EQ(o.force.norm(), 0.0);
        ASSERT_EQ(o.state, SafetyState::WaitingForNeutral);
    }
    r.tick(0.0, 0.0);  // neutral seen
    SafetyOutput o;
    for (int k = 0; k < 30; ++k) o = r.tick(0.6, 0.0);
    EXPECT_GT(o.u, 0.3);
    EXPECT_EQ(o.state, SafetyState::Active);
}

TEST(Safety, NeutralStickStopsEvenWhereTheLawWouldTurnTheChair) {
    Rig r;
    r.arm_and_drive(0.5);
    SafetyOutput o;
    for (int k = 0; k < 30; ++k) o = r.tick(0.0, 0.0);
    ASSERT_TRUE(o.law_ran);
    EXPECT_GT(std::abs(o.control.omega), 1e-3) << "eq (13) alone would rotate the chair (paper-notes 6)";
    EXPECT_EQ(o.u, 0.0);
    EXPECT_EQ(o.omega, 0.0);
    EXPECT_EQ(o.force.norm(), 0.0);
    EXPECT_TRUE(o.reasons & kNeutralStick);
}

TEST(Safety, CorrectionAtStandstillOnlyWhenConfiguredExplicitly) {
    Rig r;
    r.sp.allow_correction_at_standstill = true;
    r.sup = SafetySupervisor(r.ctl, r.sp);
    r.confirm();
    SafetyOutput o;
    for (int k = 0; k < 30; ++k) o = r.tick(0.0, 0.0);
    EXPECT_GT(std::abs(o.omega), 1e-3);
}

TEST(Safety, LostCameraStopsWithinTimeoutPlusBoundedBrakingAndNeedsNeutralToResume) {
    Rig r;
    const SafetyOutput cruising = r.arm_and_drive(0.6);
    ASSERT_GT(cruising.u, 0.5);
    const double last_frame = r.t - kDt;
    double stopped_at = -1.0, prev_u = cruising.u;
    for (int k = 0; k < 60; ++k) {
        SafetyInput i = r.in();
        i.u_op = 0.6;
        i.frame_t = last_frame;  // no new frames
        const SafetyOutput o = r.tick(i);
        ASSERT_LE(prev_u - o.u, r.sp.stop_decel * kDt + 1e-9) << "bounded deceleration";
        prev_u = o.u;
        if (o.u == 0.0 && o.omega == 0.0 && stopped_at < 0) stopped_at = r.t - kDt;
    }
    ASSERT_GT(stopped_at, 0.0);
    EXPECT_LE(stopped_at - last_frame, 0.5) << "zero command within 0.5 s of the last frame";
    // Frames come back but the stick is still deflected: stays stopped.
    for (int k = 0; k < 30; ++k) ASSERT_EQ(r.tick(0.6, 0.0).u, 0.0);
    r.tick(0.0, 0.0);
    SafetyOutput o;
    for (int k = 0; k < 20; ++k) o = r.tick(0.6, 0.0);
    EXPECT_GT(o.u, 0.0);
}

TEST(Safety, LostJoystickStopsAndNeverReplaysTheLastDeflection) {
    Rig r;
    r.arm_and_drive(0.6);
    const double last_joy = r.t - kDt;
    SafetyOutput o;
    for (int k = 0; k < 30; ++k) {
        SafetyInput i = r.in();
        i.u_op = 0.6;  // the stale reading
        i.joystick_t = last_joy;
        o = r.tick(i);
    }
    EXPECT_EQ(o.u, 0.0);
    EXPECT_TRUE(o.must_stop);
    EXPECT_TRUE(o.reasons & kStaleJoystick);
}

TEST(Safety, NonFiniteAndAbsurdUserCommandsAreFaultsNotMotion) {
    for (double bad : {double(NAN), double(INFINITY), -double(INFINITY), 1e6}) {
        Rig r;
        r.arm_and_drive(0.5);
        SafetyOutput o;
        for (int k = 0; k < 30; ++k) o = r.tick(bad, bad);
        EXPECT_EQ(o.u, 0.0) << bad;
        EXPECT_EQ(o.omega, 0.0) << bad;
        EXPECT_TRUE(o.reasons & kBadUserInput);
        EXPECT_TRUE(std::isfinite(o.force(0)) && std::isfinite(o.force(1)));
    }
}

TEST(Safety, CorrectionNeverTurnsForwardIntoReverse) {
    Rig r;
    // Both features far out, near the left wall and heading into it: the law's u is the correction
    // alone and negative (it backs away).
    SafetyInput i = r.in();
    i.s.x_f = 0.95;
    i.s.theta_m = r.ctl.theta_interval().min - 0.2;
    i.s.rho_m = i.s.x_f * std::cos(i.s.theta_m) + i.s.y_f * std::sin(i.s.theta_m);
    r.confirm(i);  // neutral, the same features: arms and trusts them
    i.u_op = 0.3;
    SafetyOutput o;
    bool law_reversed = false;
    for (int k = 0; k < 60; ++k) {
        i.frame_t = i.joystick_t = r.t;  // fresh inputs every tick
        o = r.tick(i);
        law_reversed |= o.law_ran && o.control.u < 0.0;
        ASSERT_GE(o.u, 0.0) << "tick " << k;
    }
    EXPECT_TRUE(law_reversed) << "the case must exercise a reversing correction";
    EXPECT_TRUE(o.reasons & kReversalBlocked);
}

TEST(Safety, SpeedAccelerationAndRateLimits) {
    Rig r;
    r.tick(0.0, 0.0);
    double prev_u = 0.0, prev_w = 0.0;
    for (int k = 0; k < 120; ++k) {
        const SafetyOutput o = r.tick(3.0, k < 60 ? 5.0 : -5.0);
        ASSERT_LE(o.u, r.sp.u_max + 1e-12);
        ASSERT_LE(std::abs(o.omega), r.sp.omega_max + 1e-12);
        ASSERT_LE(o.u - prev_u, r.sp.accel_max * kDt + 1e-12);
        ASSERT_LE(std::abs(o.omega - prev_w), r.sp.omega_accel_max * kDt + 1e-12);
        prev_u = o.u;
        prev_w = o.omega;
    }
}

TEST(Safety, ForceIsCappedAndRisesAtBoundedRate) {
    Rig r;
    r.sp.force_max = 1.0;
    r.sup = SafetySupervisor(r.ctl, r.sp);
    SafetyInput i = r.in();
    i.s.x_f = 0.95;
    i.s.theta_m = r.ctl.theta_interval().min - 0.2;  // law force (-2.31, 2.31) N, norm 3.27 N
    i.s.rho_m = i.s.x_f * std::cos(i.s.theta_m) + i.s.y_f * std::sin(i.s.theta_m);
    r.confirm(i);  // neutral, the same features: arms and trusts them
    i.u_op = 0.3;
    double prev = 0.0;
    for (int k = 0; k < 30; ++k) {
        i.frame_t = i.joystick_t = r.t;
        const SafetyOutput o = r.tick(i);
        ASSERT_LE(o.force.norm(), 1.0 + 1e-12);
        ASSERT_LE(o.force.norm() - prev, r.sp.force_rate_max * kDt + 1e-9);
        prev = o.force.norm();
    }
    EXPECT_NEAR(prev, 1.0, 1e-9);
}

TEST(Safety, LostFeaturesAreHeldBrieflyThenSpeedIsLimitedWithACue) {
    Rig r;
    r.arm_and_drive(0.6);
    bool held_seen = false, cue_seen = false;
    double t_lost = r.t;
    SafetyOutput o;
    for (int k = 0; k < 90; ++k) {
        o = r.tick_without_features(0.6);
        const double age = r.t - kDt - t_lost;
        if (age < r.sp.feature_hold_time - 1e-9) {
            ASSERT_TRUE(o.law_ran) << "held features keep the assistance running";
            held_seen |= (o.reasons & kFeaturesHeld) != 0;
        } else if (age > r.sp.feature_hold_time + 0.6) {
            ASSERT_EQ(o.state, SafetyState::Degraded);
            ASSERT_LE(o.u, r.sp.degraded_u_max + 1e-12);
            cue_seen |= o.force(0) < 0.0;
        }
    }
    EXPECT_TRUE(held_seen);
    EXPECT_TRUE(cue_seen);
    EXPECT_TRUE(o.reasons & kFeaturesLost);
}

// Rule 5, degraded: the law keeps running on predicted features for feature_predict_time, under the
// degraded speed limit and with the cue; then the correction is off and the speed limit shrinks with the
// last activation h: degraded_u_max (1 - h). Mid-corridor (h = 0) the chair crawls; blind at the wall with a
// frozen hold (h = 1 to the end) it stops.
TEST(Safety, DegradedRunsTheLawOnPredictionsThenSlowsByTheLastActivation) {
    struct Case {
        double theta_frac;  // θ_m between safe_max (0) and the tolerated max (1); < 0: mid-corridor
        bool predict;
    };
    for (const Case c : {Case{-1.0, true}, Case{0.5, true}, Case{1.2, false}}) {
        Rig r;
        r.sp.feature_predict_time = 1.0;
        r.sp.predict_held_features = c.predict;
        r.sp.blind_crawl_time = 3.0;  // the crawl outlasts this test (its stop: BlindTooLongStops...)
        r.sup = SafetySupervisor(r.ctl, r.sp);
        const Interval& th = r.ctl.theta_interval();
        auto at = [&](bool valid) {
            SafetyInput i = r.in();
            i.s.theta_m = c.theta_frac < 0 ? 0.5 * (th.safe_min + th.safe_max)
                                         : th.safe_max + c.theta_frac * (th.max - th.safe_max);
            i.s.rho_m = i.s.y_f * std::sin(i.s.theta_m);
            i.u_op = 0.6;
            i.features_valid = valid;
            return i;
        };
        r.confirm(at(true));
        SafetyOutput o;
        for (int k = 0; k < 30; ++k) o = r.tick(at(true));
        const double t_lost = r.t;
        double h_last = 0.0;
        bool predicted_seen = false, blind_seen = false;
        for (int k = 0; k < 75; ++k) {
            o = r.tick(at(false));
            const double age = r.t - t_lost;  // the supervisor's feature_age: since the last good tick
            if (o.law_ran) h_last = std::max(o.control.h(0), o.control.h(1));
            if (c.predict && age > r.sp.feature_hold_time + 0.2 && age < r.sp.feature_predict_time - 1e-9) {
                ASSERT_EQ(o.state, SafetyState::Degraded);
                ASSERT_TRUE(o.law_ran) << "the correction runs on the prediction, age " << age;
                ASSERT_TRUE(o.reasons & kFeaturesLost);
                ASSERT_LE(std::abs(o.u), r.sp.degraded_u_max + 1e-12);
                ASSERT_LE(o.force(0), 0.0) << "the cue, not the guidance force";
                ASSERT_EQ(o.force(1), 0.0);
                predicted_seen = true;
            } else if (age > r.sp.feature_predict_time + 0.3) {
                ASSERT_FALSE(o.law_ran);
                ASSERT_EQ(o.state, SafetyState::Degraded);
                ASSERT_LE(std::abs(o.u), r.sp.degraded_u_max * (1.0 - h_last) + 1e-9) << "h " << h_last;
                blind_seen = true;
            }
        }
        EXPECT_EQ(predicted_seen, c.predict);
        EXPECT_TRUE(blind_seen);
        if (c.theta_frac < 0) {
            EXPECT_EQ(h_last, 0.0);
            EXPECT_NEAR(o.u, r.sp.degraded_u_max, 1e-9) << "mid-corridor: crawl";
        } else if (c.theta_frac > 1) {
            EXPECT_EQ(h_last, 1.0);
            EXPECT_EQ(o.u, 0.0) << "blind at the wall: stop";
        } else {
            EXPECT_GT(h_last, 0.0);
            EXPECT_LT(o.u, r.sp.degraded_u_max);
        }
    }
}

// The continuity gate holds for as long as predicted features are in use, not only for the hold time: in
// the simulator a frame 0.5 s into a loss (θ_m -1.14 for a true -0.64) was accepted and re-armed the law on it.
TEST(Safety, AnOutlierIsRejectedWhileFeaturesArePredictedAndAConsistentOneAccepted) {
    Rig r;
    r.arm_and_drive(0.5, 30);
    SafetyOutput o = r.lose_features(0.5, 15);  // 0.5 s lost: past the 0.4 s hold, inside the prediction time
    ASSERT_EQ(o.state, SafetyState::Degraded);
    ASSERT_TRUE(o.law_ran);
    const double predicted = o.control.error(1) + r.ctl.theta_star();
    SafetyInput bad = r.in();
    bad.u_op = 0.5;
    bad.s.theta_m = predicted - 0.5;
    bad.s.rho_m = bad.s.y_f * std::sin(bad.s.theta_m);
    o = r.tick(bad);
    EXPECT_TRUE(o.reasons & kFeatureOutlier);
    EXPECT_EQ(o.state, SafetyState::Degraded) << "an outlier does not re-arm the law";
    SafetyInput near = bad;
    near.s.theta_m = predicted + 0.05;
    near.s.rho_m = near.s.y_f * std::sin(near.s.theta_m);
    near.frame_t = near.joystick_t = r.t;
    o = r.tick(near);
    EXPECT_FALSE(o.reasons & kFeatureOutlier);
    EXPECT_EQ(o.state, SafetyState::Active);
}

// Rule 4 over rule 5: a released stick stops the chair in the Degraded state too, although the law keeps
// running on predicted features there (near the wall it would turn the chair on its own).
TEST(Safety, ANeutralStickStopsTheChairWhileTheLawRunsOnPredictions) {
    Rig r;
    r.arm_and_drive(0.6, 30);
    SafetyOutput o = r.lose_features(0.6, 20);  // 0.67 s without features: Degraded, law on the prediction
    ASSERT_EQ(o.state, SafetyState::Degraded);
    ASSERT_TRUE(o.law_ran);
    for (int k = 0; k < 30; ++k) {
        o = r.tick_without_features(0.0);  // released: u_op = omega_op = 0
        ASSERT_EQ(o.force.norm(), 0.0) << "tick " << k;
        ASSERT_TRUE(o.must_stop);
    }
    EXPECT_EQ(o.u, 0.0);
    EXPECT_EQ(o.omega, 0.0);
    EXPECT_TRUE(o.reasons & kNeutralStick);
}

TEST(Safety, LowConfidenceAndNonFiniteFeaturesCountAsLost) {
    Rig r;
    r.arm_and_drive(0.6);
    SafetyOutput o;
    for (int k = 0; k < 60; ++k) {
        SafetyInput i = r.in();
        i.u_op = 0.6;
        if (k % 2) i.confidence = 0.05;
        else i.s.theta_m = NAN;
        o = r.tick(i);
    }
    EXPECT_EQ(o.state, SafetyState::Degraded);
    EXPECT_LE(o.u, r.sp.degraded_u_max + 1e-12);
}

TEST(Safety, AnOutlierFrameIsNeverHeldAndGoodFeaturesAreReacquired) {
    Rig r;
    r.sp.predict_held_features = false;  // frozen hold: the held features must be exactly the good ones
    r.sup = SafetySupervisor(r.ctl, r.sp);
    r.arm_and_drive(0.5, 30);
    const SafetyInput good = r.in();
    // One frame marked valid but far off (the simulator saw θ_m = -1.34 for a true -0.58), then lost frames.
    SafetyInput bad = r.in();
    bad.u_op = 0.5;
    bad.s.theta_m = good.s.theta_m - 0.9;
    bad.s.rho_m = bad.s.y_f * std::sin(bad.s.theta_m);
    SafetyOutput o = r.tick(bad);
    EXPECT_TRUE(o.reasons & kFeatureOutlier);
    ASSERT_TRUE(o.law_ran);
    EXPECT_NEAR(o.control.error(1), good.s.theta_m - r.ctl.theta_star(), 1e-12) << "the held features are the good ones";
    for (int k = 0; k < 5; ++k) {
        o = r.tick_without_features(0.5);
        ASSERT_TRUE(o.law_ran);
        EXPECT_NEAR(o.control.error(1), good.s.theta_m - r.ctl.theta_star(), 1e-12);
    }
    // Implausible values are rejected even without earlier features; after the hold time a new, consistent
    // reading is accepted again.
    Rig fresh;
    SafetyInput wild = fresh.in();
    wild.s.theta_m = 1.44;
    fresh.tick(0.0, 0.0);
    EXPECT_TRUE(fresh.tick(wild).reasons & kFeatureOutlier);
    SafetyInput moved = r.in();
    moved.u_op = 0.5;
    moved.s.theta_m = good.s.theta_m - 0.5;
    moved.s.rho_m = moved.s.y_f * std::sin(moved.s.theta_m);
    for (int k = 0; k < 30; ++k) {
        moved.frame_t = moved.joystick_t = r.t;
        o = r.tick(moved);
    }
    EXPECT_FALSE(o.reasons & kFeatureOutlier);
    EXPECT_NEAR(o.control.error(1), moved.s.theta_m - r.ctl.theta_star(), 1e-12);
}

// Rule 5, prediction: while features are lost, the held ones follow the commanded motion. Checked against
// an independent projection of the corridor (corridor_projection.hpp) for the pose the chair reaches
// under the supervisor's own commands: a turning chair must not look as if it were still where it was.
namespace {
// x_f, y_f, θ_m, ρ_m of the corridor's centre line seen from chair pose q (corridor_projection.hpp).
Eigen::Vector4d features_of(const wvs_test::Pose& q) {
    const ControlParams cp = ControlParams::paper_defaults();
    const CameraMount& m = cp.mount;
    const Eigen::Vector2d vp = wvs_test::vanishing_point(q);
    const Eigen::Vector2d line = wvs_test::floor_line(q, m, 0.0);  // the corridor's centre line
    return Eigen::Vector4d(vp.x(), vp.y(), line.y(), line.x());    // x_f, y_f, θ_m, ρ_m
}

// A tick's inputs at the rig's time: a fresh frame seen from `pose` (its features valid or not), the stick.
SafetyInput seen_from(const Rig& r, const wvs_test::Pose& pose, double u_op, double w_op, bool valid) {
    const Eigen::Vector4d s = features_of(pose);
    SafetyInput i;
    i.frame_t = i.joystick_t = r.t;
    i.u_op = u_op;
    i.omega_op = w_op;
    i.features_valid = valid;
    i.confidence = 1.0;
    i.s.x_f = s(0), i.s.y_f = s(1), i.s.theta_m = s(2), i.s.rho_m = s(3);
    return i;
}
}  // namespace

TEST(Safety, HeldFeaturesFollowTheCommandedMotionLikeTheReprojectedCorridor) {
    for (const double omega_op : {0.5, -0.5, 0.0}) {
        Rig r;
        wvs_test::Pose pose{0.0, 0.0, 0.0};  // on the centre line: both features start in their safe intervals
        auto input = [&](double u_op, double w_op, bool valid) { return seen_from(r, pose, u_op, w_op, valid); };
        auto advance = [&](const SafetyOutput& o) {  // unicycle, the command held over the tick
            pose = {pose.x + o.u * std::cos(pose.psi) * kDt, pose.y + o.u * std::sin(pose.psi) * kDt,
                    pose.psi + o.omega * kDt};
        };
        for (double t0 = r.t; r.t <= t0 + r.sp.feature_confirm_time + 1e-9;)
            advance(r.tick(input(0.0, 0.0, true)));  // neutral until the features are trusted
        for (int k = 0; k < 10; ++k) advance(r.tick(input(0.6, omega_op, true)));
        const Eigen::Vector4d at_loss = features_of(pose);
        SafetyOutput o;
        for (int k = 0; k < 9; ++k) {  // 0.3 s without features, inside the 0.4 s hold
            o = r.tick(input(0.6, omega_op, false));
            advance(o);
        }
        ASSERT_TRUE(o.law_ran);
        ASSERT_TRUE(o.reasons & kFeaturesHeld);
        // o.control ran on the features predicted up to this tick, i.e. for the pose before advance(o).
        const wvs_test::Pose before{pose.x - o.u * std::cos(pose.psi - o.omega * kDt) * kDt,
                                    pose.y - o.u * std::sin(pose.psi - o.omega * kDt) * kDt,
                                    pose.psi - o.omega * kDt};
        const Eigen::Vector4d truth = features_of(before);
        const double x_f_held = o.control.error(0) + 0.0;  // x_f* = 0
        const double theta_held = o.control.error(1) + r.ctl.theta_star();
        EXPECT_NEAR(x_f_held, truth(0), 0.01) << "omega_op " << omega_op;
        EXPECT_NEAR(theta_held, truth(2), 0.01) << "omega_op " << omega_op;
        if (omega_op != 0.0) {  // the frozen value would be far off
            EXPECT_GT(std::abs(at_loss(0) - truth(0)), 0.1) << "omega_op " << omega_op;
        }
    }
}

TEST(Safety, FuzzedInputsGiveFiniteBoundedOutputsAndNeverThrow) {
    Rig r;
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> U(-3.0, 3.0);
    std::uniform_int_distribution<int> pick(0, 9);
    const double specials[] = {NAN, INFINITY, -INFINITY, 1e308, -1e308, 0.0};
    auto val = [&]() { return pick(rng) == 0 ? specials[pick(rng) % 6] : U(rng); };
    for (int k = 0; k < 20000; ++k) {
        SafetyInput i;
        i.t = pick(rng) == 0 ? val() : r.t;
        r.t += kDt;
        i.frame_t = pick(rng) < 8 ? i.t : val();
        i.joystick_t = pick(rng) < 8 ? i.t : val();
        i.u_op = val();
        i.omega_op = val();
        i.features_valid = pick(rng) < 7;
        i.confidence = val();
        i.s.x_f = val();
        i.s.y_f = val();
        i.s.theta_m = val();
        i.s.rho_m = val();
        SafetyOutput o;
        ASSERT_NO_THROW(o = r.sup.step(i));
        ASSERT_TRUE(std::isfinite(o.u) && std::isfinite(o.omega) && o.force.allFinite());
        ASSERT_LE(o.u, r.sp.u_max + 1e-12);
        ASSERT_GE(o.u, -r.sp.u_reverse_max - 1e-12);
        ASSERT_LE(std::abs(o.omega), r.sp.omega_max + 1e-12);
        ASSERT_LE(o.force.norm(), r.sp.force_max + 1e-12);
    }
}

// ---- Time the supervisor owns (issue 10): the loop's clock, receipts, stamps that lie --------------------
namespace {
// Drives at 0.5 m/s on the loop clock with stamps = receipt + offset(k); returns the ticks until u = ω = 0
// after tick `onset` (or -1), and checks that u stays 0 after that.
int ticks_to_stop(const std::function<void(SafetyInput&, int)>& lie, int onset, int total = 200) {
    Rig r;
    r.tick(0.0, 0.0);
    int stopped_at = -1;
    for (int k = 0; k < total; ++k) {
        SafetyInput i = r.in();
        i.u_op = 0.5;
        i.frame_stamp = r.t;
        i.joystick_stamp = r.t;
        if (k >= onset) lie(i, k);
        i.t = r.t;
        const SafetyOutput o = r.sup.step(i);
        r.t += kDt;
        EXPECT_TRUE(std::isfinite(o.u) && std::isfinite(o.omega) && o.force.allFinite());
        if (k >= onset && stopped_at < 0 && o.u == 0.0 && o.omega == 0.0) stopped_at = k;
        if (stopped_at >= 0) {
            EXPECT_EQ(o.u, 0.0) << "moved again at tick " << k;
        }
    }
    return stopped_at < 0 ? -1 : stopped_at - onset;
}
}  // namespace

TEST(Safety, CameraStampsThatJumpBackOrAheadStopTheChairAtTheStopDeceleration) {
    const int onset = 60;
    // 0.5 m/s at 4 m/s² is 0.125 s of braking: 4 ticks at 30 Hz, plus the tick that sees the lie.
    for (double jump : {-10.0, 1e6}) {
        const int n = ticks_to_stop([&](SafetyInput& i, int) { i.frame_stamp = *i.frame_stamp + jump; }, onset, 120);
        ASSERT_GE(n, 0) << jump;
        EXPECT_LE(n * kDt, 0.2) << jump;
    }
}

TEST(Safety, NonFiniteStampsAndAJoystickSkewOfOneSecondStopTheChair) {
    const int onset = 60;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_LE(ticks_to_stop([&](SafetyInput& i, int) { i.frame_stamp = nan; }, onset, 120) * kDt, 0.2);
    EXPECT_LE(ticks_to_stop([&](SafetyInput& i, int) { i.joystick_stamp = nan; }, onset, 120) * kDt, 0.2);
    for (double skew : {1.0, -1.0}) {
        const int n = ticks_to_stop([&](SafetyInput& i, int) { i.joystick_stamp = *i.joystick_stamp + skew; }, onset, 120);
        ASSERT_GE(n, 0);
        EXPECT_LE(n * kDt, 0.2);
    }
}

TEST(Safety, ALoopClockThatIsNaNOrGoesBackStillBrakesToZero) {
    // The command must reach zero: braking advances by bad_clock_dt per tick when the clock is broken.
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), -10.0}) {
        Rig r;
        SafetyOutput o = r.arm_and_drive(0.5, 60);
        ASSERT_GT(o.u, 0.45);
        const double t_bad = std::isnan(bad) ? bad : r.t + bad;
        int k = 0;
        for (; k < 60 && o.u != 0.0; ++k) {
            SafetyInput i = r.in();
            i.u_op = 0.5;
            i.t = t_bad;
            o = r.sup.step(i);
            EXPECT_NE(o.reasons & kBadTime, 0u);
        }
        EXPECT_EQ(o.u, 0.0);
        EXPECT_LE(k, 3) << "ticks to zero with a broken clock";
    }
}

TEST(Safety, AFutureJoystickReceiptFollowedBySilenceStopsAtTheTimeout) {
    Rig r;
    r.arm_and_drive(0.5, 30);
    const double last = r.t;
    SafetyOutput o;
    double stopped = -1;
    for (int k = 0; k < 60; ++k) {
        SafetyInput i = r.in();
        i.u_op = 0.5;
        i.joystick_t = last;              // no new reading after `last`
        i.joystick_stamp = last + 1e6;    // whose stamp says it is from the far future
        o = r.tick(i);
        if (stopped < 0 && o.u == 0.0) stopped = r.t - kDt - last;
    }
    ASSERT_GE(stopped, 0.0);
    EXPECT_LE(stopped, r.sp.joystick_timeout + 0.5 / r.sp.stop_decel + 2 * kDt);
}

TEST(Safety, AFrozenFrameIsNotFreshWhateverItsReceiptTime) {
    Rig r;
    SafetyInput i = r.in();
    i.u_op = 0.0;
    for (int k = 0; k <= r.sp.feature_confirm_time / kDt; ++k) {  // neutral until the features are trusted
        i = r.in();
        i.frame_digest = 1 + static_cast<std::uint64_t>(k);
        r.tick(i);
    }
    SafetyOutput o;
    for (int k = 0; k < 30; ++k) {
        i = r.in();
        i.u_op = 0.5;
        i.frame_digest = 100 + static_cast<std::uint64_t>(k);
        o = r.tick(i);
    }
    ASSERT_GT(o.u, 0.4);
    double stopped = -1;
    const double onset = r.t;
    for (int k = 0; k < 30; ++k) {
        i = r.in();
        i.u_op = 0.5;
        i.frame_digest = 7;  // the same image again and again, with new receipt times
        o = r.tick(i);
        if (k > 0) {
            EXPECT_NE(o.reasons & kFrozenFrame, 0u);
        }
        if (stopped < 0 && o.u == 0.0) stopped = r.t - kDt - onset;
    }
    ASSERT_GE(stopped, 0.0);
    EXPECT_LE(stopped, r.sp.frame_timeout + 0.5 / r.sp.stop_decel + 2 * kDt);
}

TEST(Safety, AnOppositeStickBrakesAtTheStopDecelerationAndNeverAcceleratesAgainstIt) {
    Rig r;
    SafetyOutput o = r.arm_and_drive(0.5, 60);
    ASSERT_GT(o.u, 0.45);
    double prev = o.u;
    int ticks = 0;
    while (o.u > 0.0 && ticks < 30) {
        o = r.tick(-0.3, 0.0);
        EXPECT_LE(o.u, prev);
        EXPECT_NEAR(prev - o.u, std::min(prev, r.sp.stop_decel * kDt), 1e-9) << "brakes at the stop deceleration";
        prev = o.u;
        ++ticks;
    }
    EXPECT_EQ(o.u, 0.0);
    EXPECT_LE(ticks, static_cast<int>(std::ceil(0.5 / (r.sp.stop_decel * kDt))));
    for (int k = 0; k < 30; ++k) o = r.tick(-0.3, 0.0);
    EXPECT_LT(o.u, 0.0) << "from standstill, the chair follows the stick backwards";
}

TEST(Safety, AReleasedDeadManSwitchStopsAndNeedsNeutralToResume) {
    Rig r;
    r.arm_and_drive(0.5, 30);
    SafetyOutput o;
    for (int k = 0; k < 10; ++k) {
        SafetyInput i = r.in();
        i.u_op = 0.5;
        i.enabled = false;
        o = r.tick(i);
        EXPECT_NE(o.reasons & kDeadman, 0u);
    }
    EXPECT_EQ(o.u, 0.0);
    for (int k = 0; k < 10; ++k) o = r.tick(0.5, 0.0);  // button held again, stick still deflected
    EXPECT_EQ(o.u, 0.0) << "no motion without a neutral stick first";
    o = r.arm_and_drive(0.5, 30);
    EXPECT_GT(o.u, 0.4);
}

TEST(Safety, NoParameterLoosensTheCaps) {
    const std::pair<const char*, std::function<void(SafetyParams&)>> loose[] = {
        {"joystick_timeout", [](SafetyParams& p) { p.joystick_timeout = 0.5; }},
        {"frame_timeout", [](SafetyParams& p) { p.frame_timeout = 1e9; }},
        {"u_max", [](SafetyParams& p) { p.u_max = 62.0; }},
        {"omega_max", [](SafetyParams& p) { p.omega_max = 118.0; }},
        {"force_max", [](SafetyParams& p) { p.force_max = 3.08; }},
        {"accel_max", [](SafetyParams& p) { p.accel_max = 5.0; }},
        {"stop_decel", [](SafetyParams& p) { p.stop_decel = 0.5; }},
        {"force_rate_max", [](SafetyParams& p) { p.force_rate_max = 1e3; }},
        {"feature_confirm_time", [](SafetyParams& p) { p.feature_confirm_time = 0.0; }},
        {"feature_reanchor_time", [](SafetyParams& p) { p.feature_reanchor_time = 0.1; }},
    };
    for (const auto& [name, loosen] : loose) {
        SafetyParams p;
        loosen(p);
        try {
            p.validate();
            ADD_FAILURE() << name << " loosened without an error";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
        }
    }
    SafetyParams tight;
    tight.u_max = 0.5;
    tight.joystick_timeout = 0.1;
    EXPECT_NO_THROW(tight.validate());
}

// Held features follow the MEASURED motion when odometry is fresh: a chair that turns at half the commanded
// rate (a lagging or slipping chair) is predicted where it is, not where it was told to go.
TEST(Safety, HeldFeaturesFollowTheOdometryOfAChairThatLagsItsCommand) {
    for (const bool with_odom : {true, false}) {
        Rig r;
        wvs_test::Pose pose{0.0, 0.0, 0.0};
        double u_meas = 0.0, w_meas = 0.0;
        auto input = [&](double u_op, double w_op, bool valid) {
            SafetyInput i = seen_from(r, pose, u_op, w_op, valid);
            if (with_odom) {
                i.odom_t = r.t;
                i.odom_u = u_meas;
                i.odom_omega = w_meas;
            }
            return i;
        };
        auto advance = [&](const SafetyOutput& o) {  // the chair turns at half the commanded rate
            u_meas = o.u;
            w_meas = 0.5 * o.omega;
            pose = {pose.x + u_meas * std::cos(pose.psi) * kDt, pose.y + u_meas * std::sin(pose.psi) * kDt,
                    pose.psi + w_meas * kDt};
        };
        for (double t0 = r.t; r.t <= t0 + r.sp.feature_confirm_time + 1e-9;)
            advance(r.tick(input(0.0, 0.0, true)));  // neutral until the features are trusted
        for (int k = 0; k < 10; ++k) advance(r.tick(input(0.6, 0.6, true)));
        SafetyOutput o;
        for (int k = 0; k < 9; ++k) {
            o = r.tick(input(0.6, 0.6, false));
            advance(o);
        }
        ASSERT_TRUE(o.law_ran);
        EXPECT_EQ(o.odom_used, with_odom);
        // o.control ran on the features predicted for the pose before advance(o)
        const wvs_test::Pose before{pose.x - u_meas * std::cos(pose.psi - w_meas * kDt) * kDt,
                                    pose.y - u_meas * std::sin(pose.psi - w_meas * kDt) * kDt,
                                    pose.psi - w_meas * kDt};
        const double x_f_held = o.control.error(0);
        const double err = std::abs(x_f_held - features_of(before)(0));
        if (with_odom) {
            EXPECT_LT(err, 0.01);
        } else {
            EXPECT_GT(err, 0.03) << "the commanded motion overshoots a lagging chair";
        }
    }
}

// Rule 5, trust needs time (issue 13). The simulator's real-error model (perception_error.yaml) has bursts of
// 8 wrong frames at 15 fps (0.53 s) with x_f off by 0.54-1.38; one at start-up used to become the anchor, and
// the right features after it were refused as outliers against it until the chair hit the wall.
namespace {
constexpr double kDt15 = 1.0 / 15.0;
// A reading of the rig's corridor, or a wrong one (x_f off by 0.9, θ_m by 0.5), at the rig's time.
SafetyInput reading(const Rig& r, bool wrong, double u_op) {
    SafetyInput i = r.in();
    i.u_op = u_op;
    if (wrong) {
        i.s.x_f += 0.9;
        i.s.theta_m -= 0.5;
        i.s.rho_m = i.s.x_f * std::cos(i.s.theta_m) + i.s.y_f * std::sin(i.s.theta_m);
    }
    return i;
}
// The x_f the law ran on (x_f* = 0).
double law_x_f(const SafetyOutput& o) { return o.control.error(0); }
}  // namespace

TEST(Safety, AWrongBurstAtStartUpIsNeverActedOnAndTheRightCorridorTakesOver) {
    Rig r;
    r.tick(reading(r, true, 0.0));  // neutral: arms
    const double t_right = r.t + 8 * kDt15;
    double t_active = -1.0;
    for (int k = 0; k < 45; ++k) {  // 3 s at 15 fps, the stick pushed forward and a little left
        SafetyInput i = reading(r, r.t < t_right, 0.6);
        i.omega_op = 0.2;
        i.t = r.t;
        const SafetyOutput o = r.sup.step(i);
        r.t += kDt15;
        if (o.law_ran) {
            ASSERT_NEAR(law_x_f(o), r.in().s.x_f, 1e-9) << "the law ran on a wrong reading at t " << i.t;
        }
        if (o.state != SafetyState::Active) {
            ASSERT_EQ(o.state, SafetyState::Degraded);
            ASSERT_FALSE(o.law_ran) << "no correction before a track is trusted, t " << i.t;
            ASSERT_TRUE(o.reasons & kFeaturesUnconfirmed);
            ASSERT_TRUE(o.must_stop);
            ASSERT_EQ(o.u, 0.0) << "no corridor trusted yet: no motion, t " << i.t;
            ASSERT_EQ(o.omega, 0.0) << "not even the user's own turn in place";
            ASSERT_EQ(o.force.norm(), 0.0);
        } else if (t_active < 0) {
            t_active = i.t;
        }
    }
    ASSERT_GT(t_active, 0.0) << "the right corridor was never trusted";
    EXPECT_GE(t_active - t_right, r.sp.feature_confirm_time - 1e-9);
    EXPECT_LE(t_active - t_right, r.sp.feature_confirm_time + kDt15 + 1e-9);
}

TEST(Safety, AWrongCorridorConfirmedFirstIsReplacedAndNeitherSteersWhileTheyDisagree) {
    Rig r;
    r.tick(reading(r, true, 0.0));
    const double t_right = r.t + 2.0;  // a wrong corridor seen for 2 s: longer than the confirmation
    bool wrong_trusted = false, conflict_seen = false, reanchored = false;
    double t_reanchor = -1.0, prev_u = 0.0;
    for (int k = 0; k < 75; ++k) {
        SafetyInput i = reading(r, r.t < t_right, 0.6);
        i.t = r.t;
        const SafetyOutput o = r.sup.step(i);
        r.t += kDt15;
        if (i.t < t_right && o.state == SafetyState::Active) wrong_trusted = true;
        if (o.reasons & kFeatureConflict) {
            conflict_seen = true;
            ASSERT_FALSE(o.law_ran) << "two stories, neither steers, t " << i.t;
            ASSERT_LE(std::abs(o.u), std::max(r.sp.degraded_u_max, prev_u - r.sp.stop_decel * kDt15) + 1e-12)
                << "braking to the crawl at the stop deceleration";
        }
        prev_u = o.u;
        if (o.reasons & kFeaturesReanchored) {
            reanchored = true;
            t_reanchor = i.t;
            ASSERT_TRUE(o.law_ran);
            EXPECT_NEAR(law_x_f(o), r.in().s.x_f, 1e-9) << "the right corridor replaced the wrong one";
        }
    }
    ASSERT_TRUE(wrong_trusted) << "the scenario must confirm the wrong corridor first";
    EXPECT_TRUE(conflict_seen);
    ASSERT_TRUE(reanchored);
    EXPECT_GE(t_reanchor - t_right, r.sp.feature_reanchor_time - 1e-9);
    EXPECT_LE(t_reanchor - t_right, r.sp.feature_reanchor_time + kDt15 + 1e-9);
}

TEST(Safety, AShortWrongBurstAgainstTrustedFeaturesIsRefusedAndTheyResume) {
    Rig r;
    r.arm_and_drive(0.5, 30);
    const double t0 = r.t, t_back = r.t + 8 * kDt15;
    SafetyOutput o;
    for (int k = 0; k < 30; ++k) {
        SafetyInput i = reading(r, r.t < t_back, 0.5);
        i.t = r.t;
        o = r.sup.step(i);
        r.t += kDt15;
        ASSERT_FALSE(o.reasons & kFeaturesReanchored) << "t " << i.t - t0;
        if (o.law_ran) {
            ASSERT_LT(std::abs(law_x_f(o) - r.in().s.x_f), 0.2) << "the law ran on the wrong burst, t " << i.t - t0;
        }
        if (i.t < t_back) {
            ASSERT_TRUE(o.reasons & kFeatureOutlier);
        }
    }
    EXPECT_EQ(o.state, SafetyState::Active);
    EXPECT_FALSE(o.reasons & kFeatureOutlier);
}

TEST(Safety, AReanchorFasterThanTheHoldIsRefusedNamingTheField) {
    SafetyParams p;
    p.feature_reanchor_time = p.feature_hold_time / 2;
    try {
        p.validate();
        FAIL() << "accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("feature_reanchor_time"), std::string::npos) << e.what();
    }
}

// Live tuning: a new law between two ticks keeps the rules' state (armed, trusted features, the speed ramp)
// and the caps; a bad parameter is refused naming it and changes nothing.
TEST(Safety, LiveControlParamsChangeTheLawNotTheSafetyState) {
    Rig r;
    const SafetyOutput before = r.arm_and_drive(0.6);
    ASSERT_EQ(before.state, SafetyState::Active);
    ControlParams cp = r.ctl.params();
    cp.alpha = 0.3;
    r.sup.set_control_params(cp);
    SafetyInput i = r.in();
    i.u_op = 0.6;
    const SafetyOutput o = r.tick(i);
    EXPECT_EQ(o.state, SafetyState::Active) << "still armed, the features still trusted";
    EXPECT_TRUE(r.sup.armed());
    EXPECT_NEAR(o.u, before.u, r.sp.accel_max * kDt + 1e-9) << "the speed ramp is kept";
    EXPECT_DOUBLE_EQ(r.sup.controller().params().alpha, 0.3);
    ASSERT_TRUE(o.law_ran);
    EXPECT_LE(o.force.norm(), r.sp.force_max + 1e-12);
    ControlParams bad = cp;
    bad.lambda = -1.0;
    try {
        r.sup.set_control_params(bad);
        FAIL() << "a negative gain was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("lambda"), std::string::npos) << e.what();
    }
    EXPECT_DOUBLE_EQ(r.sup.controller().params().lambda, cp.lambda) << "the parameters in force are kept";
}

// Rule 5, blind: once the law no longer runs (features lost past the prediction time), a user's turn is
// limited like the speed, by degraded_omega_max (1 - h): the seed-82 draw of the real-error batch hit a
// 1.0 m corridor's wall turning in place at 0.39 rad/s without correction.
TEST(Safety, BlindTheTurnRateIsLimitedByTheLastActivation) {
    for (const double theta_frac : {-1.0, 1.2}) {
        Rig r;
        r.sp.blind_crawl_time = 3.0;  // the crawl outlasts this test
        r.sup = SafetySupervisor(r.ctl, r.sp);
        const Interval& th = r.ctl.theta_interval();
        SafetyInput good = r.in();
        good.s.theta_m = theta_frac < 0 ? 0.5 * (th.safe_min + th.safe_max)
                                      : th.safe_max + theta_frac * (th.max - th.safe_max);
        good.s.rho_m = good.s.y_f * std::sin(good.s.theta_m);
        r.confirm(good);
        SafetyOutput o;
        double h_last = 0.0;
        for (int k = 0; k < 30; ++k) {
            good.frame_t = good.joystick_t = r.t;
            good.u_op = 0.6;
            good.omega_op = 0.8;
            o = r.tick(good);
            if (o.law_ran) h_last = std::max(o.control.h(0), o.control.h(1));
        }
        const double lost = r.t;
        for (int k = 0; k < 150; ++k) {
            SafetyInput i = good;
            i.frame_t = i.joystick_t = r.t;
            i.features_valid = false;
            o = r.tick(i);
            if (o.law_ran) h_last = std::max(o.control.h(0), o.control.h(1));
            if (r.t - lost > r.sp.feature_predict_time + 0.5) {
                ASSERT_FALSE(o.law_ran);
                ASSERT_LE(std::abs(o.omega), r.sp.degraded_omega_max * (1.0 - h_last) + 1e-9) << "h " << h_last;
            }
        }
        // the user asks 0.8 rad/s: the limit binds (h_last from the law on the features predicted for the turn)
        EXPECT_NEAR(o.omega, r.sp.degraded_omega_max * (1.0 - h_last), 1e-9) << "h " << h_last;
        if (theta_frac > 1) {
            EXPECT_LT(o.omega, 0.2 * r.sp.degraded_omega_max) << "blind near the wall: hardly a turn";
        } else {
            EXPECT_GT(o.omega, 0.0) << "blind mid-corridor: a slow turn";
        }
    }
}

// Rule 5, blind for too long: after blind_crawl_time without the law the chair stops (the low-vision user of
// the real-error batch, 1.0 m seed 90, crawled into the wall after 2 s blind at 0.04 rad/s), and it moves again
// only once a corridor has been seen and trusted (feature_confirm_time).
TEST(Safety, BlindTooLongStopsUntilACorridorIsTrustedAgain) {
    Rig r;
    r.arm_and_drive(0.6, 30);
    const double lost = r.t;
    SafetyOutput o;
    double stopped_at = -1.0;
    for (int k = 0; k < 180; ++k) {  // 6 s blind
        o = r.tick_without_features(0.6);
        const double age = r.t - lost;
        if (age > r.sp.feature_predict_time + r.sp.blind_crawl_time + 0.5) {
            ASSERT_EQ(o.u, 0.0) << "age " << age;
            ASSERT_EQ(o.omega, 0.0);
            ASSERT_TRUE(o.must_stop);
            ASSERT_TRUE(o.reasons & kBlindStop);
        } else if (age < r.sp.feature_predict_time + r.sp.blind_crawl_time - 0.1) {
            ASSERT_FALSE(o.reasons & kBlindStop) << "age " << age;
        }
        if (o.u == 0.0 && stopped_at < 0) stopped_at = age;
    }
    EXPECT_GE(stopped_at, r.sp.feature_predict_time + r.sp.blind_crawl_time - 1e-9);
    // The corridor comes back: still stopped while the new track is confirmed, then the chair drives.
    const double back = r.t;
    double moving_at = -1.0;
    for (int k = 0; k < 60; ++k) {
        o = r.tick(0.6, 0.0);
        if (o.u > 0.0 && moving_at < 0) moving_at = r.t - kDt - back;
    }
    ASSERT_GT(moving_at, 0.0);
    EXPECT_GE(moving_at, r.sp.feature_confirm_time - 1e-9);
    EXPECT_EQ(o.state, SafetyState::Active);
}

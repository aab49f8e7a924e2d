// The fused law (eq 12-13), the haptic force (eq 14-15) and the autonomous mode.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "corridor_projection.hpp"
#include "wheelchair_vs/control/assistance_controller.hpp"
#include "wheelchair_vs/error.hpp"

using namespace wvs;

namespace {
ControlInput at(double x_f, double theta_m, double u_op = 0.5, double omega_op = 0.1) {
    const double y_f = -0.05;
    return ControlInput{wvs_test::law_features(x_f, y_f, theta_m, x_f * std::cos(theta_m) + y_f * std::sin(theta_m)),
                        u_op, omega_op, 0, 0};
}
}  // namespace

TEST(AssistanceController, SafeFeaturesLeaveTheUserInFullControl) {
    const AssistanceController c(ControlParams::paper_defaults());
    const ControlOutput o = c.step(at(0.05, c.theta_star(), 0.5, -0.2));
    EXPECT_EQ(o.h(0), 0.0);
    EXPECT_EQ(o.h(1), 0.0);
    EXPECT_EQ(o.u, 0.5);      // exactly u_op
    EXPECT_EQ(o.omega, -0.2);  // exactly ω_op
    EXPECT_EQ(o.force.norm(), 0.0);
    EXPECT_EQ((o.projector - Eigen::Matrix2d::Identity()).norm(), 0.0);
}

TEST(AssistanceController, FullActivationTakesAllAuthorityAndForceIsAlphaFmax) {
    const ControlParams p = ControlParams::paper_defaults();
    const AssistanceController c(p);
    const double far = c.theta_interval().max + 0.1;
    const ControlOutput o = c.step(at(1.0, far));
    EXPECT_EQ(o.h(0), 1.0);
    EXPECT_EQ(o.h(1), 1.0);
    EXPECT_LT(o.projector.norm(), 1e-9);  // P = 0: the user has no authority (paper-notes item 7)
    // The command is the correction alone, whatever the user does.
    const ControlOutput o2 = c.step(at(1.0, far, -0.3, 0.9));
    EXPECT_NEAR(o.u, o2.u, 1e-9);
    EXPECT_NEAR(o.omega, o2.omega, 1e-9);
    EXPECT_NEAR(std::abs(o.force(0)), p.alpha * p.f_max, 1e-9);
    EXPECT_NEAR(std::abs(o.force(1)), p.alpha * p.f_max, 1e-9);
}

TEST(AssistanceController, PaperSignTableOfEquation15InEveryQuadrant) {
    ControlParams p = ControlParams::paper_defaults();
    p.force_sign = ForceSign::Paper;
    const AssistanceController c(p);
    const double F = p.alpha * p.f_max;
    struct Case { double x_f, theta; double fx, fy; };
    const double hi = c.theta_interval().max + 0.05, lo = c.theta_interval().min - 0.05;
    const Case cases[] = {{-1.0, hi, -F, -F}, {-1.0, lo, -F, F}, {1.0, hi, F, -F}, {1.0, lo, F, F}};
    for (const Case& k : cases) {
        const ControlOutput o = c.step(at(k.x_f, k.theta));
        EXPECT_NEAR(o.force(0), k.fx, 1e-9) << "x_f = " << k.x_f << ", theta_m = " << k.theta;
        EXPECT_NEAR(o.force(1), k.fy, 1e-9) << "x_f = " << k.x_f << ", theta_m = " << k.theta;
    }
}

TEST(AssistanceController, NearTheRightWallBothSignConventionsPushTheStickLeft) {
    for (ForceSign sign : {ForceSign::Paper, ForceSign::Correction}) {
        ControlParams p = ControlParams::paper_defaults();
        p.force_sign = sign;
        const AssistanceController c(p);
        const Interval& t = c.theta_interval();
        // Camera aligned (x_f = 0) but inside the right activation band: only θ_m active.
        const ControlOutput o = c.step(at(0.0, 0.5 * (t.safe_max + t.max)));
        EXPECT_EQ(o.h(0), 0.0);
        EXPECT_GT(o.h(1), 0.0);
        EXPECT_GT(o.u_c(1), 0.0) << "the correction turns left, away from the right wall";
        EXPECT_LT(o.force(1), 0.0) << "f_y < 0 pushes the stick left, sign " << to_string(sign);
    }
}

TEST(AssistanceController, CorrectionSignForceFollowsTheCorrection) {
    ControlParams p = ControlParams::paper_defaults();
    p.force_sign = ForceSign::Correction;
    const AssistanceController c(p);
    for (double x_f : {-0.7, 0.7}) {  // only x_f active: heading error
        const ControlOutput o = c.step(at(x_f, c.theta_star()));
        ASSERT_GT(o.h(0), 0.0);
        ASSERT_EQ(o.h(1), 0.0);
        // Force frame y points right = -ω: the push has the sign of -ω_c.
        EXPECT_GT(-o.force(1) * o.u_c(1), 0.0) << "x_f = " << x_f;
    }
}

namespace {
// Largest change of (u, ω, f_x, f_y) between neighbouring samples of a sweep.
double max_step(const AssistanceController& c, bool sweep_x, double fixed, double lo, double hi, double d) {
    double worst = 0.0;
    ControlOutput prev = sweep_x ? c.step(at(lo, fixed)) : c.step(at(fixed, lo));
    for (double v = lo + d; v <= hi; v += d) {
        const ControlOutput o = sweep_x ? c.step(at(v, fixed)) : c.step(at(fixed, v));
        const double s = std::max({std::abs(o.u - prev.u), std::abs(o.omega - prev.omega),
                                   std::abs(o.force(0) - prev.force(0)), std::abs(o.force(1) - prev.force(1))});
        worst = std::max(worst, s);
        prev = o;
    }
    return worst;
}
}  // namespace

TEST(AssistanceController, ContinuousThroughEveryIntervalBorder) {
    for (ForceSign sign : {ForceSign::Paper, ForceSign::Correction}) {
        ControlParams p = ControlParams::paper_defaults();
        p.force_sign = sign;
        const AssistanceController c(p);
        const Interval& t = c.theta_interval();
        // x_f sweeps across ±0.3 and ±0.9 at several θ_m (safe, in a band, beyond a limit), and θ_m
        // sweeps across all four of its borders at several x_f. (The paper-sign force flips at θ_m*, which is
        // continuous only while x_f is inactive: see PaperSignsJumpAtThetaStarWhenXfIsActive.)
        for (double th : {c.theta_star(), 0.5 * (t.safe_max + t.max), t.min - 0.05}) {
            const double d = 1e-3;
            const double coarse = max_step(c, true, th, 0.05, 1.2, d);
            const double fine = max_step(c, true, th, 0.05, 1.2, d / 10);
            EXPECT_LT(coarse, 60.0 * d) << "x_f sweep at theta_m = " << th;
            EXPECT_LT(fine, 0.2 * coarse + 1e-12) << "steps must shrink with the sweep step";
            const double coarse_n = max_step(c, true, th, -1.2, -0.05, d);
            EXPECT_LT(coarse_n, 60.0 * d) << "negative x_f sweep at theta_m = " << th;
        }
        const std::vector<double> xs = sign == ForceSign::Paper ? std::vector<double>{0.0, 0.2}
                                                               : std::vector<double>{0.0, 0.2, 0.6, -0.95};
        for (double x : xs) {
            const double d = 1e-3;
            const double coarse = max_step(c, false, x, t.min - 0.2, t.max + 0.2, d);
            const double fine = max_step(c, false, x, t.min - 0.2, t.max + 0.2, d / 10);
            EXPECT_LT(coarse, 60.0 * d) << "theta_m sweep at x_f = " << x;
            EXPECT_LT(fine, 0.2 * coarse + 1e-12);
        }
    }
}

TEST(AssistanceController, PaperSignsJumpAtThetaStarWhenXfIsActive) {
    // Documents why 'correction' is the default: eq (15) flips f_y at θ_m = θ_m* even when x_f is active.
    ControlParams p = ControlParams::paper_defaults();
    p.force_sign = ForceSign::Paper;
    const AssistanceController paper(p);
    const double ts = paper.theta_star();
    const ControlOutput a = paper.step(at(0.6, ts - 1e-6)), b = paper.step(at(0.6, ts + 1e-6));
    EXPECT_NEAR(std::abs(a.force(1) - b.force(1)), 2 * p.alpha * a.h(0) * p.f_max, 1e-3);
    p.force_sign = ForceSign::Correction;
    const AssistanceController corr(p);
    const ControlOutput c = corr.step(at(0.6, ts - 1e-6)), d = corr.step(at(0.6, ts + 1e-6));
    EXPECT_LT((c.force - d.force).norm(), 1e-4);
}

TEST(AssistanceController, NonFiniteInputIsAnErrorNamingTheInput) {
    const AssistanceController c(ControlParams::paper_defaults());
    ControlInput in = at(0.0, -0.3);
    in.u_op = std::nan("");
    try {
        c.step(in);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("u_op"), std::string::npos) << e.what();
    }
    in = at(0.0, -0.3);
    in.s.theta_m = INFINITY;
    EXPECT_THROW(c.step(in), Error);
}

TEST(ControlParams, ValidationNamesTheField) {
    ControlParams p = ControlParams::paper_defaults();
    p.alpha = 1.5;
    try {
        p.validate();
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("alpha = 1.5"), std::string::npos) << e.what();
    }
    p = ControlParams::paper_defaults();
    p.xf_safe_min = -0.95;
    EXPECT_THROW(p.validate(), Error);
    p = ControlParams::paper_defaults();
    p.mount.h = std::nan("");
    EXPECT_THROW(AssistanceController{p}, Error);
}

TEST(AutonomousMode, FollowsTheCorridorCentreFromAnOffsetStart) {
    ControlParams p = ControlParams::paper_defaults();
    p.mode = ControlMode::Autonomous;
    p.u_star = 0.5;
    const AssistanceController c(p);
    const CameraMount& m = p.mount;
    wvs_test::Pose pose{0.0, 0.35, -0.2};  // 0.35 m left of the centre line, turned right
    const double dt = 1.0 / 30.0;
    for (int k = 0; k < 30 * 40; ++k) {
        const Eigen::Vector2d vp = wvs_test::vanishing_point(pose);
        const Eigen::Vector2d med = wvs_test::floor_line(pose, m, 0.0);
        const ControlOutput o = c.step(ControlInput{wvs_test::law_features(vp.x(), vp.y(), med.y(), med.x()), 0, 0, 0, 0});
        pose.x += o.u * std::cos(pose.psi) * dt;
        pose.y += o.u * std::sin(pose.psi) * dt;
        pose.psi += o.omega * dt;
    }
    EXPECT_LT(std::abs(pose.y), 0.03) << "chair centre ends near the corridor's median line";
    EXPECT_LT(std::abs(pose.psi), 0.03);
}

// Reach law (beyond the paper): the activation looks at where the user's command takes the features.
TEST(AssistanceController, ReachLawActivatesOnATurnTowardTheLimitBeforeThePaperLawDoes) {
    ControlParams paper = ControlParams::paper_defaults();
    ControlParams reach = paper;
    reach.law = ControlLaw::Reach;
    const AssistanceController cp(paper), cr(reach);
    // x_f inside the safe interval, close to its edge; the user turns left hard (the vanishing point moves right:
    // x_f grows, ẋ_f ≈ (1 + x_f²) ω).
    const double x_f = 0.25, th = cp.theta_star();
    const ControlOutput op = cp.step(at(x_f, th, 0.5, 0.8));
    const ControlOutput orr = cr.step(at(x_f, th, 0.5, 0.8));
    EXPECT_EQ(op.h(0), 0.0);
    EXPECT_GT(orr.h(0), 0.0);
    // The predicted x_f is eq (7) integrated to first order: an independent finite step of the Jacobian.
    const Eigen::Vector2d s_dot = orr.jacobian * Eigen::Vector2d(0.5, 0.8);
    EXPECT_GT(s_dot(0), 0.0);
    const Interval xf{paper.xf_min, paper.xf_safe_min, paper.xf_safe_max, paper.xf_max};
    EXPECT_NEAR(orr.h(0), xf.weight(x_f + reach.response_time * s_dot(0)), 1e-12);
    EXPECT_LT(orr.omega, 0.8);  // the correction takes some of the left turn back
    EXPECT_EQ(op.omega, 0.8);
    // Turning back toward the centre: the prediction is safer, the reach law is the paper's.
    const ControlOutput back_p = cp.step(at(x_f, th, 0.5, -0.8)), back_r = cr.step(at(x_f, th, 0.5, -0.8));
    EXPECT_EQ(back_r.h(0), back_p.h(0));
    EXPECT_EQ(back_r.omega, back_p.omega);
    // With the stick released both laws see the same features.
    EXPECT_EQ(cr.step(at(0.6, th, 0.0, 0.0)).h(0), cp.step(at(0.6, th, 0.0, 0.0)).h(0));
}

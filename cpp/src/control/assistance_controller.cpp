#include "wheelchair_vs/control/assistance_controller.hpp"

#include <algorithm>
#include <cmath>

#include "wheelchair_vs/control/continuous_inverse.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/control/feature_jacobian.hpp"
#include "wheelchair_vs/control/haptic_force.hpp"
#include "wheelchair_vs/control/theta_intervals.hpp"

namespace wvs {

AssistanceController::AssistanceController(const ControlParams& params) : params_(params) {
    params_.validate();
    xf_ = Interval{params_.xf_min, params_.xf_safe_min, params_.xf_safe_max, params_.xf_max};
    theta_ = theta_intervals(params_.corridor_width, params_.mount.h, params_.margin_l, params_.margin_r,
                             params_.margin_act);
    theta_star_ = wvs::theta_star(params_.mount.w, params_.mount.h);
}

void AssistanceController::set_corridor_width(double width_m) {
    ControlParams p = params_;
    p.corridor_width = width_m;
    *this = AssistanceController(p);
}

ControlOutput AssistanceController::step(const ControlInput& in) const {
    const Features& s = in.s;
    require_finite("x_f", s.x_f);
    require_finite("y_f", s.y_f);
    require_finite("theta_m", s.theta_m);
    require_finite("rho_m", s.rho_m);
    require_finite("u_op", in.u_op);
    require_finite("omega_op", in.omega_op);
    require_finite("user_force_x", in.user_force_x);
    require_finite("user_force_y", in.user_force_y);

    const ControlParams& p = params_;
    ControlOutput out;
    out.jacobian = feature_jacobian(s, p.mount);                       // eq (7)-(8)
    out.error = Eigen::Vector2d(s.x_f - 0.0, s.theta_m - theta_star_);  // e = s - s*, s* = (0, θ_m*)
    const Eigen::Vector2d u_op(in.u_op, in.omega_op);

    if (p.mode == ControlMode::Autonomous) {
        // Corridor following: u = u*, ω = -J_ω^+ (λ e + J_u u*)  (both features regulated).
        const Eigen::Vector2d Ju = out.jacobian.col(0), Jw = out.jacobian.col(1);
        const double n2 = Jw.squaredNorm();
        const double omega = n2 > 1e-12 ? -Jw.dot(p.lambda * out.error + Ju * p.u_star) / n2 : 0.0;
        out.h = Eigen::Vector2d(1.0, 1.0);
        out.u = p.u_star;
        out.omega = omega;
        out.u_c = Eigen::Vector2d(out.u, out.omega);
        out.projector = Eigen::Matrix2d::Zero();
        out.jacobian_inverse = pseudo_inverse(out.jacobian);
        return out;
    }

    out.h = Eigen::Vector2d(xf_.weight(s.x_f), theta_.weight(s.theta_m));       // eq (9)
    double lambda = p.lambda;
    if (p.law == ControlLaw::Reach) {
        // The features where the user's command takes them within the response time: ṡ = J_s u_op (eq 7).
        const Eigen::Vector2d s_pred = Eigen::Vector2d(s.x_f, s.theta_m) + p.response_time * (out.jacobian * u_op);
        out.h(0) = std::max(out.h(0), xf_.weight(s_pred(0)));
        out.h(1) = std::max(out.h(1), theta_.weight(s_pred(1)));
        lambda *= 1.0 + p.gain_boost * out.h.maxCoeff();
    }
    out.jacobian_inverse = continuous_inverse_2(out.jacobian, out.h(0), out.h(1));  // eq (11)
    const Eigen::Matrix2d task = out.jacobian_inverse * out.jacobian;               // J^⊕H J_s
    out.projector = Eigen::Matrix2d::Identity() - task;                             // P of eq (13)
    out.u_c = -lambda * out.jacobian_inverse * out.error;                           // eq (12)
    out.force = haptic_force(task, out.error, out.u_c, p.alpha, p.f_max, p.force_sign,
                             p.correction_band);  // eq (14)

    Eigen::Vector2d user = u_op;
    if (p.mode == ControlMode::Passive) {
        // eq (16): u_f is the velocity the net force on the stick (feedback F + hand F*) would command.
        // Force frame -> (u, ω): f_x forward, f_y to the right (ω < 0).
        const Eigen::Vector2d net = out.force + Eigen::Vector2d(in.user_force_x, in.user_force_y);
        const Eigen::Vector2d u_f(p.passive_gain_u * net(0), -p.passive_gain_omega * net(1));
        user = u_op - u_f;
    }
    const Eigen::Vector2d u = out.u_c + out.projector * user;  // eq (13) / (16)
    out.u = u(0);
    out.omega = u(1);
    if (!std::isfinite(out.u) || !std::isfinite(out.omega) || !out.force.allFinite())
        throw Error("control output is not finite for x_f = " + std::to_string(s.x_f) +
                    ", theta_m = " + std::to_string(s.theta_m) + ", rho_m = " + std::to_string(s.rho_m));
    return out;
}

}  // namespace wvs

// The paper's vision-based assistance: wall avoidance (eq 12) fused with the user (eq 13),
// the haptic force (eq 14-15), the passive variant (eq 16) and autonomous corridor following.
// This is the core law only: the safety rules (neutral stick -> stop, limits, watchdogs) wrap it
// from outside (safety_supervisor.hpp) and never reach inside.
#pragma once
#include <Eigen/Dense>

#include "wheelchair_vs/control/control_params.hpp"
#include "wheelchair_vs/features.hpp"
#include "wheelchair_vs/interval.hpp"

namespace wvs {

struct ControlInput {
    Features s;              // the features; the law reads x_f, y_f, θ_m, ρ_m (all must be finite)
    double u_op = 0.0;       // user's forward velocity, in [m/s]
    double omega_op = 0.0;   // user's angular velocity (positive = left), in [rad/s]
    double user_force_x = 0.0;  // force of the hand against the device, force frame, in [N] (passive mode only)
    double user_force_y = 0.0;
};

struct ControlOutput {
    double u = 0.0;                      // commanded forward velocity, in [m/s]
    double omega = 0.0;                  // commanded angular velocity, in [rad/s]
    Eigen::Vector2d force{0, 0};         // joystick force (f_x, f_y), in [N], eq (14)
    Eigen::Vector2d h{0, 0};             // activation weights (h_xf, h_θm), eq (9)
    Eigen::Matrix2d projector = Eigen::Matrix2d::Identity();  // P of eq (13)
    Eigen::Vector2d u_c{0, 0};           // correction -λ J^⊕H e, (m/s, rad/s), §6.3
    Eigen::Vector2d error{0, 0};         // e = s - s*, (normalized, rad)
    Eigen::Matrix2d jacobian = Eigen::Matrix2d::Zero();  // J_s of eq (8)
    Eigen::Matrix2d jacobian_inverse = Eigen::Matrix2d::Zero();  // J_s^⊕H of eq (11)
};

class AssistanceController {
public:
    explicit AssistanceController(const ControlParams& params);

    // One control step. Throws wvs::Error naming any non-finite input.
    ControlOutput step(const ControlInput& in) const;

    const ControlParams& params() const { return params_; }
    const Interval& xf_interval() const { return xf_; }
    const Interval& theta_interval() const { return theta_; }
    double theta_star() const { return theta_star_; }  // θ_m* = atan(-w / h), paper-notes item 4, in [rad]

    // Re-derive the θ_m intervals for a new corridor width (e.g. measured at start), in [m].
    void set_corridor_width(double width_m);

private:
    ControlParams params_;
    Interval xf_;
    Interval theta_;
    double theta_star_;
};

}  // namespace wvs

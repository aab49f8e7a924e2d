// Haptic guidance force, eq (14)-(15):
//   F = α (J_s^⊕H J_s) F_max,   F_max = (±f_max, ±f_max)
//
// Force frame (Fig. 2d, which the text does not spell out; fixed here): f_x pushes the stick FORWARD
// (more u), f_y pushes the stick to the user's RIGHT (a right turn, i.e. ω < 0). J^⊕H J_s acts on
// (u, ω) with ω positive to the left, so the force is computed in (u, ω) coordinates and its second
// component negated on the way out:  F_frame = S F_uω, S = diag(1, -1).
//
// Sign of F_max:
//   Paper (eq 15), in the force frame:  x_f <= x_f*: f_x sign -,  x_f > x_f*: +
//                                       θ_m >  θ_m*: f_y sign -,  θ_m <= θ_m*: +
//     With this frame a chair near the right wall (θ_m > θ_m*, only θ_m active) gets its stick pushed
//     left, away from the wall. When only x_f is active the y sign still follows θ_m (as printed), so
//     the force jumps by 2 α h_xf f_max when θ_m crosses θ_m* with x_f active: eq (15) is discontinuous.
//   Correction (default): F_max = f_max clamp(u_c / band, -1, 1) componentwise in (u, ω): the stick is
//     pushed the way the correction u_c = -λ J^⊕H e moves the chair ("in conjunction with the
//     correction", §2); the band keeps F continuous where a component of u_c changes sign.
// |F_i| <= α f_max |(J^⊕H J_s)| row sums; with both features fully active J^⊕H J_s = I and F = α F_max.
#pragma once
#include <Eigen/Dense>

#include "wheelchair_vs/control/control_params.hpp"

namespace wvs {

// Returns F = (f_x, f_y) in the force frame, in [N].
//   task_projector: J^⊕H J_s (2x2, on (u, ω)); e: (x_f - x_f*, θ_m - θ_m*); u_c: correction (u, ω).
Eigen::Vector2d haptic_force(const Eigen::Matrix2d& task_projector, const Eigen::Vector2d& e,
                             const Eigen::Vector2d& u_c, double alpha, double f_max, ForceSign sign,
                             double correction_band);

}  // namespace wvs

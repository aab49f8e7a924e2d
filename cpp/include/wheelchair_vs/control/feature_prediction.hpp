// Dead reckoning of the features s = (x_f, θ_m) under a known chair velocity, for the frames where the
// perception has none: s += J_s(s) (u, ω) dt, J_s of eq (7)-(8); y_f stays (a level camera's vanishing
// point keeps its height) and ρ_m = x_f cos θ_m + y_f sin θ_m (eq 4). Checked against an independent
// reprojection of the corridor in test_safety_supervisor.cpp.
#pragma once
#include "wheelchair_vs/control/assistance_controller.hpp"
#include "wheelchair_vs/control/control_params.hpp"

namespace wvs {

// Advances `s` by dt [s] at u [m/s], ω [rad/s] for the mount (w, h, l) of `c`. Returns false, leaving `s`
// unchanged, when the prediction is not finite.
bool predict_features(ControlInput& s, double u, double omega, double dt, const ControlParams& c);

}  // namespace wvs

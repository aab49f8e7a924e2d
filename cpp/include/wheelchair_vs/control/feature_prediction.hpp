// Dead reckoning of the features s = (x_f, θ_m) under a known chair velocity, for the frames where the
// perception has none: s += J_s(s) (u, ω) dt, J_s of eq (7)-(8); y_f stays (a level camera's vanishing
// point keeps its height) and ρ_m = x_f cos θ_m + y_f sin θ_m (eq 4). Checked against an independent
// reprojection of the corridor in test_safety_supervisor.cpp.
#pragma once
#include "wheelchair_vs/camera_mount.hpp"
#include "wheelchair_vs/features.hpp"

namespace wvs {

// Advances x_f, θ_m, ρ_m of `s` by dt [s] at u [m/s], ω [rad/s] for the camera `mount` (the boundaries θ_l,
// θ_r are left as they were). Returns false, leaving `s` unchanged, when the prediction is not finite.
bool predict_features(Features& s, double u, double omega, double dt, const CameraMount& mount);

}  // namespace wvs

// The corridor width W_cor the θ_m intervals of eq (17)-(18) are computed with: the one the camera measured
// over the last frames (paper §6.1: "W_cor can be estimated online during the feature extraction process"),
// bounded around the configured one.
//
// Why (theta_intervals.hpp): the tolerated limit θ_m⁺ = atan((W - 2 margin_r) / (2h)) is where the camera is
// margin_r from the right wall only when W is the corridor's true width. θ_m itself comes from the measured
// boundaries, θ_m = atan((d_l - d_r) / (2h)) with d_l + d_r = W_true, so θ_m >= θ_m⁺ holds when
//     d_r <= margin_r - (W - W_true) / 2:
// with the configured W_cor 0.6 m wider than the corridor (the default 1.8 m in a 1.2 m corridor, which the
// width check accepts), the law activates 0.3 m too late on each side, i.e. after the chair's side touched the
// wall (the simulated drifting user then collides, assisted or not: docs/simulator.md). With W the width the
// same boundaries measure (w = h |tan θ_l - tan θ_r| cos ψ), the limit is d_r <= margin_r, whatever the
// configuration says.
//
// Bounds: the measured width is used within [1 - width_deviation_max, 1 + width_deviation_max] W_cor
// (SafetyCaps; the perception's width check refuses frames beyond its own tolerance, 0.5 by default, so this
// only matters with that check off), and never narrower than the chair fits with its margins plus
// min_free_travel_m (theta_intervals refuses F = W - margin_l - margin_r <= 0; a measured corridor narrower than
// the chair is one to be centred in as tightly as the intervals allow, not a reason to stop correcting).
#pragma once
#include <utility>

#include "wheelchair_vs/control/assistance_controller.hpp"
#include "wheelchair_vs/control/control_params.hpp"

namespace wvs {

constexpr double width_deviation_max = 0.5;  // relative to the configured W_cor
constexpr double min_free_travel_m = 0.02;   // F the intervals keep at least, in [m]

// [lo, hi] the measured width is clamped to, in [m]: lo = max((1 - width_deviation_max) corridor_width,
// margin_l + margin_r + min_free_travel_m), hi = max(lo, (1 + width_deviation_max) corridor_width).
std::pair<double, double> law_corridor_width_bounds(const ControlParams& p);

// The W_cor for the law: `measured_m` (finite, > 0) bounded as above when p.measured_width is on, else (or
// NaN: nothing measured) p.corridor_width, in [m].
double law_corridor_width(const ControlParams& p, double measured_m);

// Sets ctl's W_cor to law_corridor_width(ctl's params with corridor_width = configured_m, measured_m) when that
// moved more than 5 mm from the one in force (the θ_m limits then move < 0.2°). The SafetySupervisor (with the
// width held with its features) and Pipeline::step (this frame's) call it before the law; never throws (a width
// the controller refused would leave the intervals in force, which were valid when set).
void apply_law_corridor_width(AssistanceController& ctl, double configured_m, double measured_m);

}  // namespace wvs

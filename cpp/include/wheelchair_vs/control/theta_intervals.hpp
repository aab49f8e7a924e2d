// θ_m intervals from the corridor width, the camera height and the margins: eq (17)-(18), corrected.
//
// Derivation (paper-notes items 2-3). With the camera at distances d_l, d_r from the left and right
// walls (d_l + d_r = W) and aligned with the corridor, the boundaries have tan θ_l = d_l / h and
// tan θ_r = -d_r / h, so eq (5) gives
//     θ_m = atan((d_l - d_r) / (2 h)) = atan((W - 2 d_r) / (2 h)).
// θ_m grows as the camera nears the right wall. The tolerated limits are where the camera is at
// the hard margins, the safe bounds where it is margin_act further in:
//     θ_m⁺  = atan((W - 2 margin_r) / (2h))                 (d_r = margin_r)
//     θ_m^s+ = atan((W - 2 margin_r - 2 margin_act) / (2h))  (d_r = margin_r + margin_act)
//     θ_m⁻  = atan((2 margin_l - W) / (2h))                 (d_l = margin_l)
//     θ_m^s- = atan((2 margin_l + 2 margin_act - W) / (2h))  (d_l = margin_l + margin_act)
// The paper prints these without the factor 2 of eq (5) and lists its numbers out of order (item 1).
// They are ordered iff W > margin_l + margin_r + 2 margin_act.
//
// Narrow corridors (beyond the paper). The camera's free lateral travel between the hard margins is
// F = W - margin_l - margin_r. Where the paper's band does not fit, it is narrowed so that the safe interval
// keeps a fifth of F, centred where it was (on the chair's centre line with footprint margins):
//     band = min(margin_act, 0.4 F).
// At the paper's widths (F >= 0.75 m for margin_act = 0.3) nothing changes; in a 1.0 m corridor with the
// 0.65 m chair's footprint margins F = 0.25 m, the band is 0.10 m each side and the safe interval 0.05 m:
// the assistance takes a share of the command as soon as the chair leaves the centre line by 2.5 cm.
// Only F <= 0 (the chair with its clearance does not fit) is refused.
#pragma once
#include "wheelchair_vs/interval.hpp"

namespace wvs {

// Throws wvs::Error naming the width and the margins when the chair cannot pass (F <= 0).
Interval theta_intervals(double corridor_width_m, double h_m, double margin_l_m, double margin_r_m,
                         double margin_act_m);

// The activation band used at this width: min(margin_act, 0.4 (W - margin_l - margin_r)), in [m].
double activation_band(double corridor_width_m, double margin_l_m, double margin_r_m, double margin_act_m);

// θ_m of a camera aligned with the corridor at distance d_r from the right wall, in [rad].
double theta_m_at(double corridor_width_m, double h_m, double d_r_m);

// Desired θ_m* centring the chair (not the camera): the camera sits w to the left of the centre,
// so d_l - d_r = -2w and θ_m* = atan(-w / h) (paper-notes item 4), in [rad].
double theta_star(double w_m, double h_m);

}  // namespace wvs

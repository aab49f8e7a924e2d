// Integrity of one frame's corridor features: is what the vanishing point and the boundaries describe a
// corridor ahead that the chair can follow? "Integrity before accuracy": a frame that fails is reported
// with its reason and its features are NOT valid (the chair does not act on them).
//
// NotACorridor (forward direction, with the scene's Manhattan frame of manhattan_horizon.hpp):
//  - ambiguous: the rival frame (another pair of horizontal directions, at least rival_gap_rad = 20° away)
//    scores more than `max_rival_ratio` of the frame's own vote: the scene has no one forward direction to
//    judge the vanishing point by (a corner seen diagonally, clutter, trees), so neither "in view" nor
//    "agrees" can be trusted. Chosen on the tuning half's rotation sequences (eval-perception --sequences:
//    the out-of-frame and in-frame photographs, 30 frames each, full detection every frame) and the
//    simulator's rendered corridors: ratio 0.6 took 24 of 46 confident wrong frames out of the tuning half
//    for 8 of 622 right ones (0.5: 25 for 15; 0.7: 19 for 4), 1 of 805 rendered frames and 1 of the 24 tuning
//    in-frame stills (yud-more P1020871, outdoor stairs, rival 0.95). Held out: 3 of 20 wrong frames for 1 of
//    149. All 40 out-of-frame sequences: 48 -> 21 of 1200 frames ok but > 5° off (tracking on: 49 -> 22).
//  - out of view: the frame's forward axis f (the horizontal direction nearer the optical axis) projects
//    at u = c_x + f_x f_x/f_z outside the image widened by `forward_margin` of its width (or behind the
//    camera): the camera faces a wall or looks across the scene; the in-window vote can only be wrong.
//  - not the forward direction: the azimuth of the measured vanishing direction d on the horizon is more
//    than `agree_rad` from f's, even after a second vote gated around f (a lateral direction, clutter, tiles).
// Tuned on the tuning half (yud-indoor and the even names of yud-more): a margin of 10 % let 3 more wrong
// answers through (vanishing points inside the image voted by the part of the pencil it holds, 3-6° from a
// forward axis just outside), an agreement of 4° lost yud-indoor's P1080063 (6.5° off a coarse axis).
// With 5 %, a chair turned more than about 2° beyond the half field of view has no valid features.
// InconsistentWidth (the known geometry: camera height h, corridor width W_cor, both in [m]). A level
// camera turned by ψ (x_f = tan ψ) sees a floor line at lateral offset X with tan θ = -X / (h cos ψ), i.e.
// the image line through the vanishing point at angle α from the image horizontal (normalized, rectified
// frame) has X = h cos ψ / tan α. So:
//  - two boundaries: width w = h |tan θ_l - tan θ_r| cos ψ must satisfy |w - W_cor| ≤ width_tolerance W_cor;
//  - one boundary: its wall's offset |X| = h |tan θ| cos ψ must be ≤ (1 + width_tolerance) W_cor (the chair
//    is inside the corridor, so no wall is farther than the corridor is wide).
// width_tolerance = 0 disables the width check (photographs of unknown h and W_cor, e.g. YUD).
#pragma once
#include <string>

#include <Eigen/Dense>

#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/manhattan_horizon.hpp"

namespace wvs {

enum class CorridorCheck {
    Passed,             // a corridor ahead, consistent with the known geometry
    NotACorridor,       // the vanishing point is not a corridor's forward direction in view
    InconsistentWidth,  // the boundaries imply a corridor width other than W_cor
};
const char* to_string(CorridorCheck c);

struct CorridorCheckParams {
    bool enabled = true;                          // false: every frame passes (the pre-integrity behaviour)
    double forward_margin = 0.05;                 // forward axis may project this fraction of the width outside
    double agree_rad = 7.0 * M_PI / 180.0;        // measured vs Manhattan forward azimuth, in [rad]
    double prior_gate_rad = 6.0 * M_PI / 180.0;   // gate of the second vote around the forward axis, in [rad]
    double max_rival_ratio = 0.6;                 // rival frame's vote over the frame's above this: ambiguous
    double width_tolerance = 0.5;                 // relative to W_cor; 0: no width check
    ManhattanHorizonParams manhattan;

    void validate() const;  // throws wvs::Error naming the first bad field
};

struct CorridorVerdict {
    CorridorCheck check = CorridorCheck::Passed;
    std::string reason;  // why, in words (empty when passed)
};

// Forward-direction check of a measured vanishing direction d (unit, camera frame) against the frame h.
// u_forward: where h.forward projects, in rectified [px] (NaN behind the camera).
CorridorVerdict check_forward_direction(const Eigen::Vector3d& d, const ManhattanHorizon& h, const CameraModel& camera,
                                        const CorridorCheckParams& p);
// True when h.forward projects inside the image widened by p.forward_margin (the second vote is worth it).
bool forward_in_view(const ManhattanHorizon& h, const CameraModel& camera, const CorridorCheckParams& p);

// Width check. x_f normalized; theta_l / theta_r in [rad] (NaN when that boundary is missing); h_m, W_m in [m].
CorridorVerdict check_corridor_width(double x_f, double theta_l, double theta_r, double h_m, double W_m,
                                     const CorridorCheckParams& p);

}  // namespace wvs

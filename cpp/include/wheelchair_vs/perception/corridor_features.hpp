// The visual features of one frame as perception measured them (paper §4): the feature vector s
// (features.hpp: vanishing point f = (x_f, y_f), boundaries (θ_l, θ_r), median line (ρ_m, θ_m) of eq (4)-(5))
// plus how it was measured: pixels, validity, confidence, the integrity verdict. The simulator's ground truth
// fills the same type.
#pragma once
#include <array>
#include <string>

#include "wheelchair_vs/features.hpp"
#include "wheelchair_vs/perception/corridor_check.hpp"

namespace wvs {

// Features (x_f, y_f, θ_l, θ_r, θ_m, ρ_m) and the measurement's details.
struct CorridorFeatures : Features {
    double vp_u = nan;      // vanishing point in input-image pixels, in [px]
    double vp_v = nan;      // vanishing point in input-image pixels, in [px]
    // Boundary segments in input-image pixels: x1, y1, x2, y2, in [px] (NaN when not valid).
    std::array<double, 4> left_boundary{nan, nan, nan, nan};
    std::array<double, 4> right_boundary{nan, nan, nan, nan};
    double width_m = nan;   // corridor width h (tan θ_l - tan θ_r), in [m] (paper-notes item 2)
    bool valid_vp = false;      // a corridor vanishing point was found this frame (or held by the filter); false
                                // when not_a_corridor, with the measured point still in x_f, y_f, vp_u, vp_v
    bool valid_left = false;    // the left boundary was found (false when inconsistent_width; segment kept)
    bool valid_right = false;   // the right boundary was found (false when inconsistent_width; segment kept)
    double confidence = 0.0;    // in [0, 1]: calibrated, higher = lower error (vp_confidence.hpp); 0 when not valid
    int vp_lines = 0;           // non-vertical segments that voted for the vanishing point this frame
    int vp_inliers = 0;         // of which passing through it (within the inlier band)
    int vp_directions = 0;      // distinct lines (orientations) among those inliers
    bool theta_m_from_width = false;  // one boundary only: the other inferred from the corridor width below
    double inferred_width_m = nan;    // the width W it was inferred from, in [m] (NaN with both boundaries)
    // The width the valid two-boundary frames of the last width_memory_s measured, this one included (median,
    // corridor_width_memory.hpp), in [m]; NaN: too few. The law's W_cor (measured_corridor_width.hpp).
    double recent_width_m = nan;
    bool inferred_width_measured = false;  // W is the one the last frames measured (corridor_width_memory.hpp),
                                           // not the configured W_cor
    double floor_end_v = nan;   // input-image row where the floor ends (far wall or obstacle), in [px]; NaN: none
    double inlier_share = 0.0;  // inlier length / non-vertical length of the vote, in [0, 1]
    // Integrity (corridor_check.hpp): the scene's Manhattan frame over the whole horizon.
    CorridorCheck check = CorridorCheck::Passed;  // Passed, or why the features are not a corridor to follow
    std::string check_reason;          // in words; empty when passed
    double forward_support = nan;      // share of the horizon vote on the scene's forward axis, in [0, 1]
    double lateral_support = nan;      // share on its lateral axis, in [0, 1]
    double frame_rival = nan;          // the rival frame's vote over the frame's (manhattan_horizon.hpp), >= 0
    double measured_support = nan;     // share of the horizon vote at the vanishing direction's azimuth, in [0, 1]
    double forward_u = nan;            // column where that forward axis projects, rectified [px] (NaN: behind)
    double forward_agreement_rad = nan;  // azimuth gap between the vanishing direction and that axis, in [rad]
    bool second_vote = false;          // the vanishing point comes from the vote gated around the forward axis

    // Both features of the control law (x_f and θ_m) are usable and passed the integrity checks.
    bool valid() const { return valid_vp && (valid_left || valid_right) && check == CorridorCheck::Passed; }
};

}  // namespace wvs

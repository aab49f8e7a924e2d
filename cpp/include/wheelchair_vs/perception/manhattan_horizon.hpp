// The corridor's two horizontal directions, searched over the WHOLE horizon (integrity check, not §4.1).
//
// Why: the vanishing-point vote (vanishing_point_estimator.hpp) only searches directions that project into
// the image widened by its margin. When the camera faces a wall or looks across a hall, the corridor's
// forward vanishing point lies outside that window and the window's best peak is whatever else meets there
// (door frames, a lateral direction, chance crossings): measured on yud-more, 26 of 40 such photographs gave
// a direction more than 5° off with status ok. A vote over all azimuths finds the true directions there too.
//
// Geometry. v: the unit vertical (measured from the vertical segments, else (0, 1, 0)); the horizon is the
// great circle ⟂ v, with basis e1 = z - (z·v) v (normalized: the optical axis projected on the horizon) and
// e2 = v × e1. A non-vertical segment with great-circle normal n meets the horizon in the direction
// d = n × v / |n × v|, at azimuth φ = atan2(d·e2, d·e1) (undirected: φ mod π; φ = 0 is straight ahead, φ > 0
// to the right). |n × v| = cos(angle between the segment's plane normal and v) = sin of the angle at which
// its great circle crosses the horizon; segments crossing at less than `min_crossing_rad` (lines lying
// along the horizon) give an ill-conditioned φ and do not vote.
// Each segment votes its length at φ (bins of `bin_rad`, smoothed by a 5-tap binomial kernel). A Manhattan
// scene has two perpendicular horizontal directions, so the frame is the φ* maximizing S(φ) + S(φ + π/2);
// its axis nearer the optical axis (|φ| ≤ π/4) is `forward`, the other `lateral`; forward's azimuth is then
// refined to the length-weighted mean of the crossings within 2° of its bin. Supports are fractions of the
// voting length.
// Rival frame: the best frame φ_r whose axes lie at least `rival_gap_rad` from φ*'s (|φ_r - φ*| mod π/2 ≥ the
// gap), its score S(φ_r) + S(φ_r + π/2). A scene whose two best frames score alike has no one frame to judge a
// vanishing point by (corridor_check.hpp: ambiguous). Within the gap lie the best frame's own shoulders: on
// the simulator's weaving corridor the frame's peak has shoulders at 7-10° that score up to 0.8 of it.
#pragma once
#include <vector>

#include <Eigen/Dense>

#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/line_segment.hpp"

namespace wvs {

struct ManhattanHorizonParams {
    double bin_rad = 0.5 * M_PI / 180.0;           // azimuth bin, in [rad]
    double min_crossing_rad = 5.0 * M_PI / 180.0;  // flatter crossings of the horizon do not vote, in [rad]
    double rival_gap_rad = 20.0 * M_PI / 180.0;    // a rival frame lies this far from the best (mod π/2), [rad]

    void validate() const;  // throws wvs::Error naming the first bad field
};

struct ManhattanHorizon {
    bool found = false;                   // enough voting length for a frame
    Eigen::Vector3d vertical{0, 1, 0};    // unit, camera frame (y down)
    Eigen::Vector3d forward{0, 0, 1};     // unit, z > 0: the frame axis nearer the optical axis
    Eigen::Vector3d lateral{1, 0, 0};     // unit, ⟂ forward and vertical
    double forward_azimuth = 0.0;         // φ of forward, in [rad], in [-π/4, π/4]
    double forward_support = 0.0;         // S(forward) / voting length, in [0, 1]
    double lateral_support = 0.0;         // S(lateral) / voting length, in [0, 1]
    double voting_length = 0.0;           // in [px]
    double frame_score = 0.0;             // (S(φ*) + S(φ* + π/2)) / voting length, in [0, 1]
    double rival_score = 0.0;             // the same for the rival frame φ_r (0: none), in [0, 1]
    double rival_azimuth = 0.0;           // φ_r of the rival frame's axis nearer the optical axis, in [rad]
    Eigen::Vector3d e1{0, 0, 1}, e2{1, 0, 0};  // horizon basis: optical axis on the horizon, and v × e1
    std::vector<double> support;          // smoothed vote per azimuth bin over [0, π), fraction of voting length

    // Azimuth φ of a direction's projection on the horizon, in [-π/2, π/2) (0: straight ahead), in [rad].
    double azimuth(const Eigen::Vector3d& d) const;
    // Smoothed share of the vote at the azimuth of d, in [0, 1] (0 when not found).
    double support_at(const Eigen::Vector3d& d) const;
    // The rival frame's score over the frame's, in [0, 1] (1: a tie; 0 when the frame has no vote).
    double rival_ratio() const { return frame_score > 0.0 ? rival_score / frame_score : 0.0; }
};

// |φ_a - φ_b| folded to [0, π/2] (undirected azimuths), in [rad].
double azimuth_gap(double a, double b);
// |φ_a - φ_b| folded to [0, π/4]: how far apart two Manhattan frames are (a frame repeats every π/2), in [rad].
double frame_gap(double a, double b);

// segments: non-vertical, rectified pixels; vertical: the unit vertical direction to use.
ManhattanHorizon estimate_manhattan_horizon(const std::vector<LineSegment>& segments, const Eigen::Vector3d& vertical,
                                            const CameraModel& camera, const ManhattanHorizonParams& params = {});

}  // namespace wvs

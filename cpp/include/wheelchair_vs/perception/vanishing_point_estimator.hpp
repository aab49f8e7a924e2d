// Vanishing point f_t = (x_f, y_f) of the corridor (paper §4.1).
//
// Gaussian-sphere voting [Rother 2000]: each non-vertical segment, with its extremities in normalized
// coordinates p1, p2 (z = 1), is the great circle of normal n = p1 × p2 / |p1 × p2|; a direction d on the
// sphere lies on it when n·d = 0. The forward hemisphere, restricted to directions that project inside the
// image widened by `search_margin`, is binned uniformly in (atan x, atan y); each segment votes its length
// along its great circle; the accumulator is smoothed (3x3 Gaussian) and its peak is the vanishing direction.
// Two priors keep the vote on the corridor's forward direction:
//  - the Manhattan prior: d is perpendicular to the vertical direction v (least squares over the vertical
//    segments, n_i·v = 0), so bins are weighted by exp(-½ (asin|d·v| / horizon_sigma)²) — without it the
//    ceiling/floor tiles of 3 of the 14 YUD photographs win the vote (errors 26-39°). With
//    `level_camera_prior` (the mount of eq (1)-(2) is level), v = (0, 1, 0) unless the measured vertical is
//    within `max_tilt_rad` of it: a turning chair's motion blur erases or skews the vertical edges first, and
//    then a wall/floor corner of the end wall, 10° below the horizon, won the vote (simulator, 0.7 rad/s).
//    Off by default: on pitched cameras (YUD's handheld P1020912, CMU's rgb_0185) it costs 15° and a frame;
//  - the image: a corridor-following camera looks down the corridor, so bins projecting outside the image
//    (inside the margin) are weighted by `outside_image_weight`;
//  - tracking: once a point is held, bins farther than `gate_rad` from it are weighted by
//    `outside_gate_weight`, so clutter (a person walking through, paper Fig. 5) must clearly outvote the
//    corridor to move it.
// Refinement on the inliers (|n_i·d| < sin inlier_rad): d minimizes Σ w_i (n_i·d)², the smallest
// eigenvector of Σ w_i n_i n_iᵀ (w_i = length), repeated `refine_iterations` times. Then, with a measured
// vertical, the forward, vertical and lateral axes are refined jointly as a rotation (manhattan_frame.hpp,
// `frame`): on YUD the point refined alone was 0.8° (median) from perpendicular to the vertical, its error
// mostly elevation. The inlier flags, the confidence and the distinct lines stay those of the vote's point.
// Confidence = inlier length / non-vertical length, in [0, 1].
// Distinct directions: the inliers grouped by image orientation (gaps > `distinct_direction_rad`); the
// pieces of one line (LSD splits it at every crossing, and sees both edges of a thick one) count once.
// Fewer than `min_distinct_directions` is no vanishing point. Measured: YUD corridors 8-29, CMU 14 and 4
// (a plain wall with its skirting), but a frame of 5-40 random long lines also reaches 2-11, so this only
// removes the poorest chance meetings: clutter can still look like a vanishing point to this method.
// Temporal filter (§4.1): f_t = α_f f_{t-1} + (1 - α_f) f_measured, on normalized (x_f, y_f).
#pragma once
#include <vector>

#include <Eigen/Dense>

#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/line_segment.hpp"
#include "wheelchair_vs/perception/manhattan_frame.hpp"

namespace wvs {

struct VanishingPointParams {
    double bin_rad = 0.5 * M_PI / 180.0;            // accumulator bin size, in [rad]
    double search_margin = 0.25;                     // search window beyond the image, fraction of its size
    double horizon_sigma_rad = 3.0 * M_PI / 180.0;   // Manhattan prior width, in [rad]; 0 disables it
    bool level_camera_prior = false;                 // the vertical is (0, 1, 0) unless measured near it
    double max_tilt_rad = 5.0 * M_PI / 180.0;        // a measured vertical further from (0, 1, 0) is not used
    double vertical_inlier_rad = 3.0 * M_PI / 180.0; // inlier band of the vertical direction, in [rad]
    double inlier_rad = 1.5 * M_PI / 180.0;          // inlier band of the refinement, in [rad]
    int refine_iterations = 5;
    int min_inliers = 4;                             // fewer inliers: no vanishing point this frame
    int min_distinct_directions = 3;                 // fewer distinct inlier lines: no vanishing point
    double distinct_direction_rad = 1.5 * M_PI / 180.0;  // orientation gap separating two lines, in [rad]
    double min_confidence = 0.08;                    // lower confidence: no vanishing point this frame
    double alpha_f = 0.1;                            // temporal filter α_f of §4.1, in [0, 1)
    double gate_rad = 4.0 * M_PI / 180.0;            // tracking gate around the held point, in [rad]
    double outside_gate_weight = 0.4;                // vote weight beyond the gate while tracking, in (0, 1]
    double outside_image_weight = 0.6;               // vote weight of directions projecting outside the image
    int max_held_frames = 0;  // frames the filtered point is held when a frame has none (0: never — a
                              // lost frame must not become motion)
    int min_confirmed_frames = 1;  // consecutive measurements within gate_rad of each other needed before a
                                   // new point is valid (1: at once; 2+ guards against clutter that meets
                                   // by chance in one frame, at the cost of that many frames of latency)
    ManhattanFrameParams frame;    // joint refinement of forward, vertical, lateral (manhattan_frame.hpp)

    void validate() const;  // throws wvs::Error naming the first bad field
};

// One frame's measurement, before the temporal filter.
struct VanishingPointMeasurement {
    bool found = false;
    Eigen::Vector3d direction{0, 0, 1};  // unit vanishing direction, camera frame (z forward)
    double x = 0.0, y = 0.0;             // its normalized image coordinates
    double confidence = 0.0;             // in [0, 1]
    int inliers = 0;                     // number of inlier segments
    int directions = 0;                  // distinct inlier lines (by orientation)
    std::vector<bool> inlier;            // per non-vertical segment (of the vote's refined point)
    Eigen::Vector3d vote_direction{0, 0, 1};  // the vote's point refined alone, before the Manhattan frame
    bool frame_refined = false;          // direction is the forward axis of the refined Manhattan frame
    Eigen::Vector3d frame_vertical{0, 1, 0};  // that frame's vertical (when frame_refined)
    bool vertical_found = false;
    Eigen::Vector3d vertical{0, 1, 0};   // unit vertical direction, camera frame (y down)
    Eigen::Vector3d prior_vertical{0, 1, 0};  // the vertical the Manhattan prior used ((0, 1, 0) when none)
};

// The filtered vanishing point.
struct VanishingPointState {
    bool valid = false;
    double x = 0.0, y = 0.0;   // filtered normalized coordinates
    double confidence = 0.0;   // of the last measurement, halved for every held frame
    int held_frames = 0;       // consecutive frames without a measurement
    int confirmations = 0;     // consecutive consistent measurements while not yet valid
    double cand_x = 0.0, cand_y = 0.0;  // the measurement being confirmed
};

class VanishingPointEstimator {
public:
    VanishingPointEstimator(const CameraModel& camera, const VanishingPointParams& params = {});

    // Votes, refines; uses the tracking prior when the state is valid. Segments in rectified pixels.
    // prior (optional, unit, camera frame): gate the vote around this direction instead of the held point
    // (bins farther than prior_gate_rad weighted by outside_gate_weight), e.g. the scene's Manhattan forward
    // axis when the first vote disagreed with it (corridor_check.hpp).
    VanishingPointMeasurement measure(const std::vector<LineSegment>& non_vertical,
                                      const std::vector<LineSegment>& vertical, const Eigen::Vector3d* prior = nullptr,
                                      double prior_gate_rad = 0.0) const;
    // Temporal filter; returns the new state.
    const VanishingPointState& update(const VanishingPointMeasurement& m);
    void reset() { state_ = VanishingPointState{}; }

    const VanishingPointState& state() const { return state_; }
    const VanishingPointParams& params() const { return params_; }

private:
    CameraModel camera_;
    VanishingPointParams params_;
    VanishingPointState state_;
    double a_min_ = 0, b_min_ = 0;  // window lower corner, atan(x), atan(y), in [rad]
    int n_a_ = 0, n_b_ = 0;         // accumulator columns (x) and rows (y)
    std::vector<Eigen::Vector3d> bin_dirs_;  // unit direction at each bin centre, row-major
    std::vector<double> col_tan_, row_tan_;      // x = tan(atan x) at column centres, y at row centres
    std::vector<double> col_edges_, row_edges_;  // x, y at the bin edges (n + 1 each)
    std::vector<bool> in_image_;                 // bin centre projects inside the image
};

// Distinct lines among orientations in [0, π) (LineSegment::orientation): sorted, split where consecutive
// ones differ by more than gap_rad, the wrap-around at π joining the first and last groups.
int distinct_directions(std::vector<double> orientations, double gap_rad);

}  // namespace wvs

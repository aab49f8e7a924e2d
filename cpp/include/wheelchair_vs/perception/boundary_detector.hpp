// Wall/floor boundaries (paper §4.2): among the segments that contribute to the vanishing point (their line
// passes within `vp_distance_px` of it) and lie below it, the one whose line (re-drawn through the vanishing
// point) passes within `foot_distance_px` of the bottom ends of the most vertical segments is the boundary,
// one on each side of the point. Score = number of vertical feet + length / `length_norm_px` (the length
// term decides where no vertical segment reaches the floor, e.g. a plain wall).
// Baseboards: a dark skirting gives two lines through the vanishing point, its top (wall side) and its
// bottom (the real floor edge, steeper in the image). When the gray image is given, the winner is replaced
// by the nearest steeper candidate (within `floor_edge_max_angle_rad`, at least `floor_edge_min_length`
// of its length) when the band between the two differs in mean intensity
// from the floor beyond (sampled 1.5 gaps past it) by more than `floor_edge_contrast` gray levels: a band
// that is not floor is a skirting; a band that looks like the floor beyond it (a painted stripe, a tile
// joint) keeps the first line.
// Angles: the line x cos θ + y sin θ = ρ in normalized coordinates through f = (x_f, y_f) with direction
// (dx, dy), dy > 0, has θ = atan2(-dx, dy) (so a floor line at lateral offset X has tan θ = -X/h).
#pragma once
#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/line_segment.hpp"

namespace wvs {

struct BoundaryParams {
    double vp_distance_px = 6.0;        // max distance of a candidate's line to the vanishing point, in [px]
    double foot_distance_px = 8.0;      // max distance of a vertical foot to the boundary, in [px]
    double min_angle_from_vertical_rad = 4.0 * M_PI / 180.0;    // steeper candidates are wall verticals
    double min_angle_from_horizontal_rad = 4.0 * M_PI / 180.0;  // flatter ones never reach the floor
    double min_length_px = 20.0;        // shorter candidates are ignored, in [px]
    double length_norm_px = 100.0;      // length worth one vertical foot, in [px]
    double floor_edge_max_angle_rad = 6.0 * M_PI / 180.0;  // skirting top/bottom angle gap, in [rad]
    double floor_edge_min_length = 0.35;  // of the winner's length
    double floor_edge_contrast = 20.0;    // band vs floor mean intensity, in gray levels
    // Hysteresis: with the last frame's boundaries given, a candidate's score is multiplied by
    // 1 + hold_gain exp(-½ ((φ - φ_prev) / hold_sigma_rad)²), φ its angle from the image v axis on its side and
    // φ_prev the last boundary's, so that a full detection keeps the floor-parallel line it chose unless
    // another one clearly wins (on real textures a detection every frame swaps a boundary for another such line
    // in 38 % of consecutive frames: docs/perception-integrity.md, "Frame to frame").
    // Default 3 (0 turns it off): on the 31 in-frame photographs' rotation sequences (eval-perception
    // --sequences, detection every frame) boundary changes > 3° between frames 414 -> 237 of 1092 pairs, the
    // accuracy and the out-of-frame integrity unchanged; SAFETY.md's fault table and the closed loop re-measured
    // with it (0 collisions, 0 unsafe motion events, the same stop latencies).
    double hold_gain = 3.0;               // 0: no hysteresis
    double hold_sigma_rad = 1.5 * M_PI / 180.0;

    void validate() const;  // throws wvs::Error naming the first bad field
};

struct Boundary {
    bool found = false;
    double theta = 0.0;                 // normal angle, normalized coordinates, in [rad]
    double rho = 0.0;                   // x cos θ + y sin θ = ρ, normalized
    std::array<double, 4> segment{0, 0, 0, 0};  // vanishing point -> image border, rectified [px]
    int feet = 0;                       // vertical segments ending on it
    double score = 0.0;
    bool skirting_corrected = false;    // moved from a skirting's top to its bottom edge
};

struct Boundaries {
    Boundary left, right;
};

// segments: all candidates, vertical: the vertical ones; (vp_u, vp_v) the vanishing point in rectified
// pixels; gray: the rectified 8-bit image, full size or downscaled (optional: without it no skirting
// correction); previous: the last frame's boundaries (optional: the hysteresis above, with hold_gain > 0).
Boundaries detect_boundaries(const std::vector<LineSegment>& segments, const std::vector<LineSegment>& vertical,
                             double vp_u, double vp_v, const CameraModel& camera, const BoundaryParams& params = {},
                             const cv::Mat* gray = nullptr, const Boundaries* previous = nullptr);

}  // namespace wvs

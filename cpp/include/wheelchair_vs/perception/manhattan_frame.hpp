// The scene's three orthogonal directions refined jointly from their segments (the last step of the
// vanishing-point measurement, after the vote; as Lu et al. 2017 do for their Manhattan frame).
//
// Why: the vote's point is refined on its own inliers (vanishing_point_estimator.hpp), the vertical on the
// vertical segments, each alone. On YUD's in-frame photographs the two came out 0.8° from perpendicular
// (median), and the forward direction's error was mostly its elevation: its component along the true
// vertical, which the forward lines (few, and short near the point) fix poorly, while its azimuth was
// within 0.3° (median). A Manhattan scene's forward direction is perpendicular to its vertical, so the
// many long vertical edges and the lateral lines also fix the forward direction's elevation, through R.
//
// Model: R = [l v f] (columns: lateral, vertical, forward; a rotation). Each segment, with its great-circle
// normal n (the plane through the camera centre and the segment, normalized coordinates), belongs to the
// axis r_k of R minimizing |n·r_k| / sin(band_k), when that ratio is below 1 (else to none). R minimizes
//   Σ_i w_i (n_i · R e_k(i))²,   w_i = segment length [px],
// by Gauss-Newton on the rotation: R ← R exp([δ]×), with residual r_i = m·e_k (m = Rᵀ n_i) and Jacobian
// ∂r_i/∂δ = e_k × m; the assignment is redone at every iteration.
// Start: the vote's forward f0 and the measured vertical v0, made orthonormal (polar decomposition of
// [v0 × f0, v0, f0]). Not refined (found = false): fewer than min_inliers vertical or forward segments; f0
// and v0 more than max_skew_rad from perpendicular (not a Manhattan pair, or one of them is wrong); the
// refined forward farther than max_shift_rad from f0.
#pragma once
#include <vector>

#include <Eigen/Dense>

#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/line_segment.hpp"

namespace wvs {

struct ManhattanFrameParams {
    bool enabled = true;
    double forward_band_rad = 1.0 * M_PI / 180.0;   // inlier band of the forward axis, in [rad]
    double vertical_band_rad = 3.0 * M_PI / 180.0;  // of the vertical axis, in [rad] (= the vote's vertical_inlier_rad)
    double lateral_band_rad = 1.0 * M_PI / 180.0;   // of the lateral axis, in [rad]
    int iterations = 10;                            // Gauss-Newton steps (each with a new assignment)
    int min_inliers = 3;                            // forward and vertical segments needed
    double max_skew_rad = 3.0 * M_PI / 180.0;       // |90° - angle(f0, v0)| above this: no refinement, in [rad]
    double max_shift_rad = 3.0 * M_PI / 180.0;      // refined forward farther from f0: rejected, in [rad]

    void validate() const;  // throws wvs::Error naming the first bad field
};

struct ManhattanFrame {
    bool found = false;                 // refined (see the header for when it is not)
    Eigen::Vector3d forward{0, 0, 1};   // unit, z > 0
    Eigen::Vector3d vertical{0, 1, 0};  // unit, y > 0 (down)
    Eigen::Vector3d lateral{1, 0, 0};   // unit, vertical × forward
    int forward_inliers = 0, vertical_inliers = 0, lateral_inliers = 0;
    double rms_rad = 0.0;               // weighted RMS of n·r over the inliers (≈ angle), in [rad]
    int iterations = 0;                 // Gauss-Newton steps done
};

// segments: all of the frame's segments (vertical and non-vertical), rectified pixels. forward0, vertical0:
// unit directions, camera frame.
ManhattanFrame refine_manhattan_frame(const std::vector<LineSegment>& segments, const CameraModel& camera,
                                      const Eigen::Vector3d& forward0, const Eigen::Vector3d& vertical0,
                                      const ManhattanFrameParams& params = {});

}  // namespace wvs

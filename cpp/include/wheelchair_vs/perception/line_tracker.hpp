// Frame-to-frame tracking of the corridor lines (issue 13): the two wall/floor boundaries and a few other
// lines through the vanishing point are predicted from the last frames, and LSD (the project's detector,
// same parameters) runs only on narrow strips along the predicted lines and on a small window around the
// predicted vanishing point, instead of on the whole frame. A full detection initialises the tracker and
// recovers it whenever the loss rule below fires (FeatureExtractor does both, in the same frame).
//
// Prediction (one frame ahead, rectified full-resolution pixels):
//   f̂_t = f_{t-1} + g (f_{t-1} - f_{t-2})        vanishing point (u, v), in [px]
//   α̂_k = α_k + g (α_k - α_k,prev)               image angle of line k's ray from the VP, atan2(dv, du), [rad]
// with g = velocity_gain.
// Band of line k: the points f̂ + r a_k + t n_k (a_k = (cos α̂_k, sin α̂_k), n_k its normal) with r in
// [r_near - extent_margin_px, r_far + extent_margin_px] ∩ [0, image border] ([r_near, r_far] the line's
// support on the last frame: its segments within vp_distance_px of the ray; a boundary's band always runs
// on to the image border) and |t| <= w = band_px + r_max tan(band_angle_rad). The band is resampled
// (bilinear, at the LSD processing scale) into a strip image whose x axis runs along the line, and LSD runs
// on the strip: the line stays whole and away from the strip's borders. (Axis-aligned tiles were tried
// first: they cut a slanted line into pieces, each bent at the tile border, and biased the VP height by
// 0.17° on the rendered sequence against -0.04° for the full detection.) The VP window is an axis-aligned
// crop of ±vp_window_px.
//
// Measurement on the strip segments (merged, split vertical / non-vertical as in a full detection):
//  - vanishing point: the direction d minimising Σ w_i (n_i·d)² over the non-vertical segments' great circles
//    with |n_i·d| < sin(inlier_rad), iterated from d̂ (the first pass admits |n_i·d̂| < sin(max_vp_jump_rad +
//    inlier_rad)); the VP parameters' min_inliers, min_distinct_directions, min_confidence apply (the
//    confidence being the inlier share in the strips: they hold mostly corridor lines, so FeatureExtractor
//    gives a tracked frame the confidence of the full detection it is tracked from, not this share);
//    the point reported is the strips' point plus the offset b = f_detected - f_strips,0 measured by calibrate()
//    on the detection's own frame (normalized coordinates). The full detection's point comes from every line,
//    the Manhattan frame and the integrity check's second vote; the strips see four lines. On yud-indoor's
//    photographs the two differed by up to 2.7° on an unchanged frame, so the strips' own point lost the
//    track (vp_jump) or moved the boundaries' rays out of their windows (boundary_lost) where nothing moved;
//    with the offset an unchanged frame is tracked to the detection's point, and the strips measure its motion;
//  - boundaries: each tracked boundary keeps its identity. Candidates are the strip segments below the
//    filtered vanishing point (the α_f blend the temporal filter will give) that lie on a ray through it
//    (their line within vp_distance_px of it, or both extremities within piece_fit_px of their
//    least-squares ray through it) at an angle within
//    max_boundary_jump_rad + select_sigma_rad of the prediction; the one maximising
//    length · exp(-½ (Δα / select_sigma_rad)²) wins; its line's pieces (within 0.5°) are fitted to one ray
//    through the point (length-weighted least squares of their extremities), and detect_boundaries on that
//    ray's extent gives the boundary. (Each piece's own line passing within vp_distance_px of the point was
//    the first rule: on real floor edges broken by furniture it lost the boundary of 5 of 14 YUD photographs
//    in a still sequence, where nothing moved.) No skirting correction: the full detection chose the floor
//    edge, tracking follows it rather than the skirting top a few degrees away.
//
// Loss rule (track() returns false and names the reason; the frame is then fully detected):
//  1. revalidate: `revalidate_frames` tracked frames in a row (a slow slide), or `revalidate_missing_frames`
//     while only one boundary is tracked (the other hidden by a person or not found: it may be back);
//  2. vp_support: the strips do not give a vanishing point (too few inliers / directions / confidence);
//  3. vp_jump: it lies more than max_vp_jump_rad from its prediction (beyond what the chair turns in a frame:
//     0.7 rad/s at 15 fps is 2.7°, the constant-velocity prediction takes most of it);
//  4. boundary_lost: a boundary tracked on the last frame is not found in its band;
//  5. boundary_jump: its normal angle θ moved more than max_boundary_jump_rad from the prediction's;
//  6. boundary_support: the pieces of its line (within 0.5°) sum to less than min_support_px, or, for a
//     boundary that had less than that in the strips of its detection frame (the full detection accepts a
//     boundary on one 20 px piece), to less than 3/4 of what it had there;
//  7. inconsistent_width: the caller's integrity width check (corridor_check.hpp) fails on the tracked
//     boundaries (FeatureExtractor declares it with refuse());
//  8. unconfirmed (confirm_detection): the last full detection did not continue a valid frame (the frame before
//     it had no valid features, or its vanishing point lay more than max_vp_jump_rad away), so it is not tracked
//     from and not calibrated on; the next detection that continues it starts the track. Measured on the 40
//     out-of-frame photographs of yud-more as rotation sequences (30 frames, exact): frames ok but more than 5°
//     off 48 with a detection every frame, 59 tracking without this rule, 49 with it (docs/line-tracking.md);
// calibrate() runs the strips on the detection frame itself: when they give no point, or one farther than
// max_vp_jump_rad from the detection's, or lose every boundary there, the lines cannot be tracked and the next
// frame says so (vp_support, vp_jump, boundary_lost) without trying. When they lose one boundary of two, that
// line stays a line of the vanishing point (kind Other: its strip keeps voting, so the offset b holds) and the
// other boundary is tracked; rule 1's missing-boundary revalidation looks for the lost one again. (Before
// 2026-12-24 one lost boundary made the frame untrackable: a boundary the full detection finds on some frames
// and not on others, which the strips cannot follow, then cost a full detection on every frame. YUD rotation
// sequences with camera artifacts, tracking on: tracked 355 -> 383 of 930 in-frame frames, ok but > 5° off 16 ->
// 15, out of frame unchanged; docs/line-tracking.md.)
// Line identity: a line's rate is taken from the nearest previous line of its kind within 3° (a full
// detection may pick another line for a boundary: on P1080092 of yud-indoor the left one alternated between
// two lines 9° apart, whose difference extrapolated lost the next frame); on tracked frames the extra lines
// are re-measured on the inlier nearest each (within 3°) or kept, and every line keeps the detection's extent
// along its ray, so that the strips, and calibrate()'s offset, stay those of the detection frame.
// Full detections are never refused; a frame whose features are not valid (no corridor) resets the tracker.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "wheelchair_vs/perception/boundary_detector.hpp"
#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/corridor_features.hpp"
#include "wheelchair_vs/perception/line_segment.hpp"
#include "wheelchair_vs/perception/line_segment_detector.hpp"
#include "wheelchair_vs/perception/segment_merger.hpp"
#include "wheelchair_vs/perception/vanishing_point_estimator.hpp"

namespace wvs {

struct LineTrackerParams {
    // Track between full detections (false: detect every frame). On by default since 2026-12-23: with
    // confirm_detection a tracked sequence lets through as many wrong corridors as a detection on every frame,
    // to within one frame (out-of-frame photographs' rotation sequences: 49 against 48 of 1200 frames ok but
    // more than 5° off, docs/line-tracking.md), SAFETY.md's fault tables are measured with it, and a frame
    // costs ~2 ms instead of ~10. A chair YAML turns it off with camera.tracking: false.
    bool enabled = true;
    double band_px = 10.0;                        // band half-width at the vanishing point, in [px]
    double band_angle_rad = 1.5 * M_PI / 180.0;   // band widening with the distance from the VP, in [rad]
    double extent_margin_px = 64.0;               // band beyond the last support along the line, in [px]
    double vp_window_px = 8.0;                    // half-size of the window around the predicted VP, in [px]
    int extra_lines = 2;                          // VP inlier lines tracked besides the boundaries
    double extra_min_length_px = 40.0;            // shorter inliers are not tracked as extra lines, in [px]
    double extra_spacing_rad = 10.0 * M_PI / 180.0;  // angle between any two tracked lines, in [rad]
    double max_vp_jump_rad = 2.5 * M_PI / 180.0;  // VP farther from its prediction: lost, in [rad]
    double max_boundary_jump_rad = 3.0 * M_PI / 180.0;  // boundary θ farther from its prediction: lost, [rad]
    double min_support_px = 40.0;                 // edge support of a tracked boundary, in [px]
    double select_sigma_rad = 0.75 * M_PI / 180.0;  // preference for the band line nearest the prediction
    // A boundary piece's ends lie this close to a ray through the VP, in [px]: 2.4 pixels of the strips' LSD image
    // (processing scale 0.5 x strip_scale_across 2 x LSD's own 0.8). At 2 px the strips of a detection frame
    // missed boundaries the detection had found (pieces 2.1-2.5 px off the ray through its point, which the
    // detection lets lie up to vp_distance_px from the line) and chains of detections followed; 3 px was chosen
    // on the tuning photographs' rotation sequences (2 / 3 / 4 px: tracked 334 / 348 / 355 exact, 291 / 318 / 330
    // with camera artifacts; p90 error of tracked frames 1.40 / 1.40 / 1.45 and 1.58 / 1.49 / 1.55 deg).
    double piece_fit_px = 3.0;
    double strip_scale_along = 1.0;   // strip resolution along the line, in LSD-image pixels per pixel
    double strip_scale_across = 2.0;  // across it: finer, the line's position is what the VP is made of
    double velocity_gain = 1.0;                   // g of the prediction (1: constant velocity, 0: position)
    int revalidate_frames = 10;                   // tracked frames in a row before a full detection
    int revalidate_missing_frames = 2;            // the same while one boundary is not tracked
    // A full detection is tracked from only when it continues a valid frame: the frame before it had valid
    // features and its vanishing point lies within max_vp_jump_rad of that frame's (else loss `unconfirmed` on
    // the next frame, which is detected again). A wrong corridor that one detection lets through between refused
    // frames is then re-checked on the next frame instead of followed for revalidate_frames.
    bool confirm_detection = true;

    void validate() const;  // throws wvs::Error naming the first bad field
};

// Why the last track() call did not track (None when it did).
enum class TrackLoss {
    None,
    NotReady,         // nothing to track from (start, or the last frame had no valid features)
    Revalidate,       // revalidate_frames tracked in a row
    VpSupport,        // too little line support for the vanishing point in the strips
    VpJump,           // vanishing point beyond max_vp_jump_rad of its prediction
    BoundaryLost,     // a tracked boundary not found in its band
    BoundaryJump,     // a boundary beyond max_boundary_jump_rad of its prediction
    BoundarySupport,  // a boundary with less than min_support_px of segments on it
    InconsistentWidth,  // the tracked boundaries fail the integrity width check (declared by the caller)
    Unconfirmed,      // the last full detection did not continue a valid frame (confirm_detection)
};
const char* to_string(TrackLoss l);

// One tracked line: a ray from the vanishing point.
struct TrackedLine {
    enum class Kind { Left, Right, Other } kind = Kind::Other;
    double angle = 0.0;    // image angle of the ray, atan2(dv, du), in [rad]
    double rate = 0.0;     // its change over the last frame, in [rad/frame]
    double r_near = 0.0;   // support along the ray, distance from the VP, in [px]
    double r_far = 0.0;
};

// One band resampled along its line: the rectangle from (u0, v0) along the image angle `angle` for `length`,
// `half_width` on each side, rectified full-resolution [px].
struct BandStrip {
    double u0 = 0.0, v0 = 0.0;   // start on the line, in [px]
    double angle = 0.0;          // atan2(dv, du), in [rad]
    double length = 0.0;         // in [px]
    double half_width = 0.0;     // in [px]
};

// The strips and segments of one tracked frame (rectified full-resolution pixels), for tests and overlays.
struct TrackFrame {
    std::vector<BandStrip> strips;        // one per tracked line
    cv::Rect window;                      // around the predicted VP, in the pixels of the LSD image
    double vp_u = 0.0, vp_v = 0.0;        // predicted vanishing point, in [px]
    std::vector<TrackedLine> predicted;   // predicted lines
    std::vector<LineSegment> band[2];     // segments of the left / right boundary's line
};

class LineTracker {
public:
    LineTracker(const CameraModel& camera, const LineTrackerParams& params, const LineSegmentDetectorParams& lsd,
                const SegmentMergerParams& merger, double vertical_tolerance_rad, const VanishingPointParams& vp,
                const BoundaryParams& boundary);

    // A state to predict from.
    bool ready() const { return ready_; }
    int tracked_in_row() const { return tracked_in_row_; }
    const std::vector<TrackedLine>& lines() const { return lines_; }

    // Tracks one rectified frame (full size or at the LSD processing scale). `vp` is the estimator's state
    // before this frame (its α_f blends the measurement). On success (true) fills segments, raw_segments,
    // vertical, non_vertical, measurement (not yet filtered), vp_inlier and boundaries (through the filtered
    // point) of `det`; on loss returns false, `det` unspecified, loss() says why.
    bool track(const cv::Mat& gray, const VanishingPointState& vp, double alpha_f,
               std::vector<LineSegment>* segments, std::vector<LineSegment>* vertical,
               std::vector<LineSegment>* non_vertical, VanishingPointMeasurement* measurement,
               Boundaries* boundaries, int* raw_segments, TrackFrame* frame = nullptr);

    // The final features of a frame (tracked or detected; vp_u/vp_v rectified [px]) and what they were made
    // of: the state for the next prediction. Features that are not valid reset the tracker.
    void observe(const CorridorFeatures& f, const std::vector<LineSegment>& segments,
                 const std::vector<LineSegment>& non_vertical, const std::vector<bool>& vp_inlier,
                 const Boundaries& boundaries, bool tracked);

    // After observe() of a full detection: measures, on that same frame, the point the strips along the new
    // lines give (zero velocity) and keeps its offset from the detection's measurement (x_detected,
    // y_detected, normalized): tracked frames report the strips' point plus that offset, so that an
    // unchanged frame is tracked to the detection's own point. When the strips give no point, or one farther
    // than max_vp_jump_rad from the detection's, the next track() declares that loss (vp_support, vp_jump):
    // the tracked lines do not fix the point the full detection found.
    void calibrate(const cv::Mat& gray, double x_detected, double y_detected);
    double bias_x() const { return bias_x_; }
    double bias_y() const { return bias_y_; }

    void reset();
    TrackLoss loss() const { return loss_; }
    // The caller refuses a frame track() accepted (a check it runs on the result): the frame is detected.
    void refuse(TrackLoss why) { loss_ = why; }
    const LineTrackerParams& params() const { return params_; }

private:
    bool lose(TrackLoss why);
    void clear_calibration();  // no offset, the default support, nothing declared untrackable
    // Unit direction of the rectified full-resolution pixel (u, v): (x(u), y(v), 1) normalized.
    Eigen::Vector3d direction_of(double u, double v) const {
        return Eigen::Vector3d(camera_.x_of_u(u), camera_.y_of_v(v), 1.0).normalized();
    }
    // Strips along `pred` (rays from (pu, pv), rectified [px]) and the window around that point: LSD on each,
    // merged, classified; the vanishing point by least squares from (pu, pv). False when it has too little
    // support (measurement->found false).
    bool measure_strips(const cv::Mat& gray, double pu, double pv, const std::vector<TrackedLine>& pred,
                        std::vector<LineSegment>* segments, std::vector<LineSegment>* vertical,
                        std::vector<LineSegment>* non_vertical, VanishingPointMeasurement* measurement,
                        int* raw_segments, TrackFrame* frame);
    // Boundary line l re-measured through the point (fu, fv) on the strips' segments (see the header): the
    // boundary and the length of its pieces, in [px]; or why it is lost.
    TrackLoss measure_boundary(const TrackedLine& l, double fu, double fv, const std::vector<LineSegment>& segments,
                               const std::vector<LineSegment>& vertical, Boundary* out, double* on_line,
                               TrackFrame* frame) const;

    CameraModel camera_;
    LineTrackerParams params_;
    LineSegmentDetectorParams lsd_params_;
    SegmentMergerParams merger_;
    double vertical_tolerance_rad_;
    VanishingPointParams vp_params_;
    BoundaryParams boundary_params_;
    cv::Ptr<cv::LineSegmentDetector> lsd_;
    cv::Mat strip_;  // reused buffer

    bool ready_ = false;
    int tracked_in_row_ = 0;
    TrackLoss loss_ = TrackLoss::NotReady;
    double vp_u_ = 0.0, vp_v_ = 0.0;    // last vanishing point, rectified [px]
    double vel_u_ = 0.0, vel_v_ = 0.0;  // its change over the last frame, in [px/frame]
    double bias_x_ = 0.0, bias_y_ = 0.0;  // detection's point minus the strips' on its frame, normalized
    TrackLoss untrackable_ = TrackLoss::None;  // calibrate() found the strips cannot fix the point
    double ref_support_[2] = {0.0, 0.0};  // left / right boundary pieces in the detection frame's strips, [px]
    std::vector<TrackedLine> lines_;
};

}  // namespace wvs

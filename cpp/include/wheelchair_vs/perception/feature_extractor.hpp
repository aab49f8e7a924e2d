// The visual features of one rectified frame (paper §4): line segments (LSD) -> merging -> vertical /
// non-vertical -> vanishing point (Gaussian sphere + temporal filter) -> wall/floor boundaries ->
// θ_l, θ_r -> θ_m (eq 5), ρ_m (eq 4), corridor width h |tan θ_l - tan θ_r| (paper-notes item 2).
// A level camera turned by ψ (x_f = tan ψ) sees a floor line at lateral offset X with tan θ = -X/(h cos ψ),
// so the width is h |tan θ_l - tan θ_r| cos ψ (item 2 when aligned). With one boundary only (the chair
// close to a wall) the other is inferred from the known corridor width W: tan θ_r = tan θ_l - W/(h cos ψ)
// (or tan θ_l = tan θ_r + W/(h cos ψ)), θ_m follows, width_m stays NaN and `theta_m_from_width` says so. W is
// the width the last frames measured with both boundaries (corridor_width_memory.hpp, when the frames have a
// time), else the configured W_cor; `inferred_width_m` says which was used.
// Integrity (corridor_check.hpp): the vanishing point must be the forward axis, in view, of the scene's
// Manhattan frame (voted over the whole horizon), and the boundaries must agree with h and W_cor; a frame
// that fails keeps its measured point and its boundaries for display, sets `check` (so valid() is false),
// and is fed to the temporal filter as a frame without a vanishing point (a wrong point must not anchor
// the tracking gate).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "wheelchair_vs/perception/boundary_detector.hpp"
#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/corridor_check.hpp"
#include "wheelchair_vs/perception/corridor_features.hpp"
#include "wheelchair_vs/perception/corridor_width_memory.hpp"
#include "wheelchair_vs/perception/floor_end_detector.hpp"
#include "wheelchair_vs/perception/line_segment_detector.hpp"
#include "wheelchair_vs/perception/line_tracker.hpp"
#include "wheelchair_vs/perception/manhattan_horizon.hpp"
#include "wheelchair_vs/perception/segment_merger.hpp"
#include "wheelchair_vs/perception/segment_refiner.hpp"
#include "wheelchair_vs/perception/vanishing_point_estimator.hpp"

namespace wvs {

struct FeatureParams {
    double camera_height = 0.8;     // h, camera above the floor, in [m]
    double corridor_width = 1.8;    // W_cor: the width check's, and a hidden boundary's when none is remembered, [m]
    double vertical_tolerance_rad = 10.0 * M_PI / 180.0;  // segments nearer the v axis are vertical
    LineSegmentDetectorParams lsd;
    SegmentMergerParams merger;
    SegmentRefinerParams refiner;   // sub-pixel re-fit of the merged segments (segment_refiner.hpp)
    VanishingPointParams vp;
    BoundaryParams boundary;
    FloorEndParams floor_end;
    CorridorCheckParams check;      // integrity checks (corridor_check.hpp)
    LineTrackerParams tracking;     // line tracking between full detections (line_tracker.hpp)
    CorridorWidthMemoryParams width_memory;  // the measured width a hidden boundary is inferred from
    // Frames wider than this are resized to it (INTER_AREA, aspect kept) before anything else, and perceived
    // through the camera resized alike (CameraModel::resized): the thresholds in pixels (segment lengths,
    // merge gaps, boundary feet, tracking strips) were tuned on 640-pixel-wide frames, and LSD's cost grows
    // with the pixels. In [px]; 0: every frame at its own size. Used by the Pipeline.
    int working_width = 640;

    void validate() const;  // throws wvs::Error naming the first bad field
};

// Per-stage wall-clock times, in [ms], in pipeline order.
using StageTimings = std::vector<std::pair<std::string, double>>;

// What the overlay and the tests look at besides the features.
struct FeatureDetails {
    std::vector<LineSegment> segments;      // merged, rectified [px]
    std::vector<LineSegment> vertical;
    std::vector<LineSegment> non_vertical;
    std::vector<bool> vp_inlier;            // per non_vertical segment
    VanishingPointMeasurement measurement;  // before the temporal filter
    Boundaries boundaries;                  // rectified [px]
    ManhattanHorizon horizon;               // the scene's horizontal directions (integrity check)
    int raw_segments = 0;                   // before merging
};

class FeatureExtractor {
public:
    FeatureExtractor(const CameraModel& camera, const FeatureParams& params = {});

    // Features of an 8-bit gray rectified image of the camera's size, or already at the processing size
    // (processing_size(): rectified and downscaled in one remap). Pixel outputs (vp_u, boundaries) are in
    // full-size rectified pixels here; the Pipeline maps them to input pixels. Appends stage times.
    // fine (optional): the same rectified frame at full size, 8-bit gray, on which the detected segments are
    // re-fitted (segment_refiner.hpp); without it they are re-fitted on `gray`.
    // t: the frame's time in [s], for the width memory (corridor_width_memory.hpp); NaN (no time): a hidden
    // boundary is inferred from the configured W_cor.
    CorridorFeatures extract(const cv::Mat& gray, StageTimings* timings = nullptr, FeatureDetails* details = nullptr,
                             const cv::Mat* fine = nullptr, double t = CorridorFeatures::nan);

    void reset() {
        vp_.reset();
        tracker_.reset();
        last_boundaries_ = Boundaries{};
        width_memory_.reset();
    }
    // W_cor of the width check and of a missing boundary when no width is remembered, in [m] (> 0, finite).
    void set_corridor_width(double width_m);
    // Size of the image LSD runs on: the camera's times lsd.processing_scale, rounded like cv::resize.
    cv::Size processing_size() const;
    const FeatureParams& params() const { return params_; }
    const CameraModel& camera() const { return camera_; }
    // Whether the last extract() tracked (strips, stage "track") rather than detected (stage "lsd"), and why
    // it did not track when it did not.
    bool last_tracked() const { return tracked_; }
    TrackLoss last_track_loss() const { return tracker_.loss(); }
    const LineTracker& tracker() const { return tracker_; }
    const CorridorWidthMemory& width_memory() const { return width_memory_; }

private:
    CameraModel camera_;
    FeatureParams params_;
    LineSegmentDetector lsd_;
    VanishingPointEstimator vp_;
    LineTracker tracker_;
    CorridorWidthMemory width_memory_;
    bool tracked_ = false;
    CorridorFeatures held_;  // the last valid full detection: integrity figures and confidence for tracked frames
    Boundaries last_boundaries_;  // the last valid frame's, for the boundary hysteresis (BoundaryParams::hold_gain)
    std::vector<LineSegment> horizon_input_;  // non-vertical segments before the re-fit (the horizon vote's input)
};

}  // namespace wvs

// One camera frame: rectify -> features (§4) [perceive]; step adds AssistanceController::step (§5).
// On the chair (and in the simulator) only perceive() runs: the SafetySupervisor is the only caller of the
// law there. step() is the paper's unbounded law, for offline use only (detect, replay without --safety).
// Rectification and the processing-scale downscaling are one remap (Rectifier::rectify_downscaled).
// A frame wider than FeatureParams::working_width is first resized to it (INTER_AREA) and perceived through
// the camera resized alike (working_camera()); pixel outputs are mapped back to the input image.
// Safety rule: when the features are not valid (no vanishing point, no boundary at all, or a failed
// integrity check: not a corridor ahead, a width other than W_cor) the pipeline
// does NOT call the controller and commands no motion: u = ω = 0, force = 0, h = 0, with `status` saying why.
#pragma once
#include <string>

#include <opencv2/core.hpp>

#include "wheelchair_vs/control/assistance_controller.hpp"
#include "wheelchair_vs/control/control_params.hpp"
#include "wheelchair_vs/perception/feature_extractor.hpp"
#include "wheelchair_vs/perception/overlay.hpp"
#include "wheelchair_vs/perception/rectifier.hpp"

namespace wvs {

enum class PipelineStatus {
    Ok,                 // features valid, command from the controller
    NoVanishingPoint,   // no vanishing point this frame: stopped
    NoBoundary,         // vanishing point but no wall/floor boundary: stopped
    NotACorridor,       // the vanishing point is not a corridor's forward direction in view (corridor_check.hpp)
    InconsistentWidth,  // the boundaries disagree with the camera height and the corridor width: stopped
};
const char* to_string(PipelineStatus s);

struct PipelineResult {
    CorridorFeatures features;   // pixel fields in input-image pixels
    ControlOutput control;       // zero when status != Ok
    PipelineStatus status = PipelineStatus::NoVanishingPoint;
    std::string message;         // why, in words
    double t = 0.0;              // timestamp of the frame, in [s]
    StageTimings timings_ms;     // stage -> [ms], plus "total"
    bool tracked = false;        // features tracked from the last frame (stage "track"), not fully detected
    std::string track_loss;      // why it was not tracked ("none" when it was; line_tracker.hpp)
};

class Pipeline {
public:
    // Throws wvs::Error from the camera, the control parameters or the feature parameters. The feature
    // parameters take h and W_cor from the control parameters.
    Pipeline(const CameraModel& camera, const ControlParams& control, const FeatureParams& features = {});

    // image: CV_8UC1 gray or CV_8UC3 BGR of the camera's size. t in [s] (finite; going back in time
    // resets the temporal filter), u_op in [m/s], omega_op in [rad/s] (finite).
    PipelineResult step(const cv::Mat& image, double t, double u_op, double omega_op,
                        FeatureDetails* details = nullptr);
    // Features only: the same result with `control` zero and the status of the features. t in [s] (finite).
    PipelineResult perceive(const cv::Mat& image, double t, FeatureDetails* details = nullptr);

    // The overlay of a result on (a BGR copy of) its image.
    cv::Mat overlay(const cv::Mat& image, const PipelineResult& result, const OverlayExtras& extras = {}) const;

    void reset();
    // The configured W_cor (§6.1): the width check's, and the θ_m intervals' and a hidden boundary's until the
    // frames measured one (ControlParams.measured_width, measured_corridor_width.hpp). In [m].
    void set_corridor_width(double width_m);
    const CameraModel& camera() const { return input_camera_; }
    // The camera the features are computed through: camera() resized to working_width, or camera() itself.
    const CameraModel& working_camera() const { return rectifier_.camera(); }
    const AssistanceController& controller() const { return controller_; }
    const FeatureParams& feature_params() const { return extractor_.params(); }

private:
    CameraModel input_camera_;
    bool resized_ = false;        // frames are resized to the working camera's size (working_width)
    double sx_ = 1.0, sy_ = 1.0;  // working / input size (1: frames perceived at their own size)
    Rectifier rectifier_;
    FeatureExtractor extractor_;
    AssistanceController controller_;
    bool downscaled_ = false;  // rectification writes the processing-scale image directly
    bool has_last_t_ = false;
    double last_t_ = 0.0;
    cv::Mat gray_, work_, rectified_;  // reused buffers
};

}  // namespace wvs

#include "wheelchair_vs/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "wheelchair_vs/control/measured_corridor_width.hpp"
#include "wheelchair_vs/control/theta_intervals.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/overlay.hpp"

namespace wvs {

const char* to_string(PipelineStatus s) {
    switch (s) {
        case PipelineStatus::Ok: return "ok";
        case PipelineStatus::NoVanishingPoint: return "no_vanishing_point";
        case PipelineStatus::NoBoundary: return "no_boundary";
        case PipelineStatus::NotACorridor: return "not_a_corridor";
        case PipelineStatus::InconsistentWidth: return "inconsistent_width";
    }
    return "unknown";
}

namespace {

FeatureParams with_control(FeatureParams f, const ControlParams& c) {
    f.camera_height = c.mount.h;
    f.corridor_width = c.corridor_width;
    // One switch for both uses of the measured width: a hidden boundary inferred from one width and θ_m limits
    // computed from another would put the activation (W_inferred - W_law) / 2 off on the visible side
    // (measured_corridor_width.hpp), so without the law's measured width the perception infers from W_cor too.
    if (!c.measured_width) f.width_memory.window_s = 0.0;
    return f;
}

using Clock = std::chrono::steady_clock;

// FeatureParams::working_width: the camera as seen through a frame resized to that width (aspect kept).
CameraModel working_camera_of(const CameraModel& camera, const FeatureParams& f) {
    camera.validate();
    f.validate();
    if (f.working_width == 0 || camera.width <= f.working_width) return camera;
    const int h = std::max(1, static_cast<int>(std::lround(static_cast<double>(camera.height) * f.working_width /
                                                           camera.width)));
    return camera.resized(f.working_width, h);
}

// Pixel fields of the features from one image's pixels to another's, sizes in ratio (sx, sy) = to / from
// (cv::resize's pixel centres).
void rescale_pixels(CorridorFeatures& f, double sx, double sy) {
    auto u = [sx](double& x) { x = (x + 0.5) * sx - 0.5; };
    auto v = [sy](double& y) { y = (y + 0.5) * sy - 0.5; };
    u(f.vp_u);
    v(f.vp_v);
    for (auto* s : {&f.left_boundary, &f.right_boundary}) {
        u((*s)[0]);
        v((*s)[1]);
        u((*s)[2]);
        v((*s)[3]);
    }
    v(f.floor_end_v);
    u(f.forward_u);
}

}  // namespace

Pipeline::Pipeline(const CameraModel& camera, const ControlParams& control, const FeatureParams& features)
    : input_camera_(camera),
      rectifier_(working_camera_of(camera, with_control(features, control))),
      extractor_(rectifier_.camera(), with_control(features, control)),
      controller_(control) {
    sx_ = static_cast<double>(rectifier_.camera().width) / camera.width;
    sy_ = static_cast<double>(rectifier_.camera().height) / camera.height;
    resized_ = rectifier_.camera().width != camera.width || rectifier_.camera().height != camera.height;
    // Speed: rectify straight to the processing scale (one remap of a quarter of the pixels at 1/2).
    const cv::Size small = extractor_.processing_size();
    downscaled_ = small != cv::Size(rectifier_.camera().width, rectifier_.camera().height);
    if (downscaled_) rectifier_.prepare_downscaled(small);
}

void Pipeline::set_corridor_width(double width_m) {
    controller_.set_corridor_width(width_m);  // validates (throws wvs::Error) before anything changes
    extractor_.set_corridor_width(width_m);
}

void Pipeline::reset() {
    extractor_.reset();
    has_last_t_ = false;
}

PipelineResult Pipeline::step(const cv::Mat& image, double t, double u_op, double omega_op, FeatureDetails* details) {
    require_finite("u_op", u_op);
    require_finite("omega_op", omega_op);
    PipelineResult r = perceive(image, t, details);
    const auto t0 = Clock::now();
    if (r.status == PipelineStatus::Ok) {
        ControlInput in;
        in.s = r.features;  // the feature vector of the measurement
        in.u_op = u_op;
        in.omega_op = omega_op;
        // The θ_m intervals at the width the last frames measured (measured_corridor_width.hpp), as the
        // SafetySupervisor does with the features it holds.
        // (The configured W_cor is the extractor's: set_corridor_width sets both.)
        apply_law_corridor_width(controller_, extractor_.params().corridor_width, r.features.recent_width_m);
        r.control = controller_.step(in);
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    r.timings_ms.insert(r.timings_ms.end() - 1, {"control", ms});
    r.timings_ms.back().second += ms;
    return r;
}

PipelineResult Pipeline::perceive(const cv::Mat& image, double t, FeatureDetails* details) {
    require_finite("t", t);
    if (image.empty()) throw Error("image is empty");
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
        throw Error("image type " + std::to_string(image.type()) +
                    " is neither 8-bit gray (CV_8UC1) nor 8-bit BGR (CV_8UC3)");
    input_camera_.require_image_size(image.cols, image.rows);
    const CameraModel& cam = rectifier_.camera();  // the working camera
    if (has_last_t_ && t < last_t_) extractor_.reset();  // a new sequence: the filter must not mix them
    has_last_t_ = true;
    last_t_ = t;

    PipelineResult r;
    r.t = t;
    const auto start = Clock::now();
    auto t0 = start;
    // Rectify the gray image only: the features need no colour.
    const cv::Mat* gray = &image;
    if (image.channels() == 3) {
        cv::cvtColor(image, gray_, cv::COLOR_BGR2GRAY);
        gray = &gray_;
    }
    if (resized_) {  // wider than working_width: perceived at the working size
        cv::resize(*gray, work_, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_AREA);
        gray = &work_;
    }
    if (downscaled_)
        rectifier_.rectify_downscaled(*gray, rectified_);
    else
        rectifier_.rectify(*gray, rectified_);
    auto t1 = Clock::now();
    r.timings_ms.emplace_back("rectify", std::chrono::duration<double, std::milli>(t1 - t0).count());

    // Without lens distortion the gray input is the full-size rectified frame: the segments found at the
    // processing scale are re-fitted on it (segment_refiner.hpp).
    const cv::Mat* fine = downscaled_ && !cam.has_distortion() ? gray : nullptr;
    CorridorFeatures f = extractor_.extract(rectified_, &r.timings_ms, details, fine, t);
    r.tracked = extractor_.last_tracked();
    r.track_loss = to_string(extractor_.last_track_loss());
    // Pixels at the I/O edge: rectified -> input image.
    if (std::isfinite(f.vp_u) && std::isfinite(f.vp_v)) {  // also a rejected point, for display
        const cv::Point2d p = rectifier_.to_input({f.vp_u, f.vp_v});
        f.vp_u = p.x;
        f.vp_v = p.y;
    }
    // A boundary runs from the vanishing point to the rectified image border; in the input image (barrel
    // distortion) that border lies inside the frame, so the ray is followed on until its input image
    // leaves the frame (or the lens model stops being monotonic).
    auto map_segment = [&](std::array<double, 4>& s) {
        const cv::Point2d a = rectifier_.to_input({s[0], s[1]});
        cv::Point2d end(s[2], s[3]);
        cv::Point2d b = rectifier_.to_input(end);
        if (!rectifier_.is_identity()) {
            const cv::Point2d d = (end - cv::Point2d(s[0], s[1])) / std::max(1e-9, cv::norm(end - cv::Point2d(s[0], s[1])));
            const cv::Point2d c(cam.cx, cam.cy);
            auto inside = [&](const cv::Point2d& p) {
                return p.x >= 0 && p.y >= 0 && p.x <= cam.width - 1 && p.y <= cam.height - 1;
            };
            for (int k = 1; k <= 400 && inside(b); ++k) {
                const cv::Point2d nb = rectifier_.to_input(end + 2.0 * k * d);
                if (cv::norm(nb - c) < cv::norm(b - c)) break;  // folding back: outside the model's range
                if (!inside(nb)) {
                    b.x = std::clamp(nb.x, 0.0, cam.width - 1.0);
                    b.y = std::clamp(nb.y, 0.0, cam.height - 1.0);
                    break;
                }
                b = nb;
            }
        }
        s = {a.x, a.y, b.x, b.y};
    };
    if (std::isfinite(f.floor_end_v)) {
        const double u_mid = 0.5 * cam.width;
        f.floor_end_v = rectifier_.to_input({u_mid, f.floor_end_v}).y;
    }
    const bool width_rejected = f.check == CorridorCheck::InconsistentWidth;
    if (f.valid_left || (width_rejected && std::isfinite(f.theta_l))) map_segment(f.left_boundary);
    if (f.valid_right || (width_rejected && std::isfinite(f.theta_r))) map_segment(f.right_boundary);
    if (resized_) rescale_pixels(f, 1.0 / sx_, 1.0 / sy_);  // working -> input image
    r.features = f;

    if (f.check == CorridorCheck::NotACorridor) {
        r.status = PipelineStatus::NotACorridor;
        r.message = f.check_reason + ": features not valid";
    } else if (!f.valid_vp) {
        r.status = PipelineStatus::NoVanishingPoint;
        r.message = "no vanishing point in this frame: features not valid";
    } else if (f.check == CorridorCheck::InconsistentWidth) {
        r.status = PipelineStatus::InconsistentWidth;
        r.message = f.check_reason + ": features not valid";
    } else if (!f.valid_left && !f.valid_right) {
        r.status = PipelineStatus::NoBoundary;
        r.message = "no wall/floor boundary in this frame: features not valid";
    } else {
        r.status = PipelineStatus::Ok;
        r.message = "ok";
        if (f.theta_m_from_width) {
            char w[32];
            std::snprintf(w, sizeof w, "%.2f m", f.inferred_width_m);
            r.message += f.inferred_width_measured
                             ? std::string(" (one boundary; theta_m from the corridor width the last frames measured, ") + w + ")"
                             : std::string(" (one boundary; theta_m from the configured corridor width, ") + w + ")";
        }
    }
    const auto end = Clock::now();
    r.timings_ms.emplace_back("total", std::chrono::duration<double, std::milli>(end - start).count());
    return r;
}

cv::Mat Pipeline::overlay(const cv::Mat& image, const PipelineResult& result, const OverlayExtras& extras) const {
    OverlayInput in;
    in.features = result.features;
    in.h_xf = std::isfinite(extras.h_xf) ? extras.h_xf : result.control.h[0];
    in.h_theta = std::isfinite(extras.h_theta) ? extras.h_theta : result.control.h[1];
    in.lines = extras.lines;
    in.truth = extras.truth;
    in.xf_interval = controller_.xf_interval();
    in.theta_interval = controller_.theta_interval();
    if (std::isfinite(extras.corridor_width_m) && extras.corridor_width_m > 0) {
        // The limits the supervisor's law used: at its (measured or configured) width.
        const ControlParams& c = controller_.params();
        try {
            in.theta_interval = theta_intervals(extras.corridor_width_m, c.mount.h, c.margin_l, c.margin_r, c.margin_act);
        } catch (const Error&) {
            // a width the chair does not fit: the pipeline's own limits stay drawn
        }
    }
    if (result.status != PipelineStatus::Ok) in.status = result.message;
    if (!resized_) return overlay_copy(image, in, rectifier_);
    // A frame perceived at the working size: drawn there, then shown at the input's size.
    input_camera_.require_image_size(image.cols, image.rows, "overlay: ");
    cv::Mat small, drawn;
    const CameraModel& w = rectifier_.camera();
    cv::resize(image, small, cv::Size(w.width, w.height), 0, 0, cv::INTER_AREA);
    rescale_pixels(in.features, sx_, sy_);
    if (in.truth) rescale_pixels(*in.truth, sx_, sy_);
    cv::resize(overlay_copy(small, in, rectifier_), drawn, image.size(), 0, 0, cv::INTER_LINEAR);
    return drawn;
}

}  // namespace wvs

// Perception bindings: Camera, PerceptionParams, CorridorFeatures, PipelineResult, Pipeline, LineSegmentDetector.
// Images: numpy uint8 HxW (gray) or HxWx3 (BGR), C-contiguous, wrapped in a cv::Mat without a copy; the GIL
// is released while C++ works on them.
#include <cmath>
#include <cstring>
#include <sstream>
#include <memory>
#include <limits>
#include <mutex>
#include <vector>
#include <string>

#include <opencv2/core.hpp>

#include "bindings.hpp"
#include "pipeline_handle.hpp"
#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/corridor_features.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/line_segment_detector.hpp"
#include "wheelchair_vs/pipeline.hpp"

using namespace wvs;

namespace {

py::object opt_float(double v) { return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none()); }

py::object segment_or_none(bool valid, const std::array<double, 4>& s) {
    if (!valid) return py::none();
    py::list p1, p2, out;
    p1.append(s[0]);
    p1.append(s[1]);
    p2.append(s[2]);
    p2.append(s[3]);
    out.append(p1);
    out.append(p2);
    return std::move(out);
}

py::object vp_or_none(const CorridorFeatures& f) {
    if (!f.valid_vp) return py::none();
    return py::make_tuple(f.vp_u, f.vp_v);
}

// CorridorFeatures.<name>: a read-only float that is None in Python where the C++ field is NaN (not measured).
void or_none(py::class_<CorridorFeatures, Features>& c, const char* name, double CorridorFeatures::*field,
             const char* doc) {
    c.def_property_readonly(name, [field](const CorridorFeatures& f) { return opt_float(f.*field); }, doc);
}

// FeatureParams.<name>: the plain field `field` of its nested struct `sub`, read and written in place.
template <class Sub, class T>
void nested(py::class_<FeatureParams>& c, const char* name, Sub FeatureParams::*sub, T Sub::*field, const char* doc) {
    c.def_property(
        name, [sub, field](const FeatureParams& p) { return p.*sub.*field; },
        [sub, field](FeatureParams& p, T v) { (p.*sub).*field = v; }, doc);
}

}  // namespace

void bind_perception(py::module_& m) {
    py::class_<CameraModel>(m, "Camera",
                            "Calibrated camera: a pinhole with OpenCV's distortion, 5 coefficients (k1, k2, p1, p2, k3) "
                            "or 8 (k4, k5, k6 too: the rational model), or OpenCV's fisheye model (fisheye=True: "
                            "k1-k4 on the angle, ROS equidistant).")
        .def(py::init([](int width, int height, double fx, double fy, double cx, double cy,
                         const std::vector<double>& dist, bool fisheye) {
                 CameraModel c;
                 c.width = width;
                 c.height = height;
                 c.fx = fx;
                 c.fy = fy;
                 c.cx = cx;
                 c.cy = cy;
                 if (dist.size() > c.dist.size())
                     throw Error("camera dist has " + std::to_string(dist.size()) +
                                 " coefficients, at most 8 (k1, k2, p1, p2, k3, k4, k5, k6)");
                 for (size_t i = 0; i < dist.size(); ++i) c.dist[i] = dist[i];
                 c.fisheye = fisheye;
                 c.validate();
                 return c;
             }),
             py::arg("width"), py::arg("height"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
             py::arg("dist") = std::vector<double>{}, py::arg("fisheye") = false)
        .def_readonly("width", &CameraModel::width, "in [px]")
        .def_readonly("height", &CameraModel::height, "in [px]")
        .def_readonly("fx", &CameraModel::fx, "in [px]")
        .def_readonly("fy", &CameraModel::fy, "in [px]")
        .def_readonly("cx", &CameraModel::cx, "in [px]")
        .def_readonly("cy", &CameraModel::cy, "in [px]")
        .def_property_readonly(
            "dist",
            [](const CameraModel& c) {
                return std::vector<double>(c.dist.begin(), c.dist.begin() + c.distortion_count());
            },
            "k1, k2, p1, p2, k3 (and k4, k5, k6 for the rational model)")
        .def_property_readonly(
            "distortion_model",
            [](const CameraModel& c) {
                return c.fisheye ? "equidistant" : (c.is_rational() ? "rational_polynomial" : "plumb_bob");
            },
            "the ROS name of the distortion model: plumb_bob (5 coefficients), rational_polynomial (8) or "
            "equidistant (OpenCV's fisheye, 4)")
        .def_readonly("fisheye", &CameraModel::fisheye, "OpenCV's fisheye (equidistant) model")
        .def_property_readonly("horizontal_fov", &CameraModel::horizontal_fov, "in [rad]")
        .def_property_readonly("has_distortion", &CameraModel::has_distortion)
        .def("resized", &CameraModel::resized, py::arg("width"), py::arg("height"),
             "the same camera seen through the image resized to width x height (cv::resize's pixel centres; "
             "the distortion unchanged)")
        .def_static("from_fov", &CameraModel::from_fov, py::arg("width"), py::arg("height"), py::arg("hfov_rad"))
        .def("__repr__", &CameraModel::to_string);

    py::class_<FeatureParams> fp(m, "PerceptionParams", "Knobs of the feature extraction (§4); units in the names.");
    fp.def(py::init([](const py::kwargs& kw) { return from_kwargs<FeatureParams>(kw, "PerceptionParams"); }),
             "PerceptionParams(**fields): defaults overridden by the given fields, validated.")
        .def_readwrite("vertical_tolerance_rad", &FeatureParams::vertical_tolerance_rad)
        .def("validate", &FeatureParams::validate);
    // Flat names over the nested parameter structs (PerceptionParams(alpha_f=0.5)): each a read-write
    // attribute of one plain field, as def_readwrite binds one of the struct's own.
    fp.def_property(
        "line_detector", [](const FeatureParams& p) { return std::string(to_string(p.lsd.method)); },
        [](FeatureParams& p, const std::string& v) { p.lsd.method = line_detector_method(v); },
        "detector of a full detection: 'lsd' (OpenCV's LSD) or 'edlines' (ximgproc EdgeDrawing lines)");
    nested(fp, "ed_gradient_threshold", &FeatureParams::lsd, &LineSegmentDetectorParams::ed_gradient_threshold,
           "EDLines: |grad I| of an edge pixel (8-bit Prewitt)");
    nested(fp, "ed_anchor_threshold", &FeatureParams::lsd, &LineSegmentDetectorParams::ed_anchor_threshold,
           "EDLines: anchor's |grad I| above its neighbours'");
    nested(fp, "ed_fit_error_px", &FeatureParams::lsd, &LineSegmentDetectorParams::ed_fit_error_px,
           "EDLines: largest RMS line-fit error, in [px] at the processing scale");
    nested(fp, "processing_scale", &FeatureParams::lsd, &LineSegmentDetectorParams::processing_scale,
           "scale LSD runs at, in (0, 1]");
    fp.def_readwrite("working_width", &FeatureParams::working_width,
                     "frames wider are resized to this width before perception (the pixel thresholds were tuned at "
                     "640 px), in [px]; 0: every frame at its own size");
    nested(fp, "lsd_refine", &FeatureParams::lsd, &LineSegmentDetectorParams::refine,
           "");
    nested(fp, "min_length_px", &FeatureParams::lsd, &LineSegmentDetectorParams::min_length_px,
           "");
    nested(fp, "alpha_f", &FeatureParams::vp, &VanishingPointParams::alpha_f,
           "temporal filter α_f of §4.1");
    nested(fp, "inlier_rad", &FeatureParams::vp, &VanishingPointParams::inlier_rad,
           "");
    nested(fp, "horizon_sigma_rad", &FeatureParams::vp, &VanishingPointParams::horizon_sigma_rad,
           "Manhattan prior; 0 disables it");
    nested(fp, "level_camera_prior", &FeatureParams::vp, &VanishingPointParams::level_camera_prior,
           "the Manhattan prior uses a level camera's vertical (0, 1, 0) unless one is measured near it");
    nested(fp, "max_tilt_rad", &FeatureParams::vp, &VanishingPointParams::max_tilt_rad,
           "in [rad]");
    nested(fp, "gate_rad", &FeatureParams::vp, &VanishingPointParams::gate_rad,
           "");
    nested(fp, "outside_gate_weight", &FeatureParams::vp, &VanishingPointParams::outside_gate_weight,
           "");
    nested(fp, "outside_image_weight", &FeatureParams::vp, &VanishingPointParams::outside_image_weight,
           "");
    nested(fp, "min_distinct_directions", &FeatureParams::vp, &VanishingPointParams::min_distinct_directions,
           "");
    nested(fp, "min_confirmed_frames", &FeatureParams::vp, &VanishingPointParams::min_confirmed_frames,
           "");
    nested(fp, "max_held_frames", &FeatureParams::vp, &VanishingPointParams::max_held_frames,
           "");
    nested(fp, "min_confidence", &FeatureParams::vp, &VanishingPointParams::min_confidence,
           "");
    nested(fp, "tracking", &FeatureParams::tracking, &LineTrackerParams::enabled,
           "line tracking between full detections (LSD on strips along the predicted lines)");
    nested(fp, "tracking_revalidate_frames", &FeatureParams::tracking, &LineTrackerParams::revalidate_frames,
           "tracked frames in a row before a full detection re-validates");
    nested(fp, "tracking_confirm_detection", &FeatureParams::tracking, &LineTrackerParams::confirm_detection,
           "track from a full detection only when it continues a valid frame (VP within max_vp_jump_rad)");
    nested(fp, "tracking_band_px", &FeatureParams::tracking, &LineTrackerParams::band_px,
           "band half-width at the VP, in [px]");
    nested(fp, "tracking_extra_lines", &FeatureParams::tracking, &LineTrackerParams::extra_lines,
           "vanishing-point lines tracked besides the two boundaries");
    nested(fp, "tracking_vp_window_px", &FeatureParams::tracking, &LineTrackerParams::vp_window_px,
           "half-size of the window around the predicted VP, in [px] (0: none)");
    nested(fp, "tracking_strip_scale_along", &FeatureParams::tracking, &LineTrackerParams::strip_scale_along,
           "strip resolution along the tracked line, in LSD-image pixels per pixel");
    nested(fp, "tracking_strip_scale_across", &FeatureParams::tracking, &LineTrackerParams::strip_scale_across,
           "strip resolution across the tracked line, in LSD-image pixels per pixel");
    nested(fp, "tracking_velocity_gain", &FeatureParams::tracking, &LineTrackerParams::velocity_gain,
           "share of the last frame's motion the prediction extrapolates (1: constant velocity, 0: none)");
    nested(fp, "tracking_min_support_px", &FeatureParams::tracking, &LineTrackerParams::min_support_px,
           "a tracked boundary's line pieces must sum to this, in [px]");
    nested(fp, "tracking_piece_fit_px", &FeatureParams::tracking, &LineTrackerParams::piece_fit_px,
           "a boundary piece's ends lie this close to a ray through the VP, in [px]");
    nested(fp, "tracking_max_vp_jump_rad", &FeatureParams::tracking, &LineTrackerParams::max_vp_jump_rad,
           "VP farther than this from its prediction: tracking lost, in [rad]");
    nested(fp, "vp_distance_px", &FeatureParams::boundary, &BoundaryParams::vp_distance_px,
           "");
    nested(fp, "foot_distance_px", &FeatureParams::boundary, &BoundaryParams::foot_distance_px,
           "");
    nested(fp, "boundary_hold_gain", &FeatureParams::boundary, &BoundaryParams::hold_gain,
           "boundary hysteresis: a candidate near the last frame's boundary scores up to 1 + this times more "
           "(0: off; default 3, BoundaryParams::hold_gain)");
    nested(fp, "boundary_hold_sigma_rad", &FeatureParams::boundary, &BoundaryParams::hold_sigma_rad,
           "angular width of the boundary hysteresis, in [rad]");
    nested(fp, "integrity_checks", &FeatureParams::check, &CorridorCheckParams::enabled,
           "corridor integrity checks (not_a_corridor, inconsistent_width); False: every frame passes");
    nested(fp, "forward_margin", &FeatureParams::check, &CorridorCheckParams::forward_margin,
           "the scene's forward axis may project this fraction of the image width outside it");
    nested(fp, "agree_rad", &FeatureParams::check, &CorridorCheckParams::agree_rad,
           "azimuth gap allowed between the vanishing direction and the scene's forward axis, in [rad]");
    nested(fp, "max_rival_ratio", &FeatureParams::check, &CorridorCheckParams::max_rival_ratio,
           "a rival Manhattan frame with more than this share of the frame's horizon vote: not a corridor "
           "(ambiguous); 1: never");
    nested(fp, "width_tolerance", &FeatureParams::check, &CorridorCheckParams::width_tolerance,
           "implied corridor width vs W_cor, relative; 0: no width check (unknown h and W_cor)");
    nested(fp, "width_memory_s", &FeatureParams::width_memory, &CorridorWidthMemoryParams::window_s,
           "a hidden boundary is inferred from the median width the two-boundary frames of the last this many "
           "seconds measured (corridor_width_memory.hpp), in [s]; 0: always from the configured corridor width");
    nested(fp, "width_memory_min_frames", &FeatureParams::width_memory, &CorridorWidthMemoryParams::min_frames,
           "two-boundary frames within width_memory_s needed to use their width");

    // The features s (inherited from Features: x_f ... rho_m, NaN when not measured) and how they were measured.
    // Plain fields are def_readonly; a lambda only where Python gets another shape than the C++ field: None for
    // an invalid point or segment, [[u1, v1], [u2, v2]] for a segment, a string for the check enum (and
    // or_none below: None for a NaN).
    py::class_<CorridorFeatures, Features> cf(m, "CorridorFeatures",
                                              "The visual features of one frame (§4) as measured; pixels of the "
                                              "input image.");
    cf.def_readonly("vp_u", &CorridorFeatures::vp_u, "vanishing point column, input pixels [px] (NaN: none)")
        .def_readonly("vp_v", &CorridorFeatures::vp_v, "vanishing point row, input pixels [px] (NaN: none)")
        .def_property_readonly("vp_px", &vp_or_none, "(u, v) in input pixels, or None")
        .def_property_readonly(
            "measured_vp_px",
            [](const CorridorFeatures& f) -> py::object {
                if (!std::isfinite(f.vp_u) || !std::isfinite(f.vp_v)) return py::none();
                return py::make_tuple(f.vp_u, f.vp_v);
            },
            "(u, v) in input pixels of the measured point, also when the integrity check rejected it, or None")
        .def_property_readonly(
            "left_boundary", [](const CorridorFeatures& f) { return segment_or_none(f.valid_left, f.left_boundary); },
            "[[u1, v1], [u2, v2]] in input pixels (vanishing point -> image border), or None")
        .def_property_readonly(
            "right_boundary",
            [](const CorridorFeatures& f) { return segment_or_none(f.valid_right, f.right_boundary); })
        .def_readonly("valid_vp", &CorridorFeatures::valid_vp)
        .def_readonly("valid_left", &CorridorFeatures::valid_left)
        .def_readonly("valid_right", &CorridorFeatures::valid_right)
        .def_property_readonly("valid", &CorridorFeatures::valid, "x_f and θ_m both usable")
        .def_readonly("confidence", &CorridorFeatures::confidence, "in [0, 1], calibrated: higher = lower error; 0 when not valid")
        .def_readonly("vp_lines", &CorridorFeatures::vp_lines, "non-vertical segments that voted")
        .def_readonly("vp_inliers", &CorridorFeatures::vp_inliers, "of which through the vanishing point")
        .def_readonly("vp_directions", &CorridorFeatures::vp_directions, "distinct lines among the inliers")
        .def_readonly("theta_m_from_width", &CorridorFeatures::theta_m_from_width,
                      "one boundary only: θ_m used the corridor width inferred_width_m")
        .def_readonly("inferred_width_measured", &CorridorFeatures::inferred_width_measured,
                      "that W is the one the last frames measured (the width memory), not the configured W_cor")
        .def_readonly("inlier_share", &CorridorFeatures::inlier_share,
                      "inlier length / non-vertical length of the vanishing-point vote, in [0, 1]")
        .def_property_readonly(
            "check", [](const CorridorFeatures& f) { return std::string(to_string(f.check)); },
            "integrity: 'passed', 'not_a_corridor' or 'inconsistent_width'")
        .def_readonly("check_reason", &CorridorFeatures::check_reason, "why the check failed, in words")
        .def_readonly("second_vote", &CorridorFeatures::second_vote,
                      "the vanishing point came from the vote gated around the scene's forward axis")
        .def("__repr__", [](const CorridorFeatures& f) {
            std::ostringstream os;
            os << "CorridorFeatures(valid=" << (f.valid() ? "True" : "False") << ", x_f=" << f.x_f << ", y_f=" << f.y_f
               << ", theta_m=" << f.theta_m << ", rho_m=" << f.rho_m << ", left=" << f.valid_left
               << ", right=" << f.valid_right << ", confidence=" << f.confidence << ")";
            return os.str();
        });
    // Optional values: None in Python where the C++ field is NaN (not measured).
    or_none(cf, "inferred_width_m", &CorridorFeatures::inferred_width_m,
            "the width W a hidden boundary was inferred from, in [m]; None with both boundaries (or none)");
    or_none(cf, "recent_width_m", &CorridorFeatures::recent_width_m,
            "median width of the valid two-boundary frames of the last width_memory_s, this one included, in [m] "
            "(the law's W_cor with ControlParams.measured_width); None: too few");
    or_none(cf, "width_m", &CorridorFeatures::width_m,
            "corridor width h |tan θ_l - tan θ_r| [m] (both boundaries), or None");
    or_none(cf, "floor_end_v", &CorridorFeatures::floor_end_v,
            "input-image row where the floor ends (far wall or obstacle) [px], or None");
    or_none(cf, "forward_support", &CorridorFeatures::forward_support,
            "share of the whole-horizon vote on the scene's forward axis, or None");
    or_none(cf, "lateral_support", &CorridorFeatures::lateral_support,
            "share of the whole-horizon vote on the scene's lateral axis, or None");
    or_none(cf, "frame_rival", &CorridorFeatures::frame_rival,
            "the best other Manhattan frame's horizon vote over the frame's (1: a tie), or None");
    or_none(cf, "measured_support", &CorridorFeatures::measured_support,
            "share of the whole-horizon vote at the vanishing direction's azimuth, or None");
    or_none(cf, "forward_u", &CorridorFeatures::forward_u,
            "column where the scene's forward axis projects, rectified [px], or None (behind the camera)");
    or_none(cf, "forward_agreement_rad", &CorridorFeatures::forward_agreement_rad,
            "azimuth gap between the vanishing direction and the scene's forward axis [rad], or None");

    py::class_<PipelineResult>(m, "PipelineResult", "One frame: features, command, force, timings.")
        .def_readonly("features", &PipelineResult::features)
        .def_readonly("control", &PipelineResult::control)
        .def_property_readonly("u", [](const PipelineResult& r) { return r.control.u; }, "[m/s]")
        .def_property_readonly("omega", [](const PipelineResult& r) { return r.control.omega; }, "[rad/s]")
        .def_property_readonly("force", [](const PipelineResult& r) { return r.control.force; }, "(f_x, f_y) [N]")
        .def_property_readonly("h", [](const PipelineResult& r) { return r.control.h; }, "(h_xf, h_thetam)")
        .def_property_readonly("status", [](const PipelineResult& r) { return std::string(to_string(r.status)); },
                               "'ok', 'no_vanishing_point', 'no_boundary', 'not_a_corridor' or 'inconsistent_width' "
                               "(all but 'ok': stopped)")
        .def_readonly("message", &PipelineResult::message)
        .def_readonly("t", &PipelineResult::t, "[s]")
        .def_readonly("tracked", &PipelineResult::tracked,
                      "features tracked from the last frame (timing stage 'track'), not fully detected ('lsd')")
        .def_readonly("track_loss", &PipelineResult::track_loss,
                      "why the frame was not tracked: 'none' (tracked), 'not_ready', 'revalidate', 'vp_support', "
                      "'vp_jump', 'boundary_lost', 'boundary_jump', 'boundary_support', 'inconsistent_width'")
        .def_property_readonly(
            "timings_ms",
            [](const PipelineResult& r) {
                py::dict d;
                for (const auto& [k, v] : r.timings_ms) d[py::str(k)] = v;
                return d;
            },
            "stage -> [ms], in pipeline order, plus 'total'")
        .def("__repr__", [](const PipelineResult& r) {
            return "PipelineResult(status=" + std::string(to_string(r.status)) + ", u=" + std::to_string(r.control.u) +
                   ", omega=" + std::to_string(r.control.omega) + ")";
        });

    py::class_<PyPipeline>(m, "Pipeline", "rectify -> features (§4) -> AssistanceController (§5), one call per frame.")
        .def(py::init([](const CameraModel& cam, const ControlParams& params, const py::object& perception) {
                 FeatureParams f = perception.is_none() ? FeatureParams{} : perception.cast<FeatureParams>();
                 return std::make_unique<PyPipeline>(cam, params, f);
             }),
             py::arg("camera"), py::arg("params"), py::arg("perception") = py::none())
        .def(
            "step",
            [](PyPipeline& p, const py::object& image, double t, double u_op, double omega_op) {
                const cv::Mat view = mat_view(image, "image");  // `image` keeps the buffer alive
                py::gil_scoped_release release;
                std::lock_guard<std::mutex> lock(p.mu);
                return p.pipe.step(view, t, u_op, omega_op);
            },
            py::arg("image"), py::arg("t") = 0.0, py::arg("u_op") = 0.0, py::arg("omega_op") = 0.0,
            "One frame through the paper's law (unbounded: offline use only, never sent to a chair): image HxW "
            "uint8 or HxWx3 BGR, t [s], u_op [m/s], omega_op [rad/s].")
        .def(
            "perceive",
            [](PyPipeline& p, const py::object& image, double t) {
                const cv::Mat view = mat_view(image, "image");
                py::gil_scoped_release release;
                std::lock_guard<std::mutex> lock(p.mu);
                return p.pipe.perceive(view, t);
            },
            py::arg("image"), py::arg("t") = 0.0,
            "Features only (control zero): what the chair's loop runs; the SafetySupervisor runs the law.")
        .def("reset", [](PyPipeline& p) {
            std::lock_guard<std::mutex> lock(p.mu);
            p.pipe.reset();
        }, "Forget the temporal filter (a new sequence).")
        .def(
            "set_corridor_width",
            [](PyPipeline& p, double width_m) {
                std::lock_guard<std::mutex> lock(p.mu);
                p.pipe.set_corridor_width(width_m);
            },
            py::arg("width_m"), "W_cor [m] (e.g. features.width_m measured at start): θ_m intervals + hidden boundary.")
        .def_property_readonly("corridor_width",
                               [](const PyPipeline& p) { return p.pipe.feature_params().corridor_width; }, "[m]")
        .def_property_readonly("camera", [](const PyPipeline& p) { return p.pipe.camera(); })
        .def_property_readonly("working_camera", [](const PyPipeline& p) { return p.pipe.working_camera(); },
                               "the camera the features are computed through: camera resized to the perception's "
                               "working_width when the frames are wider, else camera")
        .def_property_readonly("theta_star", [](const PyPipeline& p) { return p.pipe.controller().theta_star(); })
        .def_property_readonly("xf_interval", [](const PyPipeline& p) { return p.pipe.controller().xf_interval(); })
        .def_property_readonly("theta_interval",
                               [](const PyPipeline& p) { return p.pipe.controller().theta_interval(); });

    py::class_<LineSegmentDetector>(m, "LineSegmentDetector", "OpenCV LSD, optionally on a downscaled image.")
        .def(py::init([](double processing_scale, bool refine, double lsd_scale, double min_length_px) {
                 LineSegmentDetectorParams p;
                 p.processing_scale = processing_scale;
                 p.refine = refine;
                 p.lsd_scale = lsd_scale;
                 p.min_length_px = min_length_px;
                 return LineSegmentDetector(p);
             }),
             py::arg("processing_scale") = 1.0, py::arg("refine") = true, py::arg("lsd_scale") = 0.8,
             py::arg("min_length_px") = 0.0)
        .def(
            "detect",
            [](const LineSegmentDetector& d, const py::object& image) {
                const cv::Mat view = mat_view(image, "image");
                if (view.channels() != 1) throw Error("image must be gray (HxW) for the line segment detector");
                // The GIL stays held: OpenCV's LSD object keeps per-call state, so one detector must not run
                // in two threads at once (the Pipeline, which has its own lock, releases it).
                const std::vector<LineSegment> segs = d.detect(view);
                py::array_t<double> out({static_cast<py::ssize_t>(segs.size()), py::ssize_t{4}});
                auto o = out.mutable_unchecked<2>();
                for (size_t i = 0; i < segs.size(); ++i) {
                    o(i, 0) = segs[i].u1;
                    o(i, 1) = segs[i].v1;
                    o(i, 2) = segs[i].u2;
                    o(i, 3) = segs[i].v2;
                }
                return out;
            },
            py::arg("image"), "Segments (N x 4: u1, v1, u2, v2) in full-resolution pixels.");

    m.def("set_num_threads", [](int n) { cv::setNumThreads(n); }, py::arg("n"),
          "OpenCV's worker threads (1: everything on the calling thread).");
}

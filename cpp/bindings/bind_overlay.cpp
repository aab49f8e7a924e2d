// Overlay bindings: Pipeline.overlay (a result drawn on its image) and Overlay (features, or the simulator's
// ground truth, drawn on an image without a pipeline: oracle runs, the ROS simulator's view of the node).
// Images: numpy uint8 HxW (gray) or HxWx3 (BGR) in; a BGR HxWx3 copy out.
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "bindings.hpp"
#include "pipeline_handle.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/corridor_features.hpp"
#include "wheelchair_vs/perception/overlay.hpp"
#include "wheelchair_vs/perception/rectifier.hpp"

using namespace wvs;

namespace {

py::array_t<uint8_t> to_numpy(const cv::Mat& bgr) {
    py::array_t<uint8_t> out({bgr.rows, bgr.cols, 3});
    for (int r = 0; r < bgr.rows; ++r)
        std::memcpy(out.mutable_data(r, 0, 0), bgr.ptr(r), static_cast<size_t>(bgr.cols) * 3);
    return out;
}

// Features to draw: None (nothing), a Features, or a dict with the same names (a log record, the simulator's
// ground truth): vp_u, vp_v, x_f, y_f, theta_m, valid_vp, valid_left, valid_right, left_boundary, right_boundary.
// Missing names stay unset (not valid, NaN).
std::optional<CorridorFeatures> features_of(const py::object& obj, const char* name) {
    if (obj.is_none()) return std::nullopt;
    if (py::isinstance<CorridorFeatures>(obj)) return obj.cast<CorridorFeatures>();
    if (!py::isinstance<py::dict>(obj))
        throw Error(std::string(name) + " must be Features, a dict or None, not " +
                    std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
    const py::dict d = py::reinterpret_borrow<py::dict>(obj);
    CorridorFeatures f;
    auto given = [&](const char* key) { return d.contains(key) && !d[key].is_none(); };
    for (auto [key, field] : {std::pair{"vp_u", &f.vp_u}, {"vp_v", &f.vp_v}, {"x_f", &f.x_f}, {"y_f", &f.y_f},
                              {"theta_m", &f.theta_m}})
        if (given(key)) *field = d[key].cast<double>();
    for (auto [key, field] : {std::pair{"valid_vp", &f.valid_vp}, {"valid_left", &f.valid_left},
                              {"valid_right", &f.valid_right}})
        if (given(key)) *field = py::bool_(d[key]);
    for (auto [key, field] : {std::pair{"left_boundary", &f.left_boundary}, {"right_boundary", &f.right_boundary}})
        if (given(key)) *field = d[key].cast<std::array<double, 4>>();
    return f;
}

// A camera's rectifier, for drawing without a pipeline.
struct PyOverlay {
    explicit PyOverlay(const CameraModel& camera) : rectifier(camera) {}
    Rectifier rectifier;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

void bind_overlay(py::module_& m) {
    auto pipeline = py::reinterpret_borrow<py::class_<PyPipeline>>(m.attr("Pipeline"));
    pipeline.def(
        "overlay",
        [](PyPipeline& p, const py::object& image, const PipelineResult& r, double h_xf, double h_theta,
           const std::vector<std::string>& lines, const py::object& truth, double corridor_width_m) {
            const cv::Mat view = mat_view(image, "image");
            const OverlayExtras extras{h_xf, h_theta, lines, features_of(truth, "truth"), corridor_width_m};
            cv::Mat bgr;
            {
                py::gil_scoped_release release;
                std::lock_guard<std::mutex> lock(p.mu);
                bgr = p.pipe.overlay(view, r, extras);
            }
            return to_numpy(bgr);
        },
        py::arg("image"), py::arg("result"), py::arg("h_xf") = kNaN, py::arg("h_theta") = kNaN,
        py::arg("lines") = std::vector<std::string>{}, py::arg("truth") = py::none(),
        py::arg("corridor_width_m") = kNaN,
        "BGR HxWx3 copy of the image with the features drawn (Figs. 10, 15, 16), the numbers and a legend; "
        "h_xf/h_theta: the weights the supervisor's law used (perceive reports none), lines: text for the panel, "
        "truth: the simulator's ground truth (Features or its dict), drawn in orange; corridor_width_m: the W_cor "
        "the supervisor's law used [m] (its θ_m limits are drawn; NaN: the pipeline's own).");

    py::class_<PyOverlay>(m, "Overlay",
                          "The pipeline's overlay for a camera, without a pipeline: features from a log record or "
                          "the simulator's ground truth (no interval limits: those are the pipeline's).")
        .def(py::init<const CameraModel&>(), py::arg("camera"))
        .def(
            "draw",
            [](const PyOverlay& o, const py::object& image, const py::object& features, const py::object& truth,
               double h_xf, double h_theta, const std::vector<std::string>& lines, const std::string& status,
               double /*corridor_width_m: no limits drawn here*/) {
                const cv::Mat view = mat_view(image, "image");
                OverlayInput in;
                in.features = features_of(features, "features").value_or(CorridorFeatures{});
                in.truth = features_of(truth, "truth");
                in.h_xf = h_xf;
                in.h_theta = h_theta;
                in.lines = lines;
                in.status = status;
                in.draw_limits = false;
                cv::Mat bgr;
                {
                    py::gil_scoped_release release;
                    bgr = overlay_copy(view, in, o.rectifier);
                }
                return to_numpy(bgr);
            },
            py::arg("image"), py::arg("features") = py::none(), py::arg("truth") = py::none(),
            py::arg("h_xf") = kNaN, py::arg("h_theta") = kNaN, py::arg("lines") = std::vector<std::string>{},
            py::arg("status") = "", py::arg("corridor_width_m") = kNaN,
            "BGR HxWx3 copy of the image with `features` (Features or a dict: a log record) and `truth` (the "
            "simulator's ground truth, orange) drawn, the panel (weights h, lines) and the legend; "
            "corridor_width_m is accepted as Pipeline.overlay's and unused (no limits are drawn here).");
}

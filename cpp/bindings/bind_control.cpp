// Thin bindings of the control law: ControlParams, ControlInput, AssistanceController, ControlOutput.
#include "bindings.hpp"
#include "wheelchair_vs/control/assistance_controller.hpp"
#include "wheelchair_vs/control/continuous_inverse.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/control/feature_jacobian.hpp"
#include "wheelchair_vs/control/measured_corridor_width.hpp"
#include "wheelchair_vs/control/theta_intervals.hpp"

using namespace wvs;

void bind_control(py::module_& m) {
    py::class_<Interval>(m, "Interval", "Tolerated [min, max] and safe [safe_min, safe_max] bounds of eq (9).")
        .def(py::init([](double a, double b, double c, double d) {
                 Interval iv{a, b, c, d};
                 iv.validate("interval");
                 return iv;
             }),
             py::arg("min"), py::arg("safe_min"), py::arg("safe_max"), py::arg("max"))
        .def_readonly("min", &Interval::min)
        .def_readonly("safe_min", &Interval::safe_min)
        .def_readonly("safe_max", &Interval::safe_max)
        .def_readonly("max", &Interval::max)
        .def("weight", &Interval::weight, py::arg("x"), "Activation weight h(x) of eq (9), in [0, 1].")
        .def("__repr__", [](const Interval& i) {
            return "Interval(min=" + std::to_string(i.min) + ", safe_min=" + std::to_string(i.safe_min) +
                   ", safe_max=" + std::to_string(i.safe_max) + ", max=" + std::to_string(i.max) + ")";
        });

    py::class_<ControlParams> cp(m, "ControlParams",
                                 "Parameters of the assistance law; units in metres, radians, newtons, seconds.");
    cp.def(py::init([](const py::kwargs& kw) { return from_kwargs<ControlParams>(kw, "ControlParams"); }),
           "ControlParams(**fields): the paper's defaults overridden by the given fields, validated.")
        .def_static("paper_defaults", &ControlParams::paper_defaults, "The paper's experimental values (§6.1).")
        .def("validate", &ControlParams::validate)
        .def("set_margins_from_footprint", &ControlParams::set_margins_from_footprint, py::arg("chair_width_m"),
             py::arg("wall_clearance_m"),
             "margin_l/margin_r so the chair's side, not the camera, is wall_clearance from the wall at the limits")
        .def("__repr__", &ControlParams::to_string)
        .def_property(
            "force_sign", [](const ControlParams& p) { return std::string(to_string(p.force_sign)); },
            [](ControlParams& p, const std::string& s) { p.force_sign = force_sign_from_string(s); },
            "'paper' (eq 15) or 'correction' (signs of u_c)")
        .def_property(
            "mode", [](const ControlParams& p) { return std::string(to_string(p.mode)); },
            [](ControlParams& p, const std::string& s) { p.mode = control_mode_from_string(s); },
            "'assist' (eq 13), 'passive' (eq 16) or 'autonomous' (corridor following)")
        .def_property(
            "law", [](const ControlParams& p) { return std::string(to_string(p.law)); },
            [](ControlParams& p, const std::string& s) { p.law = control_law_from_string(s); },
            "'paper' (eq 9 on the measured features, constant λ) or 'reach' (activation on the predicted "
            "features too, gain growing with the activation)")
        .def("theta_interval", [](const ControlParams& p) {
            return theta_intervals(p.corridor_width, p.mount.h, p.margin_l, p.margin_r, p.margin_act);
        }, "θ_m intervals of eq (17)-(18), corrected (theta_intervals.hpp)")
        .def("xf_interval", [](const ControlParams& p) {
            return Interval{p.xf_min, p.xf_safe_min, p.xf_safe_max, p.xf_max};
        });
    // The mount is one CameraMount; h, w, l forward to it (ControlParams(h=...), params.h: the callers' names).
    cp.def_readwrite("mount", &ControlParams::mount, "the camera mount (h, w, l)");
#define WVS_MOUNT(name, doc)                                                                       \
    cp.def_property(                                                                               \
        #name, [](const ControlParams& p) { return p.mount.name; },                                \
        [](ControlParams& p, double v) { p.mount.name = v; }, doc " (mount." #name ")")
    WVS_MOUNT(h, "camera height above the floor [m]");
    WVS_MOUNT(w, "camera offset to the LEFT of the chair centre [m]");
    WVS_MOUNT(l, "camera ahead of the wheel axle [m]");
#undef WVS_MOUNT
#define WVS_FIELD(name, doc) cp.def_readwrite(#name, &ControlParams::name, doc)
    WVS_FIELD(fov, "horizontal field of view [rad]");
    WVS_FIELD(xf_min, "x_f tolerated lower limit");
    WVS_FIELD(xf_safe_min, "x_f safe lower bound");
    WVS_FIELD(xf_safe_max, "x_f safe upper bound");
    WVS_FIELD(xf_max, "x_f tolerated upper limit");
    WVS_FIELD(corridor_width, "W_cor configured [m]: the θ_m intervals' width until the camera measured one");
    WVS_FIELD(measured_width, "W_cor follows the width the camera measured over its last frames (within ±50 % of "
                              "corridor_width); False: always corridor_width");
    WVS_FIELD(margin_l, "hard camera-to-left-wall margin [m]");
    WVS_FIELD(margin_r, "hard camera-to-right-wall margin [m]");
    WVS_FIELD(margin_act, "activation band [m]");
    WVS_FIELD(lambda, "servo gain λ [1/s]");
    WVS_FIELD(alpha, "force normalization α");
    WVS_FIELD(f_max, "device maximum force [N]");
    WVS_FIELD(correction_band, "smoothing band of the correction force signs [m/s], [rad/s]");
    WVS_FIELD(u_star, "autonomous forward speed [m/s]");
    WVS_FIELD(response_time, "reach law: prediction horizon of the activation [s]");
    WVS_FIELD(gain_boost, "reach law: λ_eff = λ (1 + gain_boost max h)");
    WVS_FIELD(passive_gain_u, "passive mode (eq 16) [(m/s)/N]");
    WVS_FIELD(passive_gain_omega, "passive mode (eq 16) [(rad/s)/N]");
#undef WVS_FIELD

    py::class_<ControlOutput>(m, "ControlOutput", "One step of the control law.")
        .def_readonly("u", &ControlOutput::u, "forward velocity [m/s]")
        .def_readonly("omega", &ControlOutput::omega, "angular velocity, positive left [rad/s]")
        .def_readonly("force", &ControlOutput::force, "(f_x, f_y) [N]: f_x pushes forward, f_y to the right")
        .def_readonly("h", &ControlOutput::h, "(h_xf, h_thetam) of eq (9)")
        .def_readonly("projector", &ControlOutput::projector, "P of eq (13)")
        .def_readonly("u_c", &ControlOutput::u_c, "correction -λ J^⊕H e (u, ω)")
        .def_readonly("error", &ControlOutput::error, "e = s - s*")
        .def_readonly("jacobian", &ControlOutput::jacobian, "J_s of eq (8)")
        .def_readonly("jacobian_inverse", &ControlOutput::jacobian_inverse, "J_s^⊕H of eq (11)")
        .def("__repr__", [](const ControlOutput& o) {
            return "ControlOutput(u=" + std::to_string(o.u) + ", omega=" + std::to_string(o.omega) + ", force=(" +
                   std::to_string(o.force(0)) + ", " + std::to_string(o.force(1)) + "), h=(" +
                   std::to_string(o.h(0)) + ", " + std::to_string(o.h(1)) + "))";
        });

    py::class_<ControlInput>(m, "ControlInput", "One step's inputs of the law: the features s and the user's command.")
        .def(py::init([](const Features& s, double u_op, double omega_op, double user_force_x, double user_force_y) {
                 return ControlInput{s, u_op, omega_op, user_force_x, user_force_y};
             }),
             py::arg("s") = Features{}, py::arg("u_op") = 0.0, py::arg("omega_op") = 0.0, py::arg("user_force_x") = 0.0,
             py::arg("user_force_y") = 0.0)
        .def_readwrite("s", &ControlInput::s, "the features (x_f, y_f, theta_m, rho_m are read)")
        .def_readwrite("u_op", &ControlInput::u_op, "user's forward velocity [m/s]")
        .def_readwrite("omega_op", &ControlInput::omega_op, "user's angular velocity, positive left [rad/s]")
        .def_readwrite("user_force_x", &ControlInput::user_force_x, "hand on the device, force frame [N] (passive)")
        .def_readwrite("user_force_y", &ControlInput::user_force_y, "[N]");

    py::class_<AssistanceController>(m, "AssistanceController",
                                     "The paper's law: eq (12)-(16) and autonomous corridor following.")
        .def(py::init<const ControlParams&>(), py::arg("params"))
        .def("step", &AssistanceController::step, py::arg("input"),
             "One step of the law; raises WheelchairVsError naming a non-finite input.")
        .def_property_readonly("params", [](const AssistanceController& c) { return ControlParams(c.params()); },
                               "a copy: the controller's parameters are fixed at construction (validated)")
        .def_property_readonly("theta_star", &AssistanceController::theta_star)
        .def_property_readonly("xf_interval", &AssistanceController::xf_interval)
        .def_property_readonly("theta_interval", &AssistanceController::theta_interval)
        .def("set_corridor_width", &AssistanceController::set_corridor_width, py::arg("width_m"));

    m.def("continuous_inverse", &continuous_inverse, py::arg("J"), py::arg("h"), "J^⊕H of eq (10), any k.");
    m.def("feature_jacobian", &feature_jacobian, py::arg("s"), py::arg("mount"),
          "J_s = L_s cWr rJr (eq 7) through ViSP, of the features s (x_f, y_f, theta_m, rho_m).");
    m.def("law_corridor_width", &law_corridor_width, py::arg("params"), py::arg("measured_m"),
          "The W_cor of the law's θ_m intervals for a measured width [m] (NaN: none): the measured one within "
          "[max(0.5 corridor_width, margin_l + margin_r + 0.02), 1.5 corridor_width] with params.measured_width, "
          "else corridor_width (measured_corridor_width.hpp).");
    m.def("law_corridor_width_bounds", &law_corridor_width_bounds, py::arg("params"),
          "(lo, hi) [m] the measured width is clamped to with params.measured_width (measured_corridor_width.hpp).");
    m.def("theta_star", &theta_star, py::arg("w"), py::arg("h"), "θ_m* = atan(-w/h) (paper-notes item 4).");
}

// Thin bindings of the safety layer.
#include "bindings.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/safety_supervisor.hpp"

using namespace wvs;

void bind_safety(py::module_& m) {
    py::class_<SafetyParams> sp(m, "SafetyParams", "Limits and timeouts of the safety layer (safety_supervisor.hpp).");
    sp.def(py::init([](const py::kwargs& kw) { return from_kwargs<SafetyParams>(kw, "SafetyParams"); }))
        .def_static("for_frame_rate", &SafetyParams::for_frame_rate, py::arg("fps"))
        .def("validate", &SafetyParams::validate);
#define WVS_FIELD(name) sp.def_readwrite(#name, &SafetyParams::name)
    WVS_FIELD(frame_timeout); WVS_FIELD(joystick_timeout); WVS_FIELD(neutral_u); WVS_FIELD(neutral_omega);
    WVS_FIELD(allow_correction_at_standstill); WVS_FIELD(u_max); WVS_FIELD(u_reverse_max); WVS_FIELD(omega_max);
    WVS_FIELD(accel_max); WVS_FIELD(stop_decel); WVS_FIELD(omega_accel_max); WVS_FIELD(force_max);
    WVS_FIELD(force_rate_max); WVS_FIELD(feature_hold_time); WVS_FIELD(predict_held_features); WVS_FIELD(feature_predict_time);
    WVS_FIELD(min_confidence); WVS_FIELD(degraded_u_max);
    WVS_FIELD(cue_force); WVS_FIELD(cue_hz); WVS_FIELD(absurd_command); WVS_FIELD(max_abs_theta_m);
    WVS_FIELD(max_abs_x_f); WVS_FIELD(feature_jump); WVS_FIELD(feature_rate); WVS_FIELD(prediction_rate);
#undef WVS_FIELD

    py::class_<SafetyOutput>(m, "SafetyOutput", "One tick of the safety layer: what goes to the motors and device.")
        .def_readonly("u", &SafetyOutput::u, "[m/s]")
        .def_readonly("omega", &SafetyOutput::omega, "[rad/s]")
        .def_readonly("force", &SafetyOutput::force, "(f_x, f_y) [N]")
        .def_property_readonly("state", [](const SafetyOutput& o) { return std::string(to_string(o.state)); })
        .def_readonly("reasons", &SafetyOutput::reasons)
        .def_property_readonly("reason_names", &SafetyOutput::reasons_string)
        .def_readonly("must_stop", &SafetyOutput::must_stop)
        .def_readonly("law_ran", &SafetyOutput::law_ran)
        .def_readonly("control", &SafetyOutput::control, "the paper's law before the safety rules")
        .def_readonly("feature_age", &SafetyOutput::feature_age, "[s]");

    py::class_<SafetySupervisor>(m, "SafetySupervisor", "Wraps an AssistanceController with the safety rules.")
        .def(py::init<const AssistanceController&, const SafetyParams&>(), py::arg("controller"),
             py::arg("params") = SafetyParams{})
        .def(
            "step",
            [](SafetySupervisor& s, double t, double frame_t, double joystick_t, double u_op, double omega_op,
               bool features_valid, double confidence, double x_f, double y_f, double theta_m, double rho_m) {
                SafetyInput in;
                in.t = t; in.frame_t = frame_t; in.joystick_t = joystick_t; in.u_op = u_op; in.omega_op = omega_op;
                in.features_valid = features_valid; in.confidence = confidence;
                in.x_f = x_f; in.y_f = y_f; in.theta_m = theta_m; in.rho_m = rho_m;
                return s.step(in);
            },
            py::arg("t"), py::arg("frame_t"), py::arg("joystick_t"), py::arg("u_op"), py::arg("omega_op"),
            py::arg("features_valid") = false, py::arg("confidence") = 0.0, py::arg("x_f") = 0.0,
            py::arg("y_f") = 0.0, py::arg("theta_m") = 0.0, py::arg("rho_m") = 0.0,
            "One tick; never raises for bad values, outputs always finite and within the limits.")
        .def("reset", &SafetySupervisor::reset)
        .def_property_readonly("armed", &SafetySupervisor::armed)
        .def_property_readonly("params", &SafetySupervisor::params)
        .def_property_readonly("controller", &SafetySupervisor::controller);
}

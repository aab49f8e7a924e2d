// Thin bindings of the safety layer.
#include "bindings.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/safety/input_clock.hpp"
#include "wheelchair_vs/safety/safety_supervisor.hpp"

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
    WVS_FIELD(min_confidence); WVS_FIELD(degraded_u_max); WVS_FIELD(degraded_omega_max); WVS_FIELD(blind_crawl_time);
    WVS_FIELD(cue_force); WVS_FIELD(cue_hz); WVS_FIELD(absurd_command); WVS_FIELD(max_abs_theta_m);
    WVS_FIELD(max_abs_x_f); WVS_FIELD(feature_jump); WVS_FIELD(feature_rate); WVS_FIELD(prediction_rate);
    WVS_FIELD(feature_confirm_time); WVS_FIELD(feature_reanchor_time); WVS_FIELD(reanchor_time); WVS_FIELD(bad_clock_dt); WVS_FIELD(odom_timeout);
#undef WVS_FIELD

    // The bounds no configuration can loosen, as a dict {field: bound} (stop_decel_min is a lower bound).
    m.attr("SAFETY_CAPS") = py::dict(
        py::arg("frame_timeout") = SafetyCaps::frame_timeout, py::arg("joystick_timeout") = SafetyCaps::joystick_timeout,
        py::arg("u_max") = SafetyCaps::u_max, py::arg("u_reverse_max") = SafetyCaps::u_reverse_max,
        py::arg("omega_max") = SafetyCaps::omega_max, py::arg("accel_max") = SafetyCaps::accel_max,
        py::arg("stop_decel_min") = SafetyCaps::stop_decel_min, py::arg("omega_accel_max") = SafetyCaps::omega_accel_max,
        py::arg("force_max") = SafetyCaps::force_max, py::arg("force_rate_max") = SafetyCaps::force_rate_max,
        py::arg("degraded_u_max") = SafetyCaps::degraded_u_max,
        py::arg("degraded_omega_max") = SafetyCaps::degraded_omega_max,
        py::arg("blind_crawl_time") = SafetyCaps::blind_crawl_time, py::arg("absurd_command") = SafetyCaps::absurd_command,
        py::arg("feature_confirm_time_min") = SafetyCaps::feature_confirm_time_min);

    py::class_<InputClock>(m, "InputClock", "Freshness of one input stream on the loop's clock (input_clock.hpp).")
        .def(py::init<double, double>(), py::arg("timeout"), py::arg("reanchor_time"))
        .def(
            "update",
            [](InputClock& c, double now, double received, std::optional<double> stamp) {
                return std::string(to_string(c.update(now, received, stamp)));
            },
            py::arg("now"), py::arg("received"), py::arg("stamp") = py::none(),
            "One tick; returns the verdict: fresh, no_message, old, bad_stamp, stamp_backwards, stamp_ahead, "
            "stamp_behind.")
        .def_property_readonly("fresh", &InputClock::fresh)
        .def_property_readonly("offset", &InputClock::offset)
        .def("reset", &InputClock::reset);

    py::class_<SafetyInput> si(m, "SafetyInput",
                               "One tick's inputs of the safety layer (safety_supervisor.hpp); times on the loop's "
                               "clock [s], stamps on the sources' clocks [s].");
    si.def(py::init([](const py::kwargs& kw) { return with_kwargs<SafetyInput>(kw, "SafetyInput"); }),
           "SafetyInput(**fields): the defaults (no frame, no joystick reading, features NaN) with the given fields.");
#define WVS_FIELD(name) si.def_readwrite(#name, &SafetyInput::name)
    WVS_FIELD(t); WVS_FIELD(frame_t); WVS_FIELD(joystick_t); WVS_FIELD(frame_stamp); WVS_FIELD(joystick_stamp);
    WVS_FIELD(frame_digest); WVS_FIELD(enabled); WVS_FIELD(odom_t); WVS_FIELD(odom_u); WVS_FIELD(odom_omega);
    WVS_FIELD(u_op); WVS_FIELD(omega_op); WVS_FIELD(s); WVS_FIELD(features_valid); WVS_FIELD(confidence);
    WVS_FIELD(corridor_width_m);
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
        .def_readonly("feature_age", &SafetyOutput::feature_age, "[s]")
        .def_readonly("odom_used", &SafetyOutput::odom_used)
        .def_readonly("corridor_width_m", &SafetyOutput::corridor_width_m,
                      "W_cor of the law's θ_m intervals this tick (measured or configured) [m]")
        .def_property_readonly("frame_freshness",
                               [](const SafetyOutput& o) { return std::string(to_string(o.frame_freshness)); })
        .def_property_readonly("joystick_freshness",
                               [](const SafetyOutput& o) { return std::string(to_string(o.joystick_freshness)); });

    py::class_<SafetySupervisor>(m, "SafetySupervisor", "Wraps an AssistanceController with the safety rules.")
        .def(py::init<const AssistanceController&, const SafetyParams&>(), py::arg("controller"),
             py::arg("params") = SafetyParams{})
        .def("step", &SafetySupervisor::step, py::arg("input"),
             "One tick from a SafetyInput; never raises for bad values, outputs always finite and within the limits.")
        .def("reset", &SafetySupervisor::reset)
        .def("set_control_params", &SafetySupervisor::set_control_params, py::arg("control"),
             "Live tuning: the law's parameters replaced between ticks, the safety state and limits kept.")
        .def_property_readonly("armed", &SafetySupervisor::armed)
        .def_property_readonly("configured_corridor_width", &SafetySupervisor::configured_corridor_width,
                               "ControlParams.corridor_width as given [m] (controller.params: the one in use)")
        // Copies, not references: a Python caller must not change the running supervisor's parameters
        // behind validate() (live tuning goes through set_control_params).
        .def_property_readonly("params", [](const SafetySupervisor& s) { return SafetyParams(s.params()); })
        .def_property_readonly("controller",
                               [](const SafetySupervisor& s) { return AssistanceController(s.controller()); });
}

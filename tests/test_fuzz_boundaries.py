"""Fuzzing the Python-facing control and safety calls (issue 6): every call either returns finite,
bounded outputs or raises the library's error with a message naming the value; nothing crashes."""
import math

import numpy as np
from hypothesis import given, settings, strategies as st

from wheelchair_vs import (
    AssistanceController,
    ControlInput,
    ControlParams,
    Features,
    SafetyInput,
    SafetyParams,
    SafetySupervisor,
    WheelchairVsError,
)

anyfloat = st.floats(allow_nan=True, allow_infinity=True, width=64)
sane = st.floats(min_value=-2.0, max_value=2.0, allow_nan=False)
FIELDS = ["h", "w", "l", "fov", "xf_min", "xf_safe_min", "xf_safe_max", "xf_max", "corridor_width", "margin_l",
          "margin_r", "margin_act", "lambda", "alpha", "f_max", "u_star", "correction_band"]


@settings(max_examples=400, deadline=None)
@given(field=st.sampled_from(FIELDS), value=anyfloat)
def test_control_params_either_validate_or_name_the_field(field, value):
    try:
        p = ControlParams(**{field: value})
    except WheelchairVsError as exc:
        msg = str(exc)
        assert field in msg or "theta_m" in msg or "xf" in msg, msg
        return
    assert math.isfinite(getattr(p, field))
    AssistanceController(p)  # a validated set always builds a controller


@settings(max_examples=600, deadline=None)
@given(x_f=anyfloat, y_f=sane, theta_m=anyfloat, rho_m=sane, u_op=anyfloat, omega_op=sane)
def test_controller_step_is_finite_or_names_the_bad_input(x_f, y_f, theta_m, rho_m, u_op, omega_op):
    ctl = AssistanceController(ControlParams.paper_defaults())
    kw = dict(x_f=x_f, y_f=y_f, theta_m=theta_m, rho_m=rho_m, u_op=u_op, omega_op=omega_op)
    bad = [k for k, v in kw.items() if not math.isfinite(v)]
    try:
        out = ctl.step(ControlInput(Features(x_f=x_f, y_f=y_f, theta_m=theta_m, rho_m=rho_m), u_op=u_op,
                                    omega_op=omega_op))
    except WheelchairVsError as exc:
        assert bad or "not finite" in str(exc), str(exc)
        if bad:
            assert bad[0] in str(exc)
        return
    assert not bad
    assert np.isfinite([out.u, out.omega, *out.force]).all()
    assert np.all(np.abs(out.force) <= 0.7 * 3.3 * 2 + 1e-9)  # |J^⊕H J_s| rows stay O(1)
    assert 0.0 <= out.h[0] <= 1.0 and 0.0 <= out.h[1] <= 1.0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(anyfloat, anyfloat, anyfloat, anyfloat, st.booleans(), anyfloat, anyfloat), min_size=1,
                max_size=40))
def test_safety_supervisor_outputs_always_finite_and_within_limits(ticks):
    sp = SafetyParams()
    sup = SafetySupervisor(AssistanceController(ControlParams.paper_defaults()), sp)
    t = 0.0
    for u_op, omega_op, x_f, theta_m, valid, conf, jitter in ticks:
        t += 1 / 30
        frame_t = t if not math.isfinite(jitter) or abs(jitter) < 1 else t - abs(jitter)
        out = sup.step(SafetyInput(t=t, frame_t=frame_t, joystick_t=t, u_op=u_op, omega_op=omega_op,
                                   features_valid=valid, confidence=conf,
                                   s=Features(x_f=x_f, y_f=0.0, theta_m=theta_m, rho_m=0.0)))
        assert np.isfinite([out.u, out.omega, *out.force]).all()
        assert -sp.u_reverse_max - 1e-12 <= out.u <= sp.u_max + 1e-12
        assert abs(out.omega) <= sp.omega_max + 1e-12
        assert np.linalg.norm(out.force) <= sp.force_max + 1e-12


def test_safety_params_name_the_bad_field():
    try:
        SafetyParams(frame_timeout=float("nan"))
    except WheelchairVsError as exc:
        assert "frame_timeout = nan" in str(exc)
    else:  # pragma: no cover
        raise AssertionError("expected WheelchairVsError")
    assert math.isclose(SafetyParams.for_frame_rate(90.0).frame_timeout, 3 / 90)
    assert SafetyParams.for_frame_rate(5.0).frame_timeout == 0.3


def test_neutral_stick_through_python_stops_the_chair():
    ctl = AssistanceController(ControlParams.paper_defaults())
    sup = SafetySupervisor(ctl)
    t = ctl.theta_interval
    theta = 0.5 * (t.safe_max + t.max)
    out = None
    for k in range(60):
        tk = k / 30
        out = sup.step(SafetyInput(t=tk, frame_t=tk, joystick_t=tk, u_op=0.0, omega_op=0.0, features_valid=True,
                                   confidence=1.0,
                                   s=Features(x_f=0.0, y_f=-0.05, theta_m=theta, rho_m=-0.05 * math.sin(theta))))
    assert out.law_ran and abs(out.control.omega) > 1e-3
    assert out.u == 0.0 and out.omega == 0.0 and np.all(out.force == 0.0)
    assert "neutral_stick" in out.reason_names

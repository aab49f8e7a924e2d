"""The Python surface of the control law (issue 2): exactly the calls its checks make."""
import math
import subprocess
import sys

import numpy as np
import pytest

import wheelchair_vs
from wheelchair_vs import AssistanceController, ControlInput, ControlParams, Features, WheelchairVsError


def test_package_is_installed_not_the_source_tree():
    assert "site-packages" in wheelchair_vs.__file__, wheelchair_vs.__file__


def test_paper_defaults_are_the_papers_values():
    p = ControlParams.paper_defaults()
    assert (p.h, p.w, p.l) == (0.8, 0.32, 0.4)
    assert math.isclose(math.degrees(p.fov), 85.0)
    assert (p.xf_min, p.xf_safe_min, p.xf_safe_max, p.xf_max) == (-0.9, -0.3, 0.3, 0.9)
    assert (p.margin_l, p.margin_r, p.margin_act) == (0.15, 0.60, 0.30)
    assert getattr(p, "lambda") == 0.3
    assert (p.alpha, p.f_max) == (0.7, 3.3)


def test_step_returns_command_force_weights_and_projector():
    ctl = AssistanceController(ControlParams.paper_defaults())
    out = ctl.step(ControlInput(Features(x_f=0.1, y_f=-0.05, theta_m=-0.4, rho_m=0.2), u_op=0.5, omega_op=0.0))
    assert isinstance(out.force, np.ndarray) and out.force.shape == (2,)
    assert np.asarray(out.h).shape == (2,)
    assert np.asarray(out.projector).shape == (2, 2)
    # x_f = 0.1 and θ_m = -0.4 are inside their safe intervals: the user keeps full control.
    assert out.h[0] == 0.0 and out.h[1] == 0.0
    assert out.u == 0.5 and out.omega == 0.0
    assert np.all(out.force == 0.0)
    assert np.array_equal(out.projector, np.eye(2))


def test_activated_features_correct_the_user_and_push_the_stick():
    ctl = AssistanceController(ControlParams.paper_defaults())
    t = ctl.theta_interval
    theta = 0.5 * (t.safe_max + t.max)  # near the right wall
    s = Features(x_f=0.0, y_f=-0.05, theta_m=theta, rho_m=-0.05 * math.sin(theta))
    out = ctl.step(ControlInput(s, u_op=0.5, omega_op=0.0))
    assert 0.0 < out.h[1] < 1.0
    assert out.omega > 0.0, "turns left, away from the right wall"
    assert out.force[1] < 0.0, "pushes the stick to the left"
    assert np.all(np.abs(out.force) <= 0.7 * 3.3 + 1e-12)


@pytest.mark.parametrize("name", ["x_f", "y_f", "theta_m", "rho_m", "u_op", "omega_op"])
def test_non_finite_input_raises_value_error_naming_it(name):
    ctl = AssistanceController(ControlParams.paper_defaults())
    kw = dict(x_f=0.1, y_f=-0.05, theta_m=-0.4, rho_m=0.2, u_op=0.5, omega_op=0.0)
    kw[name] = float("nan")
    s = Features(**{k: kw[k] for k in ("x_f", "y_f", "theta_m", "rho_m")})
    with pytest.raises(ValueError, match=rf"\b{name} = nan"):
        ctl.step(ControlInput(s, u_op=kw["u_op"], omega_op=kw["omega_op"]))


def test_invalid_params_raise_value_error_naming_the_field():
    with pytest.raises(WheelchairVsError, match="alpha = 2"):
        ControlParams(alpha=2.0)
    with pytest.raises(ValueError, match="xf_safe_min"):
        ControlParams(xf_safe_min=-1.0)
    with pytest.raises(ValueError, match="the chair cannot pass: corridor_width = 0.7"):
        ControlParams(corridor_width=0.7)
    with pytest.raises(ValueError, match="unknown ControlParams field 'gain'"):
        ControlParams(gain=1.0)
    p = ControlParams.paper_defaults()
    p.h = float("inf")
    with pytest.raises(ValueError, match="h = inf"):
        AssistanceController(p)
    with pytest.raises(ValueError, match="force_sign"):
        p.force_sign = "sideways"


def test_theta_star_centres_the_chair():
    ctl = AssistanceController(ControlParams.paper_defaults())
    assert math.isclose(ctl.theta_star, math.atan(-0.32 / 0.8))
    t = ctl.theta_interval
    assert t.min < t.safe_min < ctl.theta_star < t.safe_max < t.max


def test_continuous_inverse_general_k_matches_binary_pseudo_inverse():
    rng = np.random.default_rng(0)
    J = rng.normal(size=(3, 2))
    h = np.array([1.0, 0.0, 1.0])
    H = np.diag(h)
    expected = np.linalg.pinv(H @ J) @ H
    np.testing.assert_allclose(wheelchair_vs.continuous_inverse(J, h), expected, atol=1e-12)


def test_console_script_version_and_help():
    exe = [sys.executable, "-m", "wheelchair_vs.cli"]
    v = subprocess.run(exe + ["--version"], capture_output=True, text=True, check=True)
    assert v.stdout.strip() == f"wheelchair-vs {wheelchair_vs.__version__}"
    h = subprocess.run(exe + ["--help"], capture_output=True, text=True, check=True)
    assert "usage: wheelchair-vs" in h.stdout

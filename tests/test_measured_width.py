"""The law's corridor width is the one the camera measures (control.measured_width, measured_corridor_width.hpp),
tested through the chair's own loop (loop.ChairLoop in the simulator) and the chair YAML.

A chair configured for the default 1.8 m corridor drives a 1.2 m one (the width check accepts it: |1.2 - 1.8| <=
0.5 x 1.8). With the configured width the θ_m limits lie 0.3 m beyond the margins on each side and the drifting
user hits the wall with the assistance on; with the measured one the chair reaches the goal as when the
configuration is right."""
import math

import numpy as np
import pytest

from wheelchair_vs import ControlParams, law_corridor_width, law_corridor_width_bounds
from wheelchair_vs.config import ConfigError, config_from_dict
from wheelchair_vs.sim import Scenario, run, run_metrics


def _drive(measured: bool, configured_m: float, width_m: float = 1.2, seed: int = 3):
    sc = Scenario(user="drifting", width_m=width_m, length_m=14.0, seed=seed, render_step=2,
                  control_overrides={"corridor_width": configured_m, "measured_width": measured})
    log = run(sc, "assist")
    law_w = np.array([r["law_width_m"] for r in log.chair_records], float)
    return run_metrics(log), law_w


@pytest.mark.parametrize("seed", [3, 4])
def test_a_chair_configured_for_another_corridor_width_is_kept_off_the_walls_by_the_measured_one(seed):
    wrong, wrong_w = _drive(False, 1.8, seed=seed)
    assert wrong["collision"], wrong["end"]  # the configured 1.8 m: no protection in a 1.2 m corridor
    assert np.all(wrong_w[np.isfinite(wrong_w)] == 1.8)
    measured, law_w = _drive(True, 1.8, seed=seed)
    right, _ = _drive(False, 1.2, seed=seed)
    assert not measured["collision"] and "goal" in measured["end"], measured["end"]
    assert not right["collision"]
    # as safe as the right configuration: the same clearance to within 1 cm
    assert measured["min_clearance_m"] > 0.1
    assert abs(measured["min_clearance_m"] - right["min_clearance_m"]) < 0.01
    # the law's width: the configured one until the first frames with both boundaries, then the measured one
    ran = law_w[np.isfinite(law_w)]
    assert ran[0] == pytest.approx(1.8)
    assert np.median(ran) == pytest.approx(1.2, abs=0.02)


def test_with_the_right_configuration_the_measured_width_changes_nothing_that_matters():
    on, law_w = _drive(True, 1.2, seed=4)
    off, _ = _drive(False, 1.2, seed=4)
    assert not on["collision"] and not off["collision"]
    assert abs(on["min_clearance_m"] - off["min_clearance_m"]) < 0.01
    assert abs(on["time_to_end_s"] - off["time_to_end_s"]) < 0.2
    assert np.nanmax(np.abs(law_w - 1.2)) < 0.03


def test_the_law_width_is_bounded_around_the_configured_one():
    p = ControlParams()
    p.corridor_width = 1.8
    assert law_corridor_width(p, 1.2) == pytest.approx(1.2)
    assert law_corridor_width(p, 50.0) == pytest.approx(2.7)
    assert law_corridor_width(p, 0.1) == pytest.approx(0.9)
    assert law_corridor_width(p, math.nan) == pytest.approx(1.8)
    assert law_corridor_width_bounds(p) == pytest.approx((0.9, 2.7))  # what config --check prints
    p.measured_width = False
    assert law_corridor_width(p, 1.2) == pytest.approx(1.8)


def test_the_chair_yaml_switches_it_and_names_a_bad_value():
    camera = {"source": "ros:camera/image_raw"}  # calibration from camera_info: no file needed
    assert config_from_dict({"camera": camera}).control_params().measured_width is True
    cfg = config_from_dict({"camera": camera, "control": {"measured_width": False}})
    assert cfg.control_params().measured_width is False
    with pytest.raises(ConfigError, match=r"control\.measured_width"):
        config_from_dict({"camera": camera, "control": {"measured_width": "sometimes"}})


def test_the_overlay_draws_the_limits_at_the_width_the_supervisors_law_used():
    """Pipeline.overlay with a loop record (status.overlay_extras): the θ_m limits at the record's law_width_m and
    a panel line saying which width; without it, the pipeline's own (configured) limits."""
    import cv2

    from wheelchair_vs import Camera, Pipeline
    from wheelchair_vs.config import default_control_params
    from wheelchair_vs.status import overlay_extras

    from corridor_scene import shared_data

    data = shared_data("yud-indoor")
    img = cv2.imread(str(data / "P1080062.jpg"))
    pipe = Pipeline(Camera.from_file(str(data / "ground_truth.json")), default_control_params())  # 1.8 m
    res = pipe.perceive(img, 0.0)
    assert res.features.valid
    base = {"u": 0.3, "omega": 0.0, "u_op": 0.3, "omega_op": 0.0, "f_x": 0.0, "f_y": 0.0, "h_xf": 0.0,
            "h_thetam": 0.0, "safety_state": "active", "safety_reasons": ""}
    at_12, at_18 = overlay_extras(dict(base, law_width_m=1.2)), overlay_extras(dict(base, law_width_m=1.8))
    assert "theta_m limits at W 1.20 m" in at_12["lines"]
    plain = pipe.overlay(img, res, lines=at_18["lines"], h_xf=0.0, h_theta=0.0)
    same = pipe.overlay(img, res, **at_18)
    other = pipe.overlay(img, res, lines=at_18["lines"], h_xf=0.0, h_theta=0.0,
                         corridor_width_m=at_12["corridor_width_m"])
    assert np.array_equal(plain, same)  # 1.8 m is the pipeline's own width
    assert np.abs(other.astype(int) - plain.astype(int)).sum() > 0  # the limit lines moved

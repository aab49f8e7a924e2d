"""The closed loop through the wide-angle lens models the chair reads (camera_model.hpp): a simulated camera of
OpenCV's fisheye model (ROS equidistant) and one of its rational model, rendered through that lens and given the
same calibration, as a chair with such a camera would be. The drifting user hits the wall unassisted; assisted,
the chair reaches the goal through either lens, with the perception ok on nearly every frame."""
import math
from collections import Counter

import pytest

from wheelchair_vs.sim import Scenario, run
from wheelchair_vs.sim.closed_loop import make_camera

LENSES = {
    "fisheye": dict(fisheye=True, hfov_deg=110.0, distortion=(0.02, -0.01, 0.0, 0.0)),
    "rational": dict(hfov_deg=85.0, distortion=(0.8, -0.05, 0.0004, -0.0003, 0.0, 1.1, 0.1, 0.0)),
}


def _scenario(**lens):
    return Scenario(user="drifting", width_m=1.5, length_m=12.0, seed=4, **lens)


def test_a_fisheye_scenario_camera_is_equidistant_at_its_field_of_view():
    cam = make_camera(_scenario(**LENSES["fisheye"]))
    assert cam.fisheye and cam.distortion_model == "equidistant" and list(cam.dist) == [0.02, -0.01, 0.0, 0.0]
    # equidistant: the half width spans half the field of view, f = (W / 2) / (hfov / 2)
    assert cam.fx == pytest.approx(320.0 / math.radians(55.0))
    rational = make_camera(_scenario(**LENSES["rational"]))
    assert rational.distortion_model == "rational_polynomial" and len(rational.dist) == 8
    assert rational.fx == pytest.approx(320.0 / math.tan(math.radians(42.5)))


@pytest.mark.parametrize("lens", sorted(LENSES))
def test_the_assisted_chair_reaches_the_goal_through_a_wide_angle_lens(lens):
    sc = _scenario(**LENSES[lens])
    manual = run(sc, "manual")
    assert manual.collision, manual.end_reason  # the user alone hits the wall
    log = run(sc, "assist")
    assert not log.collision and log.end_reason.startswith("goal reached"), log.end_reason
    assert log.min_clearance > 0.1, log.min_clearance
    status = Counter(log.status)
    assert status["ok"] >= 0.95 * len(log.status), status

"""The closed loop: collisions are detected, the assistance keeps a drifting chair off the wall, the haptic force
reaches the stick only in the haptic mode, runs are repeatable, and the metrics have the issue's fields."""
import math

import numpy as np
import pytest

from wheelchair_vs.sim import MODES, Scenario, aggregate, run, run_metrics
from wheelchair_vs.sim import users as users_mod


class _StraightUser(users_mod.User):
    """Holds the stick straight ahead whatever happens (no steering at all)."""
    name = "straight"

    def steer(self, obs):
        return 0.0


@pytest.fixture
def straight_user(monkeypatch):
    monkeypatch.setitem(users_mod.USER_MODELS, "straight", _StraightUser)
    return "straight"


def _drift_scenario(user, **kw):
    # Heading 0.08 rad toward the right wall and nobody steering: 0.425 m of side clearance is gone after
    # about 5.3 m, well inside the 14 m to the goal.
    return Scenario(user=user, perception="oracle", width_m=1.5, length_m=16.0, start_yaw_rad=-0.08, **kw)


def test_manual_drift_into_the_wall_is_a_collision(straight_user):
    log = run(_drift_scenario(straight_user), "manual")
    m = run_metrics(log)
    assert m["collision"] and m["min_clearance_m"] <= 0.0
    assert math.isnan(m["time_to_end_s"])
    assert "collision" in m["end"]
    # the chair stopped at the wall: it never went past it
    assert log.trajectory[-1, 2] > -0.75


@pytest.mark.parametrize("mode", ["assist", "assist_haptic"])
def test_assistance_keeps_the_drifting_chair_off_the_wall(straight_user, mode):
    m = run_metrics(run(_drift_scenario(straight_user), mode))
    assert not m["collision"]
    assert m["min_clearance_m"] > 0.0
    assert math.isfinite(m["time_to_end_s"])
    assert m["mean_correction"] > 0.0 and m["authority"] < 1.0


def test_force_reaches_the_stick_only_with_haptics(straight_user):
    assist = run(_drift_scenario(straight_user), "assist")
    haptic = run(_drift_scenario(straight_user), "assist_haptic")
    assert np.all(assist["f_x"] == 0) and np.all(assist["f_y"] == 0)
    assert np.abs(haptic["f_y"]).max() > 0
    # the force moved the stick away from where the hand held it (the user holds p_y = 0)
    assert np.abs(haptic["stick_y"]).max() > 0.01
    assert np.abs(assist["stick_y"]).max() < 1e-9


def test_manual_mode_sends_the_user_command_unchanged():
    log = run(Scenario(user="jerky", perception="oracle", length_m=8.0), "manual")
    assert np.array_equal(log["u"], log["u_op"]) and np.array_equal(log["omega"], log["omega_op"])


def test_runs_are_repeatable():
    a = run(Scenario(user="tremor", perception="oracle", length_m=6.0, seed=3), "assist_haptic")
    b = run(Scenario(user="tremor", perception="oracle", length_m=6.0, seed=3), "assist_haptic")
    assert np.array_equal(a.trajectory, b.trajectory)


def test_ground_truth_is_logged_beside_the_pipeline_features():
    log = run(Scenario(user="ideal", perception="pipeline", length_m=4.0), "assist")
    valid = log["valid"] > 0.5
    assert valid.mean() > 0.8
    assert np.nanmedian(np.abs(log["x_f"] - log["x_f_gt"])[valid]) < 0.05
    assert np.nanmedian(np.abs(log["theta_m"] - log["theta_m_gt"])[valid]) < 0.12
    assert np.isfinite(log["ms_render"]).all()


def test_metrics_and_their_aggregate_have_the_issue_fields():
    ms = [run_metrics(run(Scenario(user=u, perception="oracle", length_m=5.0), "assist")) for u in ("ideal", "jerky")]
    agg = aggregate(ms)
    for key in ("runs", "collisions", "min_clearance_m", "authority", "mean_abs_du", "mean_abs_domega",
                "mean_correction", "peak_force_n", "rms_force_n", "time_to_end_s", "xf_mae", "theta_m_mae_rad"):
        assert key in agg
    assert agg["runs"] == 2
    assert agg["min_clearance_m"] == min(m["min_clearance_m"] for m in ms)


def test_unknown_mode_is_rejected():
    with pytest.raises(ValueError, match="mode"):
        run(Scenario(perception="oracle"), "autopilot")

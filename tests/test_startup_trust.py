"""Rule 5 of the supervisor on the chair's loop (loop.ChairLoop, through the simulator): a burst of wrong
corridor readings at start-up is never driven on, and the right corridor after it takes over.

The four draws below are the ones that hit the wall in the 200-draw real-error batch before the rule
(`wheelchair-vs evaluate --runs 200 --widths 1.0,1.2,1.5,1.8 --perception-error real`, issue 14's note): each
started with wrong readings (x_f off by 0.5-1.4) that became the supervisor's anchor, after which the right
readings were refused as outliers. They run here with the oracle features plus the same error model, which
collided on the same four draws: that first fit is kept as the "stress" model (sim/perception_error_stress.yaml;
"real" is now fitted on the current pipeline, whose wrong readings are 5-7° off, not 30-58°).
"""
import numpy as np
import pytest

from wheelchair_vs import SafetyParams
from wheelchair_vs.sim.closed_loop import Scenario, run

DRAWS = [("drifting", 1.0, 82), ("essential_tremor", 1.0, 7), ("essential_tremor", 1.0, 167),
         ("low_vision", 1.5, 190)]


def _scenario(user, width, seed):
    return Scenario(user=user, width_m=width, length_m=20, seed=seed, perception="oracle",
                    perception_error="stress")


@pytest.mark.parametrize("user,width,seed", DRAWS)
@pytest.mark.parametrize("mode", ["assist", "assist_haptic"])
def test_the_draws_that_hit_the_wall_on_a_wrong_start_now_reach_the_goal(user, width, seed, mode):
    log = run(_scenario(user, width, seed), mode)
    assert not log.collision, f"{user} {width} m seed {seed} {mode}: {log.end_reason}"
    assert log.min_clearance > 0.03
    assert "goal reached" in log.end_reason


def test_until_a_corridor_is_trusted_the_chair_does_not_move_and_never_on_a_wrong_reading():
    log = run(_scenario("drifting", 1.0, 82), "assist")
    c, states = log.cols, log.safety_state
    wrong = np.abs(c["x_f"] - c["x_f_gt"]) > 0.5
    assert wrong[0], "this draw starts with a wrong burst"
    first_active = states.index("active")
    assert np.all(c["u"][:first_active] == 0.0) and np.all(c["omega"][:first_active] == 0.0)
    assert not wrong[first_active], "the corridor trusted first is the right one"
    # trusted after the right readings have agreed for feature_confirm_time
    first_right = int(np.argmax(~wrong))
    confirm = SafetyParams().feature_confirm_time
    waited = c["t"][first_active] - c["t"][first_right]
    assert confirm - 1e-6 <= waited <= confirm + 2.0 / log.scenario.fps, waited
    # the manual run of the same draw hits the wall before the assisted one moves at all
    manual = run(_scenario("drifting", 1.0, 82), "manual")
    assert manual.collision

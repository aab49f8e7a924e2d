"""The closed-loop corridor simulator (issue 4): a rendered corridor (C++ ``CorridorRenderer``), the chair,
a haptic joystick held by a simulated user, and the real perception + control in the loop.

    from wheelchair_vs.sim import Scenario, run, run_metrics
    log = run(Scenario(user="jerky", width_m=1.5), "assist_haptic")
"""
from .chair import Chair, ChairParams, integrate_unicycle
from .closed_loop import MODES, RunLog, Scenario, make_camera, make_control_params, make_world, run
from .joystick import HapticJoystick, JoystickParams
from .metrics import aggregate, format_table, run_metrics
from .users import USER_MODELS, Observation, User, make_user

__all__ = [
    "MODES", "Chair", "ChairParams", "HapticJoystick", "JoystickParams", "Observation", "RunLog", "Scenario",
    "USER_MODELS", "User", "aggregate", "format_table", "integrate_unicycle", "make_camera", "make_control_params",
    "make_user", "make_world", "run", "run_metrics",
]

"""Live tuning on the chair: a ``dynamic_reconfigure`` server in the ROS node (``rqt_reconfigure``, ``dynparam``)
for the parameters a rehabilitation team tunes, each bounded so that no value can loosen a safety cap.

    rqt_reconfigure / dynparam ──~set_parameters──▶ Server: clamps to [min, max] (logged)
                                                        │ on_reconfigure(config, level)
                                                        ▼
        law fields (alpha, lambda, margin_act, xf_*) ──▶ node.apply_control_params ──▶ ChairLoop, between ticks
        speed scaling (max_u, max_omega)             ──▶ node.apply_speed_scaling   ──▶ the device's AxisScaling
                                                        │ what is in force (a refused value: the old one)
                                                        ▼
                                         ~parameter_updates, rospy.loginfo "old -> new", diagnostics, CSV

There is no catkin here, so the description dynamic_reconfigure's code generator would write (a ``*Config.py``
with ``config_description``, ``defaults``, ``min``, ``max``, ``level``, ``type``) is built in Python from one
table, :data:`TUNABLES`, with the defaults taken from what the node runs with. The table and the change logic
are ROS-free; the ROS imports are inside :func:`start_server`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Callable, Dict, Optional

from .. import ControlParams, SAFETY_CAPS
__all__ = ["Tunable", "TUNABLES", "LAW", "SPEED", "config_type", "current_values", "law_with", "LiveTuning",
           "start_server"]

LAW = 1     # dynamic_reconfigure level bit: the control law's parameters (ControlParams)
SPEED = 2   # level bit: the joystick's full-stick speeds (the device's AxisScaling)

_CAPS = dict(SAFETY_CAPS)


@dataclass(frozen=True)
class Tunable:
    name: str           # dynamic_reconfigure name: the ControlParams field (LAW) or the ~parameter (SPEED)
    level: int          # LAW or SPEED
    minimum: float      # inclusive, in [unit]
    maximum: float      # inclusive, in [unit]; a request above it is clamped to it (and logged)
    unit: str
    description: str


# Bounds: the speeds by the supervisor's caps (SafetyCaps u_max, omega_max); the law's fields by the ranges
# config.py accepts in a chair YAML (lambda and margin_act > 0 there, so their minimum is a small positive value).
# The core checks the cross-field rules (x_f ordering, θ_m intervals) and refuses a bad combination.
TUNABLES = (
    Tunable("alpha", LAW, 0.0, 1.0, "", "Haptic force normalisation alpha of eq (14): the law asks up to "
            f"alpha f_max; the supervisor caps the force at the hand at {_CAPS['force_max']:g} N"),
    Tunable("lambda", LAW, 0.01, 5.0, "1/s", "Servo gain lambda of eq (12): how hard the correction pulls "
            "the features back into the safe interval"),
    Tunable("margin_act", LAW, 0.01, 3.0, "m", "Activation band inside the hard margins: the assistance "
            "starts this far before the tolerated limit"),
    Tunable("xf_min", LAW, -5.0, 5.0, "", "Tolerated x_f limit, left (normalised image x); "
            "xf_min < xf_safe_min < xf_safe_max < xf_max"),
    Tunable("xf_safe_min", LAW, -5.0, 5.0, "", "Safe x_f interval, left end: no assistance inside it"),
    Tunable("xf_safe_max", LAW, -5.0, 5.0, "", "Safe x_f interval, right end"),
    Tunable("xf_max", LAW, -5.0, 5.0, "", "Tolerated x_f limit, right"),
    Tunable("max_u", SPEED, 0.01, _CAPS["u_max"], "m/s", "Forward speed at full stick, at most "
            f"SafetyCaps.u_max = {_CAPS['u_max']:g} m/s"),
    Tunable("max_omega", SPEED, 0.01, _CAPS["omega_max"], "rad/s", "Turn rate at full stick, at most "
            f"SafetyCaps.omega_max = {_CAPS['omega_max']:g} rad/s"),
)
_BY_NAME = {t.name: t for t in TUNABLES}

# Every ControlParams field, to copy one (the binding does not pickle, and controller.params is a live reference).
_CONTROL_FIELDS = ("h", "w", "l", "fov", "xf_min", "xf_safe_min", "xf_safe_max", "xf_max", "corridor_width",
                   "margin_l", "margin_r", "margin_act", "lambda", "alpha", "f_max", "force_sign",
                   "correction_band", "mode", "law", "response_time", "gain_boost", "u_star", "passive_gain_u",
                   "passive_gain_omega")


def law_with(params, changes: Optional[Dict[str, float]] = None):
    """A new ControlParams: ``params`` with the fields in ``changes`` replaced (validated by the core, which
    raises WheelchairVsError naming a bad field)."""
    values = {k: getattr(params, k) for k in _CONTROL_FIELDS}
    values.update(changes or {})
    return ControlParams(**values)


def current_values(control_params, max_u: float, max_omega: float) -> Dict[str, float]:
    """The tunables' values the node runs with, by name."""
    out = {t.name: float(getattr(control_params, t.name)) for t in TUNABLES if t.level == LAW}
    out.update(max_u=float(max_u), max_omega=float(max_omega))
    return out


def config_type(defaults: Dict[str, float]) -> SimpleNamespace:
    """What ``dynamic_reconfigure.server.Server(type, callback)`` takes: the generated ``*Config`` module's
    names, built from :data:`TUNABLES` with these defaults (clamped into the bounds)."""
    params = []
    for t in TUNABLES:
        unit = f" [{t.unit}]" if t.unit else ""
        params.append({"name": t.name, "type": "double", "level": t.level, "description": t.description + unit,
                       "default": min(max(float(defaults[t.name]), t.minimum), t.maximum),
                       "min": float(t.minimum), "max": float(t.maximum), "edit_method": "",
                       "ctype": "double", "cconsttype": "const double"})
    description = {"name": "Default", "type": "", "state": True, "cstate": "true", "id": 0, "parent": 0,
                   "parameters": params, "groups": [], "class": "DEFAULT", "parentclass": "",
                   "parentname": "Default", "field": "default", "upper": "DEFAULT", "lower": "groups"}
    return SimpleNamespace(
        config_description=description,
        defaults={p["name"]: p["default"] for p in params},
        min={p["name"]: p["min"] for p in params},
        max={p["name"]: p["max"] for p in params},
        level={p["name"]: p["level"] for p in params},
        type={p["name"]: p["type"] for p in params},
        all_level=LAW | SPEED,
    )


def _fmt(name: str, value: float) -> str:
    unit = _BY_NAME[name].unit
    return f"{value:g} {unit}" if unit else f"{value:g}"


class LiveTuning:
    """The change logic, ROS-free. ``get_law()`` gives the ControlParams in force; ``set_law(params)`` puts new
    ones in force (raising WheelchairVsError/ValueError to refuse, the old ones staying); ``set_speed(max_u,
    max_omega)`` the same for the full-stick speeds. ``log(level, text)`` with level "info" or "warn"."""

    def __init__(self, get_law: Callable, set_law: Callable, set_speed: Callable, max_u: float,
                 max_omega: float, log: Callable[[str, str], None]) -> None:
        self._get_law, self._set_law, self._set_speed, self._log = get_law, set_law, set_speed, log
        self.values = current_values(get_law(), max_u, max_omega)   # in force, by name
        self.changes = 0            # values changed so far
        self.refusals = 0           # requests refused by the core (the old value kept)
        self.last = ""              # the last change or refusal, one line

    def clamp(self, changes: Dict[str, object]) -> None:
        """Log every requested value outside its bounds (dynamic_reconfigure clamps it to them next)."""
        for name, value in changes.items():
            t = _BY_NAME.get(name)
            if t is None or not isinstance(value, (int, float)) or isinstance(value, bool):
                continue
            if value > t.maximum or value < t.minimum:
                bound = t.maximum if value > t.maximum else t.minimum
                self.last = f"{name} {_fmt(name, value)} clamped to {_fmt(name, bound)}"
                self._log("warn", f"live tuning: {name} {_fmt(name, value)} requested, clamped to "
                                  f"{_fmt(name, bound)} (bounds [{t.minimum:g}, {t.maximum:g}])")

    def apply(self, requested: Dict[str, object], start: bool = False) -> Dict[str, float]:
        """Puts the requested values in force, law and speeds each as one change; returns the values in force
        (a refused request leaves the old ones). ``start``: the server's first call (values from the parameter
        server)."""
        wanted = {}
        for t in TUNABLES:
            v = requested.get(t.name, self.values[t.name])
            try:
                v = float(v)
            except (TypeError, ValueError):
                v = math.nan
            if not math.isfinite(v):
                self._refuse([t.name], wanted, f"{t.name}: must be a finite number, got {v!r}")
                continue
            wanted[t.name] = min(max(v, t.minimum), t.maximum)
        for level, apply in ((LAW, self._apply_law), (SPEED, self._apply_speed)):
            diff = [t.name for t in TUNABLES if t.level == level and t.name in wanted
                    and wanted[t.name] != self.values[t.name]]
            if not diff:
                continue
            try:
                apply({k: wanted[k] for k in diff})
            except ValueError as exc:   # WheelchairVsError is a ValueError
                self._refuse(diff, wanted, str(exc))
                continue
            old, self.values = self.values, {**self.values, **{k: wanted[k] for k in diff}}  # one swap
            for k in diff:
                self.changes += 1
                self.last = f"{k} {_fmt(k, old[k])} -> {_fmt(k, wanted[k])}"
                self._log("info", f"live tuning{' (from the parameter server, at start)' if start else ''}: "
                                  f"{self.last}")
        return dict(self.values)

    def _apply_law(self, changes: Dict[str, float]) -> None:
        self._set_law(law_with(self._get_law(), changes))

    def _apply_speed(self, changes: Dict[str, float]) -> None:
        self._set_speed(changes.get("max_u", self.values["max_u"]), changes.get("max_omega", self.values["max_omega"]))

    def _refuse(self, names, wanted, why: str) -> None:
        self.refusals += 1
        asked = ", ".join(f"{k} {_fmt(k, wanted[k])}" if k in wanted else k for k in names)
        kept = ", ".join(f"{k} {_fmt(k, self.values[k])}" for k in names)
        self.last = f"refused {asked}: {why}"
        self._log("warn", f"live tuning refused: {asked}: {why}; kept {kept}")

    def diagnostic_values(self) -> Dict[str, object]:
        out = {f"tuned_{k}": v for k, v in self.values.items()}
        out.update(tuning_changes=self.changes, tuning_refusals=self.refusals, tuning_last=self.last)
        return out


def start_server(tuning: LiveTuning, namespace: str = ""):
    """The dynamic_reconfigure server (``~parameter_descriptions``, ``~parameter_updates``, ``~set_parameters``)
    over ``tuning``. Values already on the parameter server (``~alpha`` ...) are read as numbers and applied at
    start through the same checks. Needs an initialised rospy node."""
    import rospy
    from dynamic_reconfigure.server import Server

    ns = "~" if not namespace else namespace
    for t in TUNABLES:  # a launch file's "0.5" or 1 as a double (the server's clamp compares numbers)
        key = f"{ns.rstrip('/')}/{t.name}"
        if rospy.has_param(key):
            v = rospy.get_param(key)
            try:
                f = float(v)
                if isinstance(v, bool) or not math.isfinite(f):
                    raise ValueError
            except (TypeError, ValueError):
                tuning._log("warn", f"live tuning: ~{t.name} {v!r} on the parameter server is not a number; "
                                    f"ignored, {_fmt(t.name, tuning.values[t.name])} kept")
                rospy.delete_param(key)
                continue
            tuning.clamp({t.name: f})
            rospy.set_param(key, f)

    class _Server(Server):
        def update_configuration(self, changes):
            tuning.clamp(changes)
            return super().update_configuration(changes)

    def on_reconfigure(config, level):
        values = tuning.apply(config, start=(level == ~0))
        for k, v in values.items():
            config[k] = v
        return config

    return _Server(config_type(tuning.values), on_reconfigure, namespace=namespace)

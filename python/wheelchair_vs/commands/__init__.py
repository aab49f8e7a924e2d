"""Subcommands of the wheelchair-vs command line, one module each."""
from __future__ import annotations

from pathlib import Path


def output_folder(path, option: str = "--out") -> Path:
    """``path`` as a folder the command writes into, created with its parents. An existing file there (or a
    parent that is a file) is a WheelchairVsError naming the option and the path, not an OSError traceback."""
    from .. import WheelchairVsError

    out = Path(path)
    for p in (out, *out.parents):
        if p.exists() and not p.is_dir():
            raise WheelchairVsError(f"{option} {out}: {p} is a file, expected a folder (give a folder path, or "
                                    "move the file away)")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WheelchairVsError(f"{option} {out}: cannot create the folder ({exc.strerror})") from exc
    return out


def boundary_hold_option(gain):
    """A ``--boundary-hold`` value (the full detection's boundary hysteresis, a chair YAML's camera.boundary_hold):
    None (not given) stays None; a gain outside [0, 100] (or NaN) is a WheelchairVsError naming the option and
    the value, the bounds of BoundaryParams::hold_gain."""
    import math

    from .. import WheelchairVsError

    if gain is None:
        return None
    if not (math.isfinite(gain) and 0.0 <= gain <= 100.0):
        raise WheelchairVsError(f"--boundary-hold = {gain}: expected a gain in [0, 100] (0: off)")
    return float(gain)


WIDTH_CHECK_HELP = ("the integrity check of the corridor's width against the chair's (camera height h, W_cor; "
                    "corridor_check.hpp). Default: on with --config (the chair's geometry), off without it: images of "
                    "unknown camera height and corridor width would be refused by the documented default chair's "
                    "numbers, not by what they show")


def width_check_of(args) -> tuple[bool, str]:
    """(on?, why): --width-check when given, else on with a --config (its mount and corridor are the footage's)
    and off without (the documented default chair's h and W_cor are not the footage's)."""
    given = getattr(args, "width_check", None)
    if given is not None:
        return given == "on", f"--width-check {given}"
    if getattr(args, "config", None):
        return True, "on: the --config's camera height and corridor width"
    if getattr(args, "simulate", False):
        return True, "on: the simulated chair and corridor are the default chair's"
    return False, ("off: no --config, so the images' camera height and corridor width are unknown (give the "
                   "chair's --config, or --width-check on for the default chair's)")

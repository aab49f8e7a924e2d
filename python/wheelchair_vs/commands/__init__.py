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

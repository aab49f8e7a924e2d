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

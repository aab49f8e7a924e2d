"""``wheelchair-vs plot LOG``: the paper-layout figures (Figs. 17-21) from a frame log."""
from __future__ import annotations

from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser("plot", help="draw the paper-layout figures from a frame log (CSV)",
                              description="Features with their activation (Figs. 17-18), forces (Fig. 19), "
                                          "user vs system velocities (Fig. 20), corrections (Fig. 21).")
    p.add_argument("log", metavar="LOG", help="frame log CSV (from run, replay or the ROS node)")
    p.add_argument("--out", metavar="DIR", default=None, help="output folder (default: the log's folder)")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from ..plots import plot_log

    out = Path(args.out) if args.out else Path(args.log).resolve().parent
    for path in plot_log(args.log, out):
        print(path)
    return 0

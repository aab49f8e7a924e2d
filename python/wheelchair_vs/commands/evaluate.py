"""``wheelchair-vs evaluate --runs N [--seed S] --out DIR``: Monte Carlo over user models and corridor widths.

Run i uses user model ``users[i % len(users)]``, width ``widths[(i // len(users)) % len(widths)]`` and seed
S + i, each in the three modes (manual, assist, assist_haptic) — the same user and corridor in every mode.
Writes ``metrics.json`` (the demo's format, aggregated over runs, plus every run) and ``report.md`` with the
table overall and per user model; prints the table.

With ``--ros``: the same draws with the real ROS node in the loop (ros/sil.py): a rosmaster on loopback,
per run and assisted mode ``wheelchair-vs ros --config CHAIR.yaml`` as a subprocess fed with the rendered frames
and the simulated Omni stick, its cmd_vel driving the simulated chair, paced in real time; ``metrics.json`` has
``"transport": "ros"``. With ``--ros --faults``: dropped, frozen, black, saturated or occluded frames and lying stamps on the image
topic, a silent, NaN or skewed Omni driver (``ros/sil.py`` ROS_FAULTS).

With ``--faults``: every injected fault (``sim/faults.py``) over ``--runs`` seeded runs cycling through the user
models and widths, assistance + haptics through the SafetySupervisor; writes ``faults.json``
(``{"faults": {NAME: {"runs", "collisions", "unsafe_motion_events", "max_stop_latency_s", ...}}}``) and prints
the table.
"""
from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Optional

from . import boundary_hold_option, output_folder

# The five first models (mild cases) and the five grounded in published measurements (docs/user-models.md).
DEFAULT_USERS = "ideal,drifting,tremor,jerky,inattentive,parkinson,essential_tremor,athetoid,spastic,low_vision"
DEFAULT_WIDTHS = "1.5,1.8,2.1,2.4"


def register(subparsers) -> None:
    p = subparsers.add_parser("evaluate", help="Monte Carlo of the three modes over user models and corridor widths",
                              description=__doc__)
    p.add_argument("--runs", type=int, required=True, help="number of (user, width, seed) draws")
    p.add_argument("--seed", type=int, default=1, help="first seed (default: %(default)s)")
    p.add_argument("--out", metavar="DIR", required=True, help="output folder")
    p.add_argument("--users", default=DEFAULT_USERS, help="comma-separated user models (default: %(default)s)")
    p.add_argument("--widths", default=DEFAULT_WIDTHS, help="comma-separated corridor widths [m] (default: %(default)s)")
    p.add_argument("--length", type=float, default=20.0, help="corridor length [m] (default: %(default)s)")
    p.add_argument("--oracle", action="store_true",
                   help="ground-truth features instead of the perception on rendered frames (much faster)")
    p.add_argument("--faults", action="store_true",
                   help="fault injection instead: every fault, --runs runs each (writes faults.json)")
    p.add_argument("--law", choices=("paper", "reach"), default="reach",
                   help="the assistance law: reach (default, the product's: activation on the features predicted "
                        "over the response time too) or paper (eq 9 on the measured features, constant λ)")
    p.add_argument("--render-step", type=int, choices=(1, 2), default=2,
                   help="rendered frames: 2 (default for batches) shades one ray per 2x2 pixel block and "
                        "interpolates, noise per pixel, 2.4x cheaper; 1 shades every pixel (as the demo); the "
                        "perception errors on both are in docs/simulator.md")
    p.add_argument("--perception-error", metavar="MODEL", default="none",
                   help="errors added to the perception: none (default), real (the model fitted on the real "
                        "photographs with the current pipeline, sim/perception_error.yaml, docs/perception-error.md), "
                        "stress (the first fit, on an older pipeline: wrong readings 30-58 deg off in 12.5 %% of "
                        "frames) or a YAML model's path")
    p.add_argument("--tracking", choices=("on", "off"), default=None,
                   help="line tracking between full detections in the perception (default: a chair YAML's "
                        "camera.tracking default, on; off = a full detection on every frame; docs/line-tracking.md)")
    p.add_argument("--boundary-hold", metavar="GAIN", type=float, default=None,
                   help="boundary hysteresis of the full detection, 0 = off (default: a chair YAML's "
                        "camera.boundary_hold default, 3; docs/perception-integrity.md)")
    p.add_argument("--set", metavar="FIELD=VALUE", action="append", default=[],
                   help="override a ControlParams field for every run, e.g. --set response_time=0.8 --set "
                        "gain_boost=1, or --set corridor_width=1.8 for a chair configured for 1.8 m in every corridor "
                        "(default: each draw's true width), --set measured_width=false for its theta_m limits at "
                        "that width whatever the camera measures (repeatable)")
    p.add_argument("--fault", metavar="NAMES", default=None,
                   help="with --faults: comma-separated fault names (default: all of sim/faults.py FAULTS)")
    p.add_argument("--ros", action="store_true",
                   help="software in the loop over ROS: a rosmaster on loopback and, per run, the real node "
                        "(wheelchair-vs ros) between the simulator and the chair for assist and assist_haptic "
                        "(manual in-process), paced in real time; metrics.json gets \"transport\": \"ros\" "
                        "(ros/sil.py)")
    p.add_argument("--jobs", type=int, default=None,
                   help="parallel processes over draws (default: the cores); a batch interrupted and run again "
                        "with the same --out resumes from its finished draws (DIR/draws/)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)


def _prepare(runs: int, users, out) -> Path:
    """Checks the run count and user models; creates and returns the output folder."""
    from ..sim import USER_MODELS

    if runs < 1:
        raise ValueError(f"--runs = {runs} must be >= 1")
    for u in users:
        if u not in USER_MODELS:
            raise ValueError(f"user model {u!r} must be one of {', '.join(USER_MODELS)}")
    out = output_folder(out)
    return out


def _draw(task: dict) -> dict:
    """One draw in the three modes (module level: run in worker processes by sim.batch)."""
    from .. import WheelchairVsError
    from ..sim import MODES, Scenario, make_world, run, run_metrics

    sc = Scenario(user=task["user"], width_m=task["width_m"], length_m=task["length_m"], seed=task["seed"],
                  perception=task["perception"], perception_error=task.get("perception_error", "none"),
                  render_step=task.get("render_step", 1), tracking=bool(task["tracking"]),
                  boundary_hold=float(task["boundary_hold"]),
                  control_overrides=dict(task["control_overrides"]))
    try:
        world = make_world(sc)
        metrics = {}
        for mode in MODES:
            m = run_metrics(run(sc, mode, world=world))
            m.update(user=task["user"], width_m=task["width_m"], seed=task["seed"])
            metrics[mode] = m
    except WheelchairVsError as exc:  # e.g. a corridor the chair cannot pass (theta_intervals)
        return {"skipped": str(exc), "metrics": None}
    return {"skipped": None, "metrics": metrics}


def evaluate(runs: int, seed: int, out: Path, users, widths, length: float = 20.0, oracle: bool = False,
             quiet: bool = False, law: str = "reach", overrides: dict = None, jobs: int = 1,
             perception_error: str = "none", render_step: int = 2, tracking: Optional[bool] = None,
             boundary_hold: Optional[float] = None) -> dict:
    from tqdm import tqdm

    from ..sim import MODES
    from ..sim.batch import run_batch
    from ..sim.metrics import batch_summary, effort_line, json_ready, print_batch, summarize_batch, write_batch

    out = _prepare(runs, users, out)
    boundary_hold = _default_hold() if boundary_hold is None else float(boundary_hold)
    tracking = _default_tracking() if tracking is None else bool(tracking)
    per_mode = {m: [] for m in MODES}
    skipped = []
    t0 = time.perf_counter()
    tasks = [{"user": users[i % len(users)], "width_m": widths[(i // len(users)) % len(widths)], "seed": seed + i,
              "length_m": length, "perception": "oracle" if oracle else "pipeline", "perception_error": perception_error,
              "render_step": render_step, "tracking": tracking, "boundary_hold": boundary_hold,
              "control_overrides": {"law": law, **(overrides or {})}} for i in range(runs)]
    with tqdm(total=len(tasks), unit="draw", disable=quiet, desc=f"evaluating ({jobs} jobs)") as bar:
        def progress(task, result):
            bar.set_postfix_str(f"{task['user']} {task['width_m']:.2f} m")
            bar.update(1)
        results = run_batch(_draw, tasks, jobs=jobs, cache_dir=out / "draws", progress=progress)
    for task, result in zip(tasks, results):
        if result["skipped"]:
            skipped.append({"user": task["user"], "width_m": task["width_m"], "seed": task["seed"],
                            "reason": result["skipped"]})
            continue
        for mode in MODES:
            per_mode[mode].append(result["metrics"][mode])
    wall = time.perf_counter() - t0
    modes, by_user = summarize_batch(per_mode, users)
    command = (f"wheelchair-vs evaluate --runs {runs} --seed {seed} --users {','.join(users)} "
               f"--widths {','.join(f'{w:g}' for w in widths)} --length {length:g}{' --oracle' if oracle else ''} "
               f"--law {law}" + "".join(f" --set {k}={str(v).lower() if isinstance(v, bool) else format(v, 'g')}"
                                  for k, v in (overrides or {}).items())
               + ("" if perception_error == "none" else f" --perception-error {perception_error}")
               + ("" if oracle else f" --render-step {render_step}")
               + ("" if oracle else f" --tracking {'on' if tracking else 'off'}")
               + ("" if oracle else f" --boundary-hold {boundary_hold:g}")
               + f" --jobs {jobs} --out {out}")
    doc = {"command": command, "date": time.strftime("%Y-%m-%d"), "length_m": length, "runs": runs, "seed": seed, "users": list(users), "widths_m": list(widths),
           "perception": "oracle" if oracle else "pipeline", "perception_error": perception_error, "render_step": render_step, "tracking": bool(tracking and not oracle),
           "boundary_hold": 0.0 if oracle else float(boundary_hold), "loop": "loop.ChairLoop (SafetySupervisor)",
           "transport": "in-process", "jobs": jobs, "law": law, "overrides": dict(overrides or {}), "modes": modes,
           "by_user": by_user,
           "skipped": skipped, "wall_time_s": wall}
    write_batch(out, doc, f"# wheelchair-vs evaluate: {runs} runs, seed {seed}, perception {doc['perception']}"
                          f"{'' if perception_error == 'none' else ' + error model ' + perception_error}"
                          f"{'' if oracle else f' (render step {render_step})'}"
                          f"{'' if oracle else (', tracking on' if tracking else ', tracking off')}"
                          f"{'' if oracle else f', boundary hold {boundary_hold:g}'}, "
                          f"law {law}, the chair's loop (loop.ChairLoop, SafetySupervisor)", length,
                extra_lines=[f"{effort_line(modes)}.", "", f"Reproduce: `{command}`"])
    (out / "summary.json").write_text(json.dumps(json_ready(batch_summary(doc)), indent=2, allow_nan=False))
    print_batch(doc, out, extra_lines=[effort_line(modes)])
    return doc


def _jobs(value) -> int:
    from ..sim.batch import default_jobs

    if value is None:
        return default_jobs()
    if value < 1:
        raise ValueError(f"--jobs = {value} must be >= 1")
    return value


def _overrides(items) -> dict:
    """--set FIELD=VALUE items -> {field: float, or bool for a switch (true/false)}; an unknown field or a bad
    value names itself."""
    from .. import ControlParams

    out = {}
    known = ControlParams.paper_defaults()
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not hasattr(known, key) or key.startswith("_"):
            raise ValueError(f"--set {item!r}: must be FIELD=VALUE with a ControlParams field")
        if isinstance(getattr(known, key), bool):
            flag = value.strip().lower()
            if flag not in ("true", "false"):
                raise ValueError(f"--set {item!r}: {value!r} is not true or false")
            out[key] = flag == "true"
            continue
        try:
            out[key] = float(value)
        except ValueError:
            raise ValueError(f"--set {item!r}: {value!r} is not a number") from None
    return out


def _error_model(spec: str) -> str:
    """Checks --perception-error now (a bad model is one clear error before any draw runs)."""
    from ..sim.perception_error import load_error_model

    load_error_model(spec)
    return spec


def _floats(text: str):
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"widths {text!r} must be comma-separated numbers") from None


def evaluate_faults_command(runs: int, seed: int, out: Path, users, widths, length: float, quiet: bool,
                            names=None, jobs: int = 1, tracking: Optional[bool] = None,
                            boundary_hold: Optional[float] = None) -> dict:
    from tqdm import tqdm

    from ..sim.fault_eval import evaluate_faults, format_fault_table
    from ..sim.faults import FAULTS
    from ..sim.metrics import json_ready

    out = _prepare(runs, users, out)
    boundary_hold = _default_hold() if boundary_hold is None else float(boundary_hold)
    tracking = _default_tracking() if tracking is None else bool(tracking)
    t0 = time.perf_counter()
    names = list(names or FAULTS)
    with tqdm(total=runs * len(names), unit="run", disable=quiet, desc="faults") as bar:
        def progress(name, user):
            bar.set_postfix_str(f"{name} {user}")
            bar.update(1)
        doc = evaluate_faults(runs, seed, users, widths, length=length, progress=progress, names=names, jobs=jobs,
                              cache_dir=out / "draws", tracking=tracking, boundary_hold=boundary_hold)
    doc.update(runs_per_fault=runs, seed=seed, users=list(users), widths_m=list(widths), jobs=jobs,
               wall_time_s=time.perf_counter() - t0)
    (out / "faults.json").write_text(json.dumps(json_ready(doc), indent=2, allow_nan=False))
    mode = "line tracking between full detections" if tracking else "full detection every frame"
    print(f"perception: {mode}, boundary hold "
          f"{boundary_hold:g}{' (off)' if not boundary_hold else ''}")
    print(format_fault_table(doc))
    print(f"wrote {out / 'faults.json'} in {doc['wall_time_s']:.0f} s")
    return doc


def _default_hold() -> float:
    """The chair's boundary hysteresis when none is given: a chair YAML's camera.boundary_hold default (the core's)."""
    from ..config import CameraConfig

    return float(CameraConfig.boundary_hold)


def _default_tracking() -> bool:
    """The chair's line tracking when not given: a chair YAML's camera.tracking default (the core's)."""
    from ..config import CameraConfig

    return bool(CameraConfig.tracking)


def _tracking_option(value: Optional[str]) -> Optional[bool]:
    """--tracking on/off, None when not given (the chair's default)."""
    return None if value is None else value == "on"


def _run(args) -> int:
    users = [u.strip() for u in args.users.split(",") if u.strip()]
    if args.ros:
        from ..config import ControlConfig
        from ..ros import sil as ros_sil

        if (args.law != ControlConfig.law or args.set or args.perception_error != "none"
                or (args.tracking is not None and _tracking_option(args.tracking) != _default_tracking())
                or (args.boundary_hold is not None and args.boundary_hold != _default_hold())):
            # the node reads its parameters from its chair YAML: the run would silently measure the defaults
            raise ValueError("--ros runs the real node with the chair YAML's defaults (law "
                             f"{ControlConfig.law}); --law, --set, --perception-error, --tracking and "
                             "--boundary-hold are not passed to it")

        if args.faults:
            ros_sil.evaluate_ros_faults(args.runs, args.seed, Path(args.out), users, _floats(args.widths),
                                        length=min(args.length, 12.0), quiet=args.quiet,
                                        names=[n.strip() for n in args.fault.split(",") if n.strip()] if args.fault
                                        else None)
            return 0
        ros_sil.evaluate_ros(args.runs, args.seed, Path(args.out), users, _floats(args.widths), length=args.length,
                             quiet=args.quiet, oracle=args.oracle)
        return 0
    if args.faults:
        from ..config import ControlConfig

        if args.law != ControlConfig.law or args.set or args.perception_error != "none" or args.oracle:
            # the fault batch runs the product's law on the real perception: the run would silently ignore them
            raise ValueError("--faults runs the product's law (" + ControlConfig.law + ") on the perception of "
                             "rendered frames; --law, --set, --perception-error and --oracle are not passed to "
                             "it (--tracking and --boundary-hold are)")
        evaluate_faults_command(args.runs, args.seed, Path(args.out), users, _floats(args.widths),
                                length=min(args.length, 12.0), quiet=args.quiet,
                                names=[n.strip() for n in args.fault.split(",") if n.strip()] if args.fault else None,
                                jobs=_jobs(args.jobs), tracking=_tracking_option(args.tracking),
                                boundary_hold=boundary_hold_option(args.boundary_hold))
        return 0
    evaluate(args.runs, args.seed, Path(args.out), users, _floats(args.widths), length=args.length,
             oracle=args.oracle, quiet=args.quiet, law=args.law, overrides=_overrides(args.set),
             jobs=_jobs(args.jobs), perception_error=_error_model(args.perception_error),
             render_step=args.render_step, tracking=_tracking_option(args.tracking),
             boundary_hold=boundary_hold_option(args.boundary_hold))
    return 0

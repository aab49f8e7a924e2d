"""The tuning table (issue 14): the assistance parameters that a rehabilitation team adjusts — the x_f limits,
the servo gain λ, the activation band and the force normalization α — swept over the same seeded draws, one
row per parameter set, with the row to recommend and the chair-YAML snippet that sets it.

    from wheelchair_vs.sim.tuning import tune
    doc = tune(users=["drifting"], widths=[1.0, 1.2], runs=3, out="/tmp/tune1")

Every row runs the SAME draws (user model, corridor width, seed): draw i of D is ``users[i // (W R)]``,
``widths[(i // R) % W]``, seed S + i (R runs per user and width). The assisted modes (assist, assist_haptic)
run once per row and draw; manual driving does not depend on the parameters, so it runs once per draw and its
figures are repeated in every row for reference. The x_f limits are symmetric: ``xf_max`` = x and
``xf_min`` = -x (the safe interval stays at ±0.3).

The recommendation rule is :data:`RULE` (``recommend``); the outputs are ``tuning.csv`` (every column),
``tuning.md`` (the table, the rule, the recommended row, its YAML snippet and the command that reproduces it)
and ``tuning.json`` (every run of every row). Draws are run by ``sim.batch.run_batch`` and cached in
``OUT/draws/``, so an interrupted sweep run again with the same ``--out`` resumes.
"""
from __future__ import annotations

import csv
import itertools
import json
import math
import time
from pathlib import Path
from typing import Callable, Optional

__all__ = ["PARAMS", "RULE", "default_values", "make_rows", "row_overrides", "validate", "make_draws", "run_draw",
           "summarize_row", "recommend", "format_table", "yaml_snippet", "tune", "command_line"]

ASSISTED = ("assist", "assist_haptic")

# (key in a row and in ControlParams, command-line option, column label)
PARAMS = (
    ("xf_max", "--xf-max", "xf_max"),
    ("lambda", "--lambda", "lambda"),
    ("margin_act", "--margin-act", "margin_act"),
    ("alpha", "--alpha", "alpha"),
)

DEFAULT_SWEEP = {"xf_max": (0.6, 0.75, 0.9), "lambda": (0.3, 0.6, 1.0), "margin_act": (0.2, 0.3, 0.4),
                 "alpha": (0.5, 0.7, 0.9)}

DEFAULT_CLEARANCE_M = 0.05
AUTHORITY_TIE = 0.01  # rows within this of the highest authority are tied (then the lower effort wins)

RULE = (
    "The rule: (1) eligible rows have no collision in assist nor in assist_haptic on any draw, every "
    "assisted run reaches the goal line, and no draw was skipped; (2) of these, the rows whose minimum "
    "clearance (the closest any part of the chair came to a wall, over both assisted modes and all draws) is "
    "at least {clearance:.2f} m; (3) of these, the highest authority (the mean of assist and assist_haptic: "
    "column 'rule auth.'), every row within 0.01 of the highest counting as tied; (4) of the tied rows, the "
    "lowest corrective effort (column 'rule effort': the mean over both assisted modes of |u-u_op|/u_max + "
    "|w-w_op|/w_max, u_max = {u_max:.1f} m/s and w_max = {w_max:.1f} rad/s the simulated stick's full "
    "deflection), then the lower row number. If no eligible row keeps {clearance:.2f} m, the "
    "eligible row with the largest minimum clearance is recommended instead (and the output says so); with no "
    "eligible row there is no recommendation.")


def _stick_limits() -> tuple:
    from .joystick import JoystickParams

    j = JoystickParams()
    return j.u_max, j.omega_max


def rule_text(clearance: float) -> str:
    u_max, w_max = _stick_limits()
    return RULE.format(clearance=clearance, u_max=u_max, w_max=w_max)


def default_values() -> dict:
    """The product's defaults of the swept parameters: a chair YAML without them (config.ControlConfig)."""
    from ..config import ControlConfig

    c = ControlConfig()
    return {"xf_max": float(c.xf_max), "lambda": float(c.lambda_), "margin_act": float(c.margin_act),
            "alpha": float(c.alpha)}


def make_rows(values: dict, grid: bool = False) -> list:
    """The parameter sets, one dict per row. ``values[key]`` lists the values of one parameter. ``grid``: every
    combination. Otherwise one at a time around the base, the base being the default of each parameter (or
    its only value when a single value is given): first the base row, then per parameter each other value
    with the others at the base."""
    keys = [k for k, _, _ in PARAMS]
    if grid:
        rows = [dict(zip(keys, combo)) for combo in itertools.product(*(values[k] for k in keys))]
    else:
        defaults = default_values()
        base = {k: (values[k][0] if len(values[k]) == 1 else defaults[k]) for k in keys}
        rows = [dict(base)]
        for k in keys:
            for v in values[k]:
                rows.append({**base, k: v})
    out = []
    for r in rows:
        if r not in out:
            out.append(r)
    return out


def row_overrides(row: dict, law: str) -> dict:
    """A row as ControlParams overrides (Scenario.control_overrides): symmetric x_f limits."""
    return {"xf_min": -row["xf_max"], "xf_max": row["xf_max"], "lambda": row["lambda"],
            "margin_act": row["margin_act"], "alpha": row["alpha"], "law": law}


def _check_params(width: float, overrides: dict) -> None:
    """Raises the core's error when these parameters are refused in a corridor of this width."""
    from .. import AssistanceController
    from .closed_loop import Scenario, make_control_params

    AssistanceController(make_control_params(Scenario(width_m=width, control_overrides=overrides)))


def validate(values: dict, widths, law: str, rows: list) -> None:
    """Every value and row accepted by the core for every width, or a one-line ValueError naming the option and
    value (``--alpha 2: alpha = 2 must lie in [0, 1]``)."""
    from .. import WheelchairVsError

    def one_line(exc) -> str:
        return " ".join(str(exc).split())

    for w in widths:
        if not (math.isfinite(w) and w > 0):
            raise ValueError(f"--widths {w:g}: a corridor width must be a number > 0 [m]")
    defaults = default_values()
    for w in widths:
        try:
            _check_params(w, row_overrides(defaults, law))
        except (WheelchairVsError, ValueError) as exc:
            raise ValueError(f"--widths {w:g}: {one_line(exc)}") from None
    for key, option, _ in PARAMS:
        for v in values[key]:
            if not math.isfinite(v):
                raise ValueError(f"{option} {v:g}: must be a finite number")
            failed = {}
            for w in widths:
                try:
                    _check_params(w, row_overrides({**defaults, key: v}, law))
                except (WheelchairVsError, ValueError) as exc:
                    failed[w] = one_line(exc)
            if failed:
                w, msg = next(iter(failed.items()))
                where = "" if len(failed) == len(widths) else f" (in the {w:g} m corridor)"
                raise ValueError(f"{option} {v:g}{where}: {msg}")
    for row in rows:
        for w in widths:
            try:
                _check_params(w, row_overrides(row, law))
            except (WheelchairVsError, ValueError) as exc:
                raise ValueError(f"{_row_label(row)} in a {w:g} m corridor: {one_line(exc)}") from None


def _row_label(row: dict) -> str:
    return " ".join(f"{option} {row[key]:g}" for key, option, _ in PARAMS)


def make_draws(users, widths, runs: int, seed: int) -> list:
    """The draws every row runs: per user model, per width, ``runs`` seeds (S + i over all draws)."""
    draws = []
    for u in users:
        for w in widths:
            for _ in range(runs):
                draws.append({"user": u, "width_m": float(w), "seed": seed + len(draws)})
    return draws


def run_draw(task: dict) -> dict:
    """One draw in ``task["modes"]`` (module level: run in worker processes by sim.batch)."""
    from .. import WheelchairVsError
    from .closed_loop import Scenario, make_world, run
    from .metrics import run_metrics

    sc = Scenario(user=task["user"], width_m=task["width_m"], length_m=task["length_m"], seed=task["seed"],
                  perception=task["perception"], control_overrides=dict(task["control_overrides"]))
    try:
        world = make_world(sc)
        metrics = {}
        for mode in task["modes"]:
            m = run_metrics(run(sc, mode, world=world))
            m.update(user=task["user"], width_m=task["width_m"], seed=task["seed"])
            metrics[mode] = m
    except WheelchairVsError as exc:  # e.g. a corridor the chair cannot pass
        return {"skipped": str(exc), "metrics": None}
    return {"skipped": None, "metrics": metrics}


def summarize_row(index: int, row: dict, per_mode: dict, skipped: int, draws: int) -> dict:
    """One row of the table from the runs of each mode (metrics.aggregate over the draws)."""
    from .metrics import aggregate

    u_max, w_max = _stick_limits()
    agg = {m: aggregate(rs) for m, rs in per_mode.items()}
    s = {"row": index, "xf_min": -row["xf_max"], "xf_max": row["xf_max"], "lambda": row["lambda"],
         "margin_act": row["margin_act"], "alpha": row["alpha"], "draws": draws, "skipped": skipped}
    for mode in ("manual",) + ASSISTED:
        a = agg.get(mode, {"runs": 0})
        s[f"collisions_{mode}"] = a.get("collisions", 0)
        s[f"min_clearance_{mode}_m"] = a.get("min_clearance_m", math.nan)
        s[f"reached_{mode}"] = a.get("reached_end", 0)
        if mode != "manual":
            for k in ("authority", "mean_abs_du", "mean_abs_domega"):
                s[f"{k}_{mode}"] = a.get(k, math.nan)
            s[f"time_to_end_{mode}_s"] = a.get("time_to_end_s", math.nan)
    s["rms_force_n"] = agg.get("assist_haptic", {}).get("rms_force_n", math.nan)
    s["min_clearance_m"] = min(s[f"min_clearance_{m}_m"] for m in ASSISTED)
    s["authority"] = (s["authority_assist"] + s["authority_assist_haptic"]) / 2.0
    s["effort"] = sum(s[f"mean_abs_du_{m}"] / u_max + s[f"mean_abs_domega_{m}"] / w_max for m in ASSISTED) / 2.0
    return s


def _eligible(s: dict) -> bool:
    runs = s["draws"] - s["skipped"]
    return (s["skipped"] == 0 and runs > 0 and all(s[f"collisions_{m}"] == 0 for m in ASSISTED)
            and all(s[f"reached_{m}"] == runs for m in ASSISTED))


def recommend(rows: list, clearance: float = DEFAULT_CLEARANCE_M) -> tuple:
    """The rule (:data:`RULE`) over summary rows (dicts with collisions_*, reached_*, draws, skipped,
    min_clearance_m, authority, effort, row). Returns (the recommended row's index in ``rows`` or None, a
    one-line explanation). Also sets each row's ``note`` (why it is not eligible, or that it is recommended)."""
    def finite(v, bad):
        return v if isinstance(v, (int, float)) and math.isfinite(v) else bad

    for s in rows:
        notes = []
        runs = s["draws"] - s["skipped"]
        col = sum(s[f"collisions_{m}"] for m in ASSISTED)
        if col:
            notes.append(f"{col} collision{'s' if col > 1 else ''}")
        short = sum(runs - s[f"collisions_{m}"] - s[f"reached_{m}"] for m in ASSISTED)
        if short > 0:
            notes.append(f"{short} stopped short")
        if s["skipped"]:
            notes.append(f"{s['skipped']} skipped")
        if not notes and finite(s["min_clearance_m"], -math.inf) < clearance:
            notes.append(f"clearance < {clearance:.2f} m")
        s["note"] = "; ".join(notes)
        s["recommended"] = False
    eligible = [i for i, s in enumerate(rows) if _eligible(s)]
    if not eligible:
        return None, ("no recommendation: every row collided, stopped short or was skipped on some draw; "
                      "widen the sweep (other values, the other --law) or see per width where it fails")
    keeping = [i for i in eligible if finite(rows[i]["min_clearance_m"], -math.inf) >= clearance]

    def pick(candidates):
        top = max(finite(rows[i]["authority"], -1.0) for i in candidates)
        tied = [i for i in candidates if finite(rows[i]["authority"], -1.0) >= top - AUTHORITY_TIE - 1e-12]
        return min(tied, key=lambda i: (finite(rows[i]["effort"], math.inf), rows[i]["row"])), len(tied)

    if keeping:
        best, n_tied = pick(keeping)
        s = rows[best]
        why = (f"row {s['row']}: no collision, minimum clearance {s['min_clearance_m']:.3f} m >= {clearance:.2f} m "
               f"({len(keeping)} of {len(rows)} rows), authority {s['authority']:.3f}"
               + (f", the lowest effort {s['effort']:.3f} of the {n_tied} rows within {AUTHORITY_TIE} of the "
                  f"highest authority" if n_tied > 1 else ", the highest"))
    else:
        top = max(finite(rows[i]["min_clearance_m"], -math.inf) for i in eligible)
        best, _ = pick([i for i in eligible if finite(rows[i]["min_clearance_m"], -math.inf) == top])
        why = (f"row {rows[best]['row']}: no row kept {clearance:.2f} m from the walls; of the rows without "
               f"collision this one came closest to it (minimum clearance {rows[best]['min_clearance_m']:.3f} m)")
    rows[best]["recommended"] = True
    rows[best]["note"] = "RECOMMENDED" if not rows[best]["note"] else rows[best]["note"] + "; RECOMMENDED"
    return best, why


# --- the table -------------------------------------------------------------------------------------------------

def _columns():
    """(group, sub-header, markdown header, key, format) of the printed table."""
    f3, f2, d = "{:.3f}", "{:.2f}", "{:d}"
    return [
        ("", "#", "row", "row", d),
        ("x_f lim.", "±", "x_f limits ±", "xf_max", "{:.2f}"),
        ("", "lambda", "lambda [1/s]", "lambda", "{:.2f}"),
        ("", "m_act", "margin_act [m]", "margin_act", "{:.2f}"),
        ("", "alpha", "alpha", "alpha", "{:.2f}"),
        ("collisions", "man", "collisions manual", "collisions_manual", d),
        ("collisions", "as", "collisions assist", "collisions_assist", d),
        ("collisions", "hap", "collisions haptic", "collisions_assist_haptic", d),
        ("min clear. [m]", "as", "min clearance assist [m]", "min_clearance_assist_m", f3),
        ("min clear. [m]", "hap", "min clearance haptic [m]", "min_clearance_assist_haptic_m", f3),
        ("authority", "as", "authority assist", "authority_assist", f2),
        ("authority", "hap", "authority haptic", "authority_assist_haptic", f2),
        ("|u-u_op| [m/s]", "as", "abs(u-u_op) assist [m/s]", "mean_abs_du_assist", f3),
        ("|u-u_op| [m/s]", "hap", "abs(u-u_op) haptic [m/s]", "mean_abs_du_assist_haptic", f3),
        ("|w-w_op| [rad/s]", "as", "abs(w-w_op) assist [rad/s]", "mean_abs_domega_assist", f3),
        ("|w-w_op| [rad/s]", "hap", "abs(w-w_op) haptic [rad/s]", "mean_abs_domega_assist_haptic", f3),
        ("F rms", "[N]", "F rms haptic [N]", "rms_force_n", f2),
        ("rule", "auth.", "rule: authority", "authority", f3),
        ("rule", "effort", "rule: effort", "effort", f3),
        ("", "note", "note", "note", "{}"),
    ]


def _cell(value, fmt: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if fmt == "{:d}":
        return fmt.format(int(value))
    return fmt.format(value)


def format_table(rows: list, markdown: bool = False) -> str:
    cols = _columns()
    cells = [[_cell(s.get(key), fmt) for _, _, _, key, fmt in cols] for s in rows]
    if markdown:
        head = [md for _, _, md, _, _ in cols]
        lines = ["| " + " | ".join(head) + " |", "|" + "".join("---:|" for _ in head[:-1]) + "---|"]
        for s, r in zip(rows, cells):
            if s.get("recommended"):
                r = [f"**{x}**" if x != "-" else x for x in r]
            lines.append("| " + " | ".join(r) + " |")
        return "\n".join(lines)
    widths = [max(len(sub), *(len(r[i]) for r in cells)) for i, (_, sub, _, _, _) in enumerate(cols)]
    # widen the last column of a group whose label is longer than its columns
    groups = []  # (label, first, last)
    for i, (g, *_rest) in enumerate(cols):
        if groups and g and groups[-1][0] == g:
            groups[-1][2] = i
        else:
            groups.append([g, i, i])
    for g, a, b in groups:
        span = sum(widths[a:b + 1]) + 2 * (b - a)
        if len(g) > span:
            widths[b] += len(g) - span
    top = []
    for g, a, b in groups:
        span = sum(widths[a:b + 1]) + 2 * (b - a)
        top.append(g.center(span) if g else " " * span)
    last = len(cols) - 1

    def line(r):
        return "  ".join(x.ljust(w) if i == last else x.rjust(w) for i, (x, w) in enumerate(zip(r, widths))).rstrip()

    rule = ["-" * w for w in widths]
    return "\n".join(["  ".join(top).rstrip(), line([sub for _, sub, _, _, _ in cols]), line(rule)]
                     + [line(r) for r in cells])


def yaml_snippet(s: dict, law: str, comment: str = "") -> str:
    """The ``control:`` lines of the chair YAML for a summary row (config.ControlConfig field names)."""
    lines = [f"# {comment}"] if comment else []
    lines += ["control:",
              f"  xf_min: {_num(-s['xf_max'])}",
              f"  xf_max: {_num(s['xf_max'])}",
              f"  lambda: {_num(s['lambda'])}",
              f"  margin_act: {_num(s['margin_act'])}",
              f"  alpha: {_num(s['alpha'])}",
              f"  law: {law}"]
    return "\n".join(lines) + "\n"


def _num(v: float) -> str:
    """The shortest text that reads back as the same float (1.0, 0.75, -0.9)."""
    return repr(float(v))


def _join(values) -> str:
    return ",".join(_num(v) for v in values)


def command_line(doc: dict) -> str:
    """The command that reproduces the table (every option explicit)."""
    v = doc["values"]
    parts = ["wheelchair-vs tune", f"--user {','.join(doc['users'])}", f"--widths {_join(doc['widths_m'])}",
             f"--runs {doc['runs']}", f"--seed {doc['seed']}", f"--length {doc['length_m']:g}"]
    parts += [f"{option} {_join(v[key])}" for key, option, _ in PARAMS]
    parts += [f"--law {doc['law']}", f"--perception {doc['perception']}", f"--clearance {doc['clearance_m']:g}"]
    if doc["grid"]:
        parts.append("--grid")
    parts.append(f"--out {doc['out']}")
    return " ".join(parts)


PERCEPTION_TEXT = {
    "oracle": "oracle (ground-truth features from the simulator, no rendering: the control and the safety layer "
              "are exact, the perception's errors are not included)",
    "pipeline": "pipeline (the real perception on rendered camera frames, as on the chair)",
}


def _header(doc: dict) -> list:
    draws = doc["draws"]
    return [
        f"perception: {PERCEPTION_TEXT[doc['perception']]}",
        f"law {doc['law']}; user model{'s' if len(doc['users']) > 1 else ''} {', '.join(doc['users'])}; "
        f"corridor widths {', '.join(_num(w) for w in doc['widths_m'])} m, {doc['length_m']:g} m long; "
        f"{doc['runs']} run{'s' if doc['runs'] > 1 else ''} per user and width = {len(draws)} "
        f"draw{'s' if len(draws) > 1 else ''} per row ("
        + (f"seeds {draws[0]['seed']}..{draws[-1]['seed']}" if len(draws) > 1 else f"seed {draws[0]['seed']}")
        + "), the same draws in every row; "
        f"{len(doc['rows'])} row{'s' if len(doc['rows']) > 1 else ''} ({'full grid' if doc['grid'] else 'one parameter at a time around row 1'})",
        "columns: as = assist (the chair corrects the command), hap = assist_haptic (also the force on the "
        "stick), man = manual (no assistance, the same draws, for reference); min clear. = closest approach of "
        "the chair to a wall over all draws; authority = share of the time the user's command went through "
        "unchanged; |u-u_op|, |w-w_op| = mean change of speed and turn rate by the chair",
    ]


CSV_KEYS = ("row", "xf_min", "xf_max", "lambda", "margin_act", "alpha", "law", "perception", "draws", "skipped",
            "collisions_manual", "collisions_assist", "collisions_assist_haptic",
            "min_clearance_manual_m", "min_clearance_assist_m", "min_clearance_assist_haptic_m", "min_clearance_m",
            "reached_assist", "reached_assist_haptic", "time_to_end_assist_s", "time_to_end_assist_haptic_s",
            "authority_assist", "authority_assist_haptic", "authority",
            "mean_abs_du_assist", "mean_abs_du_assist_haptic", "mean_abs_domega_assist",
            "mean_abs_domega_assist_haptic", "rms_force_n", "effort", "recommended", "note")


def width_table(doc: dict, indices, markdown: bool = False) -> str:
    """Per corridor width, for the rows ``indices`` (0-based): collisions, minimum clearance and authority in
    assist / assist_haptic (manual collisions for reference) — where the narrowest corridor is the hard one."""
    head = ["row", "width [m]", "collisions man/as/hap", "min clear. as/hap [m]", "authority as/hap"]
    lines = []
    for k in indices:
        per_mode = {"manual": doc["manual_runs"], **doc["per_run"][k]}
        for w in doc["widths_m"]:
            rs = {m: [r for r in per_mode[m] if r["width_m"] == w] for m in per_mode}
            if not rs["assist"]:
                continue
            col = "/".join(str(sum(bool(r["collision"]) for r in rs[m])) for m in ("manual",) + ASSISTED)
            clear = "/".join(f"{min(r['min_clearance_m'] for r in rs[m]):.3f}" for m in ASSISTED)
            auth = "/".join(f"{sum(r['authority'] for r in rs[m]) / len(rs[m]):.2f}" for m in ASSISTED)
            lines.append([str(doc["rows"][k]["row"]), f"{w:.2f}", col, clear, auth])
    if markdown:
        return "\n".join(["| " + " | ".join(head) + " |", "|" + "---:|" * len(head)]
                         + ["| " + " | ".join(r) + " |" for r in lines])
    widths = [max(len(x[i]) for x in [head] + lines) for i in range(len(head))]
    fmt = lambda r: "  ".join(x.rjust(w) for x, w in zip(r, widths))
    return "\n".join([fmt(head), fmt(["-" * w for w in widths])] + [fmt(r) for r in lines])


def _width_rows(doc: dict) -> list:
    """Row 1 (the base) and the recommended row, for the per-width table."""
    out = [0]
    if doc["recommended"] is not None and doc["recommended"] != 0:
        out.append(doc["recommended"])
    return out


def _csv_value(v):
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.6g}"
    return v


def write_outputs(out: Path, doc: dict) -> None:
    from .metrics import json_ready

    out = Path(out)
    with open(out / "tuning.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_KEYS)
        for s in doc["rows"]:
            s = {**s, "law": doc["law"], "perception": doc["perception"]}
            w.writerow([_csv_value(s.get(k, "")) for k in CSV_KEYS])
    best = doc["recommended"]
    lines = ["# wheelchair-vs tune", "", f"`{doc['command']}`", ""] + [f"- {h}" for h in _header(doc)] + [
        "", format_table(doc["rows"], markdown=True), "", "## Recommended row", "", rule_text(doc["clearance_m"]),
        "", f"**{doc['why']}**", ""]
    lines += ["Per corridor width (row 1 and the recommended row):", "",
              width_table(doc, _width_rows(doc), markdown=True), ""]
    if best is not None:
        lines += ["Paste into the chair's YAML (`control:` section; the other fields stay as they are), then check "
                  "it with `wheelchair-vs config --check CHAIR.yaml`:", "", "```yaml",
                  doc["yaml"].rstrip("\n"), "```", ""]
    if doc["skipped"]:
        lines += ["## Skipped draws", ""] + [f"- row {k['row']}: {k['user']} {k['width_m']:g} m seed {k['seed']}: "
                                             f"{k['reason']}" for k in doc["skipped"]] + [""]
    lines += [f"Wall time {doc['wall_time_s']:.0f} s ({doc['jobs']} jobs). Every run of every row: tuning.json."]
    (out / "tuning.md").write_text("\n".join(lines) + "\n")
    (out / "tuning.json").write_text(json.dumps(json_ready(doc), indent=2, allow_nan=False))


def print_outputs(doc: dict, out: Path) -> None:
    import textwrap

    for h in _header(doc):
        print(textwrap.fill(h, 118, subsequent_indent="  "))
    print()
    print(format_table(doc["rows"]))
    print()
    print(textwrap.fill(rule_text(doc["clearance_m"]), 118))
    print()
    print(doc["why"])
    print()
    print(width_table(doc, _width_rows(doc)))
    if doc["recommended"] is not None:
        print()
        print(doc["yaml"], end="")
    out = Path(out)
    again = f" ({doc['reused']} of {doc['tasks']} draws read back from {out / 'draws'})" if doc["reused"] else ""
    print(f"wrote {out / 'tuning.csv'}, {out / 'tuning.md'} in {doc['wall_time_s']:.0f} s{again}")


def tune(users, widths, out, runs: int = 5, seed: int = 1, values: Optional[dict] = None, grid: bool = False,
         law: str = "paper", perception: str = "oracle", length: float = 20.0,
         clearance: float = DEFAULT_CLEARANCE_M, jobs: int = 1,
         progress: Optional[Callable[[dict, dict], None]] = None, quiet: bool = True) -> dict:
    """The sweep: validates, runs every row on the same draws, writes tuning.csv / tuning.md / tuning.json in
    ``out`` and returns the document (``rows`` of summaries, ``recommended`` index or None, ``yaml``...)."""
    from .batch import run_batch
    from .users import USER_MODELS

    if runs < 1:
        raise ValueError(f"--runs {runs}: must be >= 1")
    if not users:
        raise ValueError("--user: give at least one user model")
    for u in users:
        if u not in USER_MODELS:
            raise ValueError(f"--user {u}: must be one of {', '.join(USER_MODELS)}")
    if not widths:
        raise ValueError("--widths: give at least one corridor width")
    if perception not in ("oracle", "pipeline"):
        raise ValueError(f"--perception {perception}: must be oracle or pipeline")
    if law not in ("paper", "reach"):
        raise ValueError(f"--law {law}: must be paper or reach")
    if not (math.isfinite(length) and length > 0):
        raise ValueError(f"--length {length:g}: must be > 0 [m]")
    if not math.isfinite(clearance):
        raise ValueError(f"--clearance {clearance:g}: must be a number [m]")
    values = {k: tuple(float(v) for v in (values or {}).get(k, DEFAULT_SWEEP[k])) for k, _, _ in PARAMS}
    for key, option, _ in PARAMS:
        if not values[key]:
            raise ValueError(f"{option}: give at least one value")
    rows = make_rows(values, grid)
    validate(values, widths, law, rows)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    draws = make_draws(users, widths, runs, seed)
    common = {"length_m": float(length), "perception": perception}
    tasks = [{**d, **common, "modes": ["manual"], "control_overrides": {"law": law}} for d in draws]
    for row in rows:
        tasks += [{**d, **common, "modes": list(ASSISTED), "control_overrides": row_overrides(row, law)}
                  for d in draws]
    from .batch import task_key

    reused = sum((out / "draws" / f"{task_key(t)}.json").is_file() for t in tasks)
    t0 = time.perf_counter()
    bar = None
    if not quiet:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), unit="draw", desc=f"tuning {len(rows)} rows ({jobs} jobs)")

    def on_done(task, result):
        if bar is not None:
            bar.set_postfix_str(f"{task['user']} {task['width_m']:.2f} m")
            bar.update(1)
        if progress is not None:
            progress(task, result)

    try:
        results = run_batch(run_draw, tasks, jobs=jobs, cache_dir=out / "draws", progress=on_done)
    finally:
        if bar is not None:
            bar.close()
    n = len(draws)
    manual = results[:n]
    manual_runs = [r["metrics"]["manual"] for r in manual if not r["skipped"]]
    summaries, skipped, per_run = [], [], []
    for k, row in enumerate(rows):
        res = results[n * (k + 1): n * (k + 2)]
        per_mode = {"manual": manual_runs, **{m: [r["metrics"][m] for r in res if not r["skipped"]]
                                              for m in ASSISTED}}
        for d, r in zip(draws, res):
            if r["skipped"]:
                skipped.append({"row": k + 1, **d, "reason": r["skipped"]})
        summaries.append(summarize_row(k + 1, row, per_mode, sum(bool(r["skipped"]) for r in res), n))
        per_run.append({m: per_mode[m] for m in ASSISTED})
    best, why = recommend(summaries, clearance)
    defaults = default_values()
    figures = [[_cell(s.get(key), fmt) for _, _, _, key, fmt in _columns()[5:-1]] for s in summaries]
    for k, (s, row) in enumerate(zip(summaries, rows)):
        notes = ["defaults"] if row == defaults else []
        if not grid and k > 0 and figures[k] == figures[0]:
            notes.append("same figures as row 1")
        s["note"] = "; ".join(notes + ([s["note"]] if s["note"] else []))
    doc = {"users": list(users), "widths_m": [float(w) for w in widths], "runs": runs, "seed": seed,
           "length_m": float(length), "law": law, "perception": perception, "grid": grid,
           "clearance_m": float(clearance), "values": {k: list(v) for k, v in values.items()}, "out": str(out),
           "draws": draws, "rows": summaries, "recommended": best, "why": why, "skipped": skipped,
           "rule": rule_text(clearance), "jobs": jobs, "tasks": len(tasks), "reused": reused, "manual_runs": manual_runs, "per_run": per_run}
    doc["command"] = command_line(doc)
    doc["yaml"] = (yaml_snippet(summaries[best], law, f"wheelchair-vs tune: recommended row {best + 1} "
                                f"({perception} perception)") if best is not None else "")
    doc["wall_time_s"] = time.perf_counter() - t0
    write_outputs(out, doc)
    return doc

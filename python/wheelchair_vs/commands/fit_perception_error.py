"""``wheelchair-vs fit-perception-error --data ../shared/data``: fit the simulator's real-perception error model
(sim/perception_error.py, issue 14) on the real photographs and write it as YAML.

Each photograph with a corridor-like forward vanishing point in the frame (YUD ``yud-indoor`` and the
``forward_in_frame`` images of ``yud-more``; CMU ``cmu-corridor``) is turned into a short pseudo-sequence: frame 0
is the photograph itself (the figure ``eval-perception`` reports), frames 1..K-1 the same photograph seen by a
camera whose heading wobbles by ``--wobble-deg`` (a rotation homography, so the truth moves exactly) with fresh
sensor noise, run through the pipeline as one sequence (its temporal filter on, reset per photograph).

- x_f (YUD): signed error of the normalized abscissa of the forward vanishing point against the ground-truth
  forward direction; a frame whose forward direction is off by more than ``--outlier-deg`` is a wrong reading,
  one without a vanishing point a dropout; the rest give the bias, the jitter sigma and (from the frame-to-frame
  differences within the pseudo-sequences) the AR(1) coefficient.
- θ_m (CMU): the wall/floor boundaries of the labelled floor mask (straight lines fitted to the mask's edge,
  the lower part of the floor) against the detected ones, combined as in eq (5).

YUD images sorted by name alternate between the fit half (even positions) and the check half (odd positions).
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import sys
from pathlib import Path

import numpy as np


def register(subparsers) -> None:
    p = subparsers.add_parser("fit-perception-error", help="fit the simulator's real-perception error model",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, default=Path("../shared/data"),
                   help="folder holding yud-indoor/, yud-more/ and cmu-corridor/ (default ../shared/data)")
    p.add_argument("--frames", type=int, default=8, help="frames per pseudo-sequence (default 8)")
    p.add_argument("--wobble-deg", type=float, default=1.0, help="heading wobble amplitude, in [deg] (default 1)")
    p.add_argument("--noise", type=float, default=2.0, help="sensor noise added to frames 1.., in [DN] (default 2)")
    p.add_argument("--fps", type=float, default=15.0, help="frame rate the per-frame figures refer to (default 15)")
    p.add_argument("--outlier-deg", type=float, default=5.0, help="wrong reading above this error (default 5)")
    p.add_argument("--seed", type=int, default=14)
    p.add_argument("--out", type=Path, default=None, help="write the YAML here (default: print it)")
    p.add_argument("--json", type=Path, default=None, help="also write the per-frame measurements as JSON here")
    p.set_defaults(func=run)


def _rot_y(psi: float) -> np.ndarray:
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _frames(img, K, k, psi, noise, rng, interp):
    """The photograph seen after turning the camera: directions d -> M d, pixels p -> K M K^-1 p."""
    import cv2

    if psi == 0.0 and noise == 0.0:
        return img, np.eye(3)
    M = _rot_y(psi)
    H = K @ M @ np.linalg.inv(K)
    out = cv2.warpPerspective(img, H, (img.shape[1], img.shape[0]), flags=interp, borderMode=cv2.BORDER_REFLECT)
    if noise > 0 and out.dtype == np.uint8 and interp != cv2.INTER_NEAREST:
        out = np.clip(out.astype(np.float32) + rng.normal(0.0, noise, out.shape), 0, 255).astype(np.uint8)
    return out, M


def _kmat(cam) -> np.ndarray:
    return np.array([[cam.fx, 0.0, cam.cx], [0.0, cam.fy, cam.cy], [0.0, 0.0, 1.0]])


def _wobble(k: int, n: int, amp_deg: float) -> float:
    return 0.0 if k == 0 else math.radians(amp_deg) * math.sin(2.0 * math.pi * k / n)


def measure_yud(data: Path, args, rng) -> list:
    from .. import ControlParams, Pipeline
    from ..camera import Camera
    from ..perception_eval import _imread, angle_deg

    import cv2

    items = []
    for sub in ("yud-indoor", "yud-more"):
        root = data / sub
        doc = json.loads((root / "ground_truth.json").read_text())
        cam = Camera.from_dict(doc, source=root / "ground_truth.json")
        for it in doc["images"]:
            if it.get("forward_in_frame", True):
                items.append((it["image"], sub, root, cam, it))
    items.sort(key=lambda x: x[0])
    rows = []
    pipes = {}
    for idx, (name, sub, root, cam, it) in enumerate(items):
        pipe = pipes.setdefault(sub, Pipeline(cam, ControlParams.paper_defaults()))
        img = _imread(root / name)
        K = _kmat(cam)
        d0 = np.asarray(it["forward_direction_camera"], float)
        pipe.reset()
        seq = []
        for k in range(args.frames):
            frame, M = _frames(img, K, k, _wobble(k, args.frames, args.wobble_deg), args.noise if k else 0.0, rng,
                               cv2.INTER_LINEAR)
            d = M @ d0
            if d[2] < 0:
                d = -d
            f = pipe.step(np.ascontiguousarray(frame), t=k / args.fps, u_op=0.0, omega_op=0.0).features
            truth_x = float(d[0] / d[2])
            if f.valid_vp and math.isfinite(f.x_f):
                err_deg = angle_deg(np.array([f.x_f, f.y_f, 1.0]), d)
                seq.append({"valid": True, "x_f": float(f.x_f), "x_f_truth": truth_x,
                            "x_f_error": float(f.x_f) - truth_x, "error_deg": err_deg})
            else:
                seq.append({"valid": False, "x_f_truth": truth_x})
        rows.append({"image": name, "set": sub, "half": "fit" if idx % 2 == 0 else "check", "frames": seq})
    return rows


def _edge_line(mask: np.ndarray, side: str):
    """A straight line u = a v + b through the floor mask's left/right edge (not on the image border), fitted to
    the lower 60 % of the edge rows with one pass of outlier trimming; None when the edge is not visible."""
    h, w = mask.shape
    vs, us = [], []
    for v in range(h):
        c = np.flatnonzero(mask[v])
        if c.size == 0:
            continue
        u = c[0] if side == "left" else c[-1]
        if 2 <= u <= w - 3:
            vs.append(v)
            us.append(float(u))
    if len(vs) < 20:
        return None
    vs, us = np.asarray(vs, float), np.asarray(us, float)
    keep = vs >= vs.min() + 0.4 * (vs.max() - vs.min())
    vs, us = vs[keep], us[keep]
    if len(vs) < 10:
        return None
    a, b = np.polyfit(vs, us, 1)
    r = us - (a * vs + b)
    ok = np.abs(r) <= max(2.0, 2.5 * np.std(r))
    a, b = np.polyfit(vs[ok], us[ok], 1)
    return float(a), float(b)


def _theta_of_line(a: float, cam) -> float:
    """Boundary normal angle of the image line u = a v + b, direction downward, as the pipeline defines it
    (boundary_detector.cpp: direction (dx/fx, dy/fy), θ = atan2(-dx, dy))."""
    return math.atan2(-a / cam.fx, 1.0 / cam.fy)


def measure_cmu(data: Path, args, rng) -> list:
    from .. import ControlParams, Pipeline
    from ..camera import Camera
    from ..perception_eval import _imread

    import cv2

    root = data / "cmu-corridor"
    doc = json.loads((root / "ground_truth.json").read_text())
    cam = Camera.from_dict(doc, source=root / "ground_truth.json")
    pipe = Pipeline(cam, ControlParams.paper_defaults())
    K = _kmat(cam)
    rows = []
    for it in doc["images"]:
        img = np.ascontiguousarray(_imread(root / it["image"])[: cam.height])
        label = (_imread(root / it["floor_mask"], cv2.IMREAD_GRAYSCALE)[: cam.height] > 127).astype(np.uint8) * 255
        pipe.reset()
        seq = []
        for k in range(args.frames):
            psi = _wobble(k, args.frames, args.wobble_deg)
            frame, _ = _frames(img, K, k, psi, args.noise if k else 0.0, rng, cv2.INTER_LINEAR)
            lab, _ = _frames(label, K, k, psi, 0.0, rng, cv2.INTER_NEAREST)
            f = pipe.step(np.ascontiguousarray(frame), t=k / args.fps).features
            truth = {s: _edge_line(lab > 127, s) for s in ("left", "right")}
            rec = {"valid": bool(f.valid), "valid_left": bool(f.valid_left), "valid_right": bool(f.valid_right)}
            # δ tan θ per boundary found both in the detection and in the label; δθ_m from eq (5):
            # tan θ_m = (tan θ_l + tan θ_r) / 2 (one boundary: the other one follows it at the known width).
            dtan = []
            for s, found, th in (("left", f.valid_left, f.theta_l), ("right", f.valid_right, f.theta_r)):
                if found and truth[s] is not None and math.isfinite(th):
                    t_true = _theta_of_line(truth[s][0], cam)
                    rec[f"theta_{s[0]}_error"] = float(th - t_true)
                    dtan.append(math.tan(th) - math.tan(t_true))
            if f.valid and dtan and math.isfinite(f.theta_m):
                rec["theta_m_error"] = float(np.mean(dtan) * math.cos(f.theta_m) ** 2)
            seq.append(rec)
        rows.append({"image": it["image"], "frames": seq})
    return rows


def _runs(flags) -> list:
    """Lengths of the runs of consecutive True values."""
    out, run = [], 0
    for f in list(flags) + [False]:
        if f:
            run += 1
        elif run:
            out.append(run)
            run = 0
    return out


def _stats_x(rows, half, outlier_deg):
    frames = [fr for r in rows if r["half"] in half for fr in r["frames"]]
    n = len(frames)
    valid = [fr for fr in frames if fr["valid"]]
    out = [fr for fr in valid if fr["error_deg"] > outlier_deg]
    core = [fr for fr in valid if fr["error_deg"] <= outlier_deg]
    e = np.array([fr["x_f_error"] for fr in core])
    diffs, runs, drop_runs = [], [], []
    for r in rows:
        if r["half"] not in half:
            continue
        fr = r["frames"]
        for a, b in zip(fr, fr[1:]):
            if a["valid"] and b["valid"] and a["error_deg"] <= outlier_deg and b["error_deg"] <= outlier_deg:
                diffs.append(b["x_f_error"] - a["x_f_error"])
        runs += _runs([x["valid"] and x["error_deg"] > outlier_deg for x in fr])
        drop_runs += _runs([not x["valid"] for x in fr])  # a refused photograph: one run of all its frames
    sigma = float(np.std(e, ddof=1)) if e.size > 1 else 0.0
    var_d = float(np.mean(np.square(diffs))) if diffs else 0.0
    ar = 1.0 - var_d / (2.0 * sigma ** 2) if sigma > 0 else 0.0
    static = [r["frames"][0] for r in rows if r["half"] in half]
    return {
        "images": sum(1 for r in rows if r["half"] in half), "frames": n, "valid": len(valid),
        "dropouts": n - len(valid), "outliers": len(out), "core": int(e.size),
        "dropout_prob": (n - len(valid)) / n if n else 0.0,
        "outlier_fraction": len(out) / len(valid) if valid else 0.0,
        "bias": float(np.mean(e)) if e.size else 0.0, "bias_se": sigma / math.sqrt(max(1, e.size)),
        "sigma": sigma, "diff_rms": math.sqrt(var_d), "ar_raw": ar, "ar": min(0.995, max(0.0, ar)),
        "outlier_abs_x_f": sorted(abs(fr["x_f_error"]) for fr in out),
        "outlier_deg": sorted(fr["error_deg"] for fr in out), "runs": runs, "dropout_runs": drop_runs,
        "static_median_deg": float(np.median([fr["error_deg"] for fr in static if fr["valid"]] or [math.nan])),
        "static_abs_x_f_median": float(np.median([abs(fr["x_f_error"]) for fr in static if fr["valid"]]
                                                 or [math.nan])),
        "core_abs_x_f_p90": float(np.percentile(np.abs(e), 90)) if e.size else math.nan,
    }


def _stats_theta(rows):
    """θ_m error over the frames with both boundaries detected (θ_m of eq (5) from two image lines); the
    one-boundary frames (θ_m from the known corridor width) are reported apart (``one_boundary_rms``)."""
    e, diffs, one = [], [], []
    n = dropped = 0
    for r in rows:
        prev = None
        for fr in r["frames"]:
            n += 1
            dropped += 0 if fr["valid"] else 1
            if not (fr["valid_left"] and fr["valid_right"]):
                if "theta_m_error" in fr:
                    one.append(fr["theta_m_error"])
                prev = None
                continue
            v = fr.get("theta_m_error")
            if v is not None:
                e.append(v)
                if prev is not None:
                    diffs.append(v - prev)
            prev = v
    e = np.asarray(e)
    sigma = float(np.std(e, ddof=1)) if e.size > 1 else 0.0
    var_d = float(np.mean(np.square(diffs))) if diffs else 0.0
    rms = float(np.sqrt(np.mean(e ** 2))) if e.size else 0.0
    ar = 1.0 - var_d / (2.0 * rms ** 2) if rms > 0 else 0.0   # the model's sigma is the rms (bias 0)
    per_image = {r["image"]: float(np.mean([fr["theta_m_error"] for fr in r["frames"] if "theta_m_error" in fr]
                                           or [math.nan])) for r in rows}
    return {"frames": n, "invalid": dropped, "measured": int(e.size), "bias": float(np.mean(e)) if e.size else 0.0,
            "sigma": sigma, "one_boundary_frames": len(one),
            "one_boundary_rms": float(np.sqrt(np.mean(np.square(one)))) if one else math.nan, "rms": rms,
            "diff_rms": math.sqrt(var_d), "ar_raw": ar, "ar": min(0.995, max(0.0, ar)), "per_image_mean": per_image}


def fit(data: Path, args) -> dict:
    rng = np.random.default_rng(args.seed)
    yud = measure_yud(data, args, rng)
    cmu = measure_cmu(data, args, rng)
    sx_fit = _stats_x(yud, ("fit",), args.outlier_deg)
    sx_chk = _stats_x(yud, ("check",), args.outlier_deg)
    sx_all = _stats_x(yud, ("fit", "check"), args.outlier_deg)
    st = _stats_theta(cmu)
    return {"yud": yud, "cmu": cmu, "x_fit": sx_fit, "x_check": sx_chk, "x_all": sx_all, "theta": st}


def model_from(res: dict, args) -> dict:
    from ..sim.perception_error import burst_start_probability

    sx, st = res["x_fit"], res["theta"]
    runs = sx["runs"] or res["x_all"]["runs"]
    L = int(round(float(np.mean(runs)))) if runs else 1
    p = burst_start_probability(sx["outlier_fraction"], L)
    off = sx["outlier_abs_x_f"] or res["x_all"]["outlier_abs_x_f"]
    wx_min, wx_max = (float(min(off)), float(max(off))) if off else (0.0, 0.0)
    # A wrong vanishing point moved by δx with the boundary feet kept: tan θ_m moves by δx / Δy, Δy the
    # normalized height from the vanishing point to the feet (assumed 0.5), so |δθ_m| ≈ 2 |δx| cos² θ_m ≈ 2 |δx|.
    wt = lambda v: float(min(0.5, math.atan(2.0 * v)))
    # Dropouts in runs, as the wrong bursts, but of the frame-weighted mean length Ld = Σ r² / Σ r (the run a
    # dropout frame is in, on average): the runs mix one-frame flicker with photographs refused in every frame,
    # and one length cannot be both; the longer is the pessimistic one (a chair crawls blind through it).
    d_runs = sx["dropout_runs"] or res["x_all"]["dropout_runs"]
    Ld = max(1, int(round(sum(r * r for r in d_runs) / sum(d_runs)))) if d_runs else 1
    pd = burst_start_probability(sx["dropout_prob"], Ld)
    return {
        "x_f_bias": round(sx["bias"], 5), "x_f_sigma": round(sx["sigma"], 5), "x_f_ar": round(sx["ar"], 4),
        # One two-boundary scene cannot tell a bias from its own error: bias 0, sigma = rms about 0.
        "theta_m_bias": 0.0, "theta_m_sigma": round(st["rms"], 5),
        "theta_m_ar": round(st["ar"], 4),
        "dropout_prob": round(pd, 5), "dropout_burst_frames": Ld, "wrong_rate": round(p, 5),
        "wrong_burst_frames": L,
        "wrong_x_f_min": round(wx_min, 4), "wrong_x_f_max": round(wx_max, 4),
        "wrong_theta_m_min": round(wt(wx_min), 4), "wrong_theta_m_max": round(wt(wx_max), 4),
        "fps": float(args.fps),
    }


def _yaml(model: dict, res: dict, args) -> str:
    sx, sc, st = res["x_fit"], res["x_check"], res["theta"]
    today = datetime.date.today().isoformat()
    cmd = (f"wheelchair-vs fit-perception-error --data {args.data} --frames {args.frames} --wobble-deg "
           f"{args.wobble_deg:g} --noise {args.noise:g} --fps {args.fps:g} --outlier-deg {args.outlier_deg:g} "
           f"--seed {args.seed}")
    c = {
        "x_f_bias": f"mean signed x_f error of the {sx['core']} non-outlier frames of the fit half "
                    f"(standard error {sx['bias_se']:.4f}); check half {sc['bias']:+.4f}",
        "x_f_sigma": f"std of those errors; check half {sc['sigma']:.4f} ({sc['core']} frames); |x_f error| p90 "
                     f"{sx['core_abs_x_f_p90']:.4f} (check {sc['core_abs_x_f_p90']:.4f})",
        "x_f_ar": f"1 - rms(frame-to-frame difference)^2 / (2 sigma^2), rms diff {sx['diff_rms']:.4f} "
                  f"(raw {sx['ar_raw']:.3f}; check half {sc['ar_raw']:.3f}); correlation time "
                  f"{(-1 / (args.fps * math.log(model['x_f_ar'])) if 0 < model['x_f_ar'] < 1 else 0):.2f} s",
        "theta_m_bias": f"ASSUMED 0: measured mean {st['bias']:+.4f} on the one CMU photograph with both boundaries "
                        f"({st['measured']} frames), a scene's own error, not a bias",
        "theta_m_sigma": f"rms θ_m error of those frames (std {st['sigma']:.4f}); NOT in the model: the "
                         + (f"one-boundary photograph, rms {st['one_boundary_rms']:.3f} rad over "
                            f"{st['one_boundary_frames']} frames" if st["one_boundary_frames"] else
                            "one-boundary frames (none in this fit)"),
        "theta_m_ar": f"as x_f_ar on the two-boundary CMU pseudo-sequence, rms diff {st['diff_rms']:.4f} (raw {st['ar_raw']:.3f})",
        "dropout_prob": f"start probability giving the fraction {sx['dropout_prob']:.4f} "
                        f"({sx['dropouts']}/{sx['frames']} fit-half frames without valid features) with the run "
                        f"length; check half {sc['dropouts']}/{sc['frames']}",
        "dropout_burst_frames": "frame-weighted mean run of consecutive frames without valid features "
                                f"(sum r^2 / sum r; runs {sx['dropout_runs']}, plain mean "
                                f"{np.mean(sx['dropout_runs'] or [0]):.1f}); a lower bound: a pseudo-sequence has "
                                f"{args.frames} frames",
        "wrong_rate": f"start probability giving the outlier fraction {sx['outlier_fraction']:.4f} "
                      f"({sx['outliers']}/{sx['valid']} valid frames above {args.outlier_deg:g} deg) with the burst "
                      f"length; check half {sc['outlier_fraction']:.4f} ({sc['outliers']}/{sc['valid']})",
        "wrong_burst_frames": f"mean run of consecutive outlier frames {np.mean(sx['runs'] or [0]):.1f} "
                              f"(runs {sx['runs']}); a lower bound: a pseudo-sequence has {args.frames} frames",
        "wrong_x_f_min": "smallest |x_f error| of the outlier frames (fit half; all frames when it has none); "
                         f"errors {[round(v, 1) for v in sx['outlier_deg']]} deg",
        "wrong_x_f_max": "largest |x_f error| of the outlier frames",
        "wrong_theta_m_min": "ASSUMED: atan(2 wrong_x_f_min), the boundary through the wrong vanishing point and "
                             "the same foot (Δy 0.5); no θ_m outlier in the data",
        "wrong_theta_m_max": "ASSUMED: atan(2 wrong_x_f_max), likewise",
        "fps": "the frame rate the per-frame figures refer to (the simulator's camera)",
    }
    lines = [
        "# Real-perception error model of the simulator (issue 14; python/wheelchair_vs/sim/perception_error.py,",
        "# docs/perception-error.md).",
        f"# Produced by: {cmd}",
        f"# on {today}, data: {args.data}/yud-indoor (14 images), yud-more (its forward_in_frame images),",
        "# cmu-corridor (2 frames); each photograph as a pseudo-sequence of "
        f"{args.frames} frames (heading wobble +-{args.wobble_deg:g} deg,",
        f"# noise {args.noise:g} DN), fit half = YUD images at even positions sorted by name, check half = odd ones.",
        f"# YUD fit half: {sx['images']} images, static (frame 0) median angular error {sx['static_median_deg']:.2f}"
        f" deg, median |x_f error| {sx['static_abs_x_f_median']:.4f};",
        f"# check half: {sc['images']} images, {sc['static_median_deg']:.2f} deg, {sc['static_abs_x_f_median']:.4f}.",
        "model:",
    ]
    for k, v in model.items():
        lines.append(f"  {k}: {v}".ljust(34) + f"# {c[k]}")
    return "\n".join(lines) + "\n"


def run(args) -> int:
    from .. import WheelchairVsError
    from ..sim.perception_error import ErrorModel

    for sub in ("yud-indoor", "yud-more", "cmu-corridor"):
        if not (args.data / sub / "ground_truth.json").is_file():
            raise WheelchairVsError(f"{args.data / sub / 'ground_truth.json'} not found: point --data at the "
                                    "shared data folder")
    if args.frames < 2:
        raise WheelchairVsError("--frames must be >= 2 (the AR coefficient comes from consecutive frames)")
    res = fit(args.data, args)
    model = model_from(res, args)
    ErrorModel.from_dict(model)  # validates
    text = _yaml(model, res, args)
    if args.json is not None:
        args.json.write_text(json.dumps({k: v for k, v in res.items()}, indent=1, default=float))
    if args.out is not None:
        args.out.write_text(text)
        print(f"wrote {args.out}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="fit-perception-error")
    sub = ap.add_subparsers()
    register(sub)
    args = ap.parse_args(["fit-perception-error"] + list(sys.argv[1:] if argv is None else argv))
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())

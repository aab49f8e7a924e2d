"""``wheelchair-vs eval-perception --data ../shared/data``: the perception chain on real photographs.

Per image, for every set found in --data: YUD indoor and the in-frame images of YUD more: status, forward
vanishing-direction angular error and confidence (accuracy); the out-of-frame images of YUD more (the
camera faces a wall or looks across): status and error (integrity: "ok" with more than 5 degrees of error is
a confident wrong corridor); CMU corridor: floor IoU. Lu et al. 2017 (PyPI ``lu-vp-detect``) side by side
when it is installed. YUD more is reported per half: the checks were tuned on the even positions in name
order (tuning) and not on the odd ones (held-out). Then the confidence curve: confidence bins vs median error.

Any other folder of --data with a ground_truth.json (or --data itself, when it has one) is a set of its own,
reported the same way by what it labels: ``forward_direction_camera`` per image (accuracy in frame, integrity
out of frame; ``forward_in_frame`` computed from the direction when not given) or ``floor_mask`` (floor IoU).
Nothing was tuned on such a set: its rows are held-out.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from . import boundary_hold_option
from ..lsd_baseline import speed_ratio
from ..perception_eval import WRONG_DEG, frame_to_frame


def register(subparsers) -> None:
    p = subparsers.add_parser("eval-perception", help="accuracy of the perception chain on ../shared/data",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, default=Path("../shared/data"),
                   help="folder of sets, each a folder with a ground_truth.json (yud-indoor/, yud-more/, "
                        "cmu-corridor/, and any other labelled alike), or one such set (default ../shared/data)")
    p.add_argument("--scale", type=float, default=None, help="LSD processing scale (default: the pipeline's)")
    p.add_argument("--detector", choices=("lsd", "edlines"), default=None,
                   help="line detector of a full detection (default: the pipeline's)")
    p.add_argument("--no-peer", action="store_true", help="do not run lu-vp-detect even when installed")
    p.add_argument("--no-synthetic", action="store_true", help="skip the rendered sweep of poses")
    p.add_argument("--sequences", action="store_true",
                   help="also turn every in-frame photograph of the vanishing-point sets into a rotation sequence "
                        "(still_sequence.py: the camera panning +-2.5 deg, tilting +-0.7 deg at 15 fps, 30 frames; "
                        "exact, real textures) "
                        "and perceive it with tracking off and on: tracked vs detected frames, error and time")
    p.add_argument("--artifacts", action="store_true",
                   help="with --sequences: give every frame what a video camera adds (still_sequence.CameraArtifacts: "
                        "motion blur over 1/30 s, auto-exposure drift, 2 DN noise, JPEG at quality 75, the "
                        "simulator's camera settings) instead of the exact warp")
    p.add_argument("--upscale", metavar="F", type=float, default=1.0,
                   help="with --sequences: resize every photograph by F (INTER_CUBIC) and its camera with it before "
                        "the sequence, as a camera of F times the resolution would see it (2: 1280x960 frames; the "
                        "pipeline perceives frames wider than its working_width, 640, at that width)")
    p.add_argument("--working-width", metavar="PX", type=int, default=None,
                   help="frames wider are perceived at this width (PerceptionParams.working_width; default the "
                        "pipeline's, 640; 0: every frame at its own size)")
    p.add_argument("--boundary-hold", metavar="GAIN", type=float, default=None,
                   help="boundary hysteresis of a full detection (a chair YAML's camera.boundary_hold; default: "
                        "the pipeline's). It acts between frames only: the rotation sequences (--sequences) show it, "
                        "every still is perceived after a reset")
    p.add_argument("--overlay", type=Path, default=None, help="write the CMU overlays into this folder")
    p.add_argument("--json", action="store_true", help="one JSON document on stdout instead of the table")
    p.set_defaults(func=run)


CONF_BINS = ((0.0, 0.0), (0.0, 0.5), (0.5, 0.7), (0.7, 1.0))  # (lo, hi]; the first: exactly 0 (not valid)


def _summary(errs):
    e = np.asarray(errs, float)
    if e.size == 0:
        return {"n": 0, "median_deg": None, "p90_deg": None, "max_deg": None}
    return {"n": int(e.size), "median_deg": float(np.median(e)), "p90_deg": float(np.percentile(e, 90)),
            "max_deg": float(e.max())}


def _accuracy(rows):
    """In-frame images: how many kept status ok, and the error over those ok."""
    ok = [r.error_deg for r in rows if r.status == "ok"]
    return {"images": len(rows), "ok": len(ok), **_summary(ok),
            "wrong_ok": sum(r.wrong_ok for r in rows)}


def _integrity(rows, peer_by):
    out = {"images": len(rows), "ok": sum(r.status == "ok" for r in rows),
           "wrong_ok": sum(r.wrong_ok for r in rows)}
    if peer_by:
        out["peer_forward_wrong"] = sum(peer_by[r.image][2] > 5.0 for r in rows if r.image in peer_by)
    return out


def confidence_curve(rows):
    """Confidence bins vs error of the YUD rows (every image: a not-valid frame has confidence 0)."""
    out = []
    for lo, hi in CONF_BINS:
        sel = [r for r in rows if (r.confidence == 0.0 if hi == 0.0 else lo < r.confidence <= hi)]
        errs = [r.error_deg for r in sel]
        out.append({"bin": [lo, hi], "images": len(sel),
                    "median_deg": float(np.median(errs)) if errs else None,
                    "wrong_share": float(np.mean([e > 5.0 for e in errs])) if errs else None})
    return out


def sequence_summary(frames) -> dict:
    """Rotation sequences: the frames left ok (what the law acts on), tracked and detected apart."""
    from collections import Counter

    ok = [f for f in frames if f.status == "ok"]

    def part(sel):
        e = [f.error_deg for f in sel]
        return {**_summary(e), "wrong_ok": sum(x > WRONG_DEG for x in e),
                "median_ms": float(np.median([f.ms for f in sel])) if sel else None}

    return {"images": len({f.image for f in frames}), "frames": len(frames), "ok": len(ok),
            "ok_all": part(ok), "tracked": part([f for f in ok if f.tracked]),
            "detected": part([f for f in ok if not f.tracked]),
            "median_ms_every_frame": float(np.median([f.ms for f in frames])) if frames else None,
            "track_loss": dict(Counter(f.track_loss for f in frames if f.tracking)),
            "stability": frame_to_frame(frames),
            # Which photographs the confident wrong frames come from (ok, > 5 deg), most first.
            "wrong_by_image": dict(Counter(f.image for f in ok if f.error_deg > WRONG_DEG).most_common())}


def _lsd_median(frames):
    t = [f.lsd_ms for f in frames if np.isfinite(f.lsd_ms)]
    return float(np.median(t)) if t else None


def sequence_speed(by_set: dict) -> dict:
    """Tracking on, per set of photographs and all: the median whole step over every frame against OpenCV's LSD
    alone on the same frames (issue 13's target: <= 3 ms, <= 0.15 of LSD alone)."""
    out = {}
    for name, frames in list(by_set.items()) + [("all", [f for fr in by_set.values() for f in fr])]:
        step, lsd = (float(np.median([f.ms for f in frames])) if frames else None), _lsd_median(frames)
        out[name] = {"frames": len(frames), "tracked": sum(f.tracked for f in frames), "median_ms_every_frame": step,
                     "lsd_alone_median_ms": lsd, "ratio": speed_ratio([f.ms for f in frames], [f.lsd_ms for f in frames])}
    return out


def print_sequences(s: dict) -> None:
    on = s["on"]
    a = s.get("artifacts")
    frames = "exact frames" if not a else (
        f"camera artifacts: blur of {a['sub_poses']} poses over {1e3 * a['exposure_s']:.0f} ms, exposure "
        f"+-{100 * a['exposure_drift']:.0f} %, noise {a['noise_dn']:g} DN, JPEG {a['jpeg_quality']}")
    if s.get("boundary_hold"):
        frames += f"; boundary hold {s['boundary_hold']:g}"
    if s.get("upscale", 1.0) != 1.0:
        frames += f"; photographs upscaled x{s['upscale']:g}"
    print(f"Rotation sequences ({on['images']} in-frame photographs x 30 frames: pan +-2.5 deg, tilt +-0.7 deg, "
          f"15 fps, {frames}; error of the frames left ok, deg; > 5 deg counted)")
    for mode in ("off", "on"):
        m = s[mode]
        parts = [("ok", m["ok_all"])] + ([("tracked", m["tracked"]), ("detected", m["detected"])] if mode == "on" else [])
        cells = [f"{name} {p['n']}: {_fmt(p['median_deg'], '.2f')} / {_fmt(p['p90_deg'], '.2f')}, > 5: {p['wrong_ok']}, "
                 f"{_fmt(p['median_ms'], '.1f')} ms" for name, p in parts]
        print(f"  tracking {mode:<3} {m['ok']}/{m['frames']} ok | " + " | ".join(cells)
              + f" | every frame {_fmt(m['median_ms_every_frame'], '.1f')} ms median")
        if m.get("wrong_by_image"):
            print(f"  tracking {mode:<3} ok but > 5 deg, by photograph: "
                  + ", ".join(f"{n} {k}" for n, k in m["wrong_by_image"].items()))
    for mode in ("off", "on"):
        st = s[mode]["stability"]
        j = st["theta_m_jump_deg"] or {}
        print(f"  tracking {mode:<3} frame to frame: |d theta_m| median {_fmt(j.get('median'), '.2f')}, p90 "
              f"{_fmt(j.get('p90'), '.2f')} deg, > {st['threshold_deg']:g} deg in {st['theta_m_jumps_over']} of "
              f"{st['theta_m_pairs']} pairs of ok frames; a boundary's angle changed > {st['threshold_deg']:g} deg in "
              f"{st['boundary_changes_over']} of {st['boundary_pairs']} pairs")
        jb = st.get("theta_m_both_jump_deg") or {}
        print(f"  tracking {mode:<3} frame to frame, both boundaries in both frames: |d theta_m| median "
              f"{_fmt(jb.get('median'), '.2f')}, p90 {_fmt(jb.get('p90'), '.2f')} deg, > {st['threshold_deg']:g} deg in "
              f"{st.get('theta_m_both_jumps_over', 0)} of {st.get('theta_m_both_pairs', 0)} pairs")
    print("  track loss (on): " + ", ".join(f"{k} {v}" for k, v in sorted(on["track_loss"].items(), key=lambda kv: -kv[1])))
    for name, m in s.get("speed_on", {}).items():
        print(f"  tracking on, {name}: every frame {_fmt(m['median_ms_every_frame'], '.2f')} ms median "
              f"({m['tracked']} of {m['frames']} frames tracked), OpenCV LSD alone on the same frames "
              f"{_fmt(m['lsd_alone_median_ms'], '.2f')} ms: ratio {_fmt(m['ratio'], '.3f')} "
              "(target <= 3 ms, <= 0.15)")


def _row_json(r, peer_by):
    d = {"image": r.image, "status": r.status, "error_deg": r.error_deg, "confidence": r.confidence,
         "ms": r.ms, "vp_px": list(r.detected_px) if r.detected_px else None, "truth_px": list(r.truth_px) if r.truth_px else None,
         "in_frame": r.in_frame, "half": r.half, "message": r.message}
    if r.image in peer_by:
        e, ms, fe = peer_by[r.image]
        d["peer_lu2017"] = {"closest_error_deg": e, "forward_error_deg": fe, "ms": ms}
    return d


def _cmu_json(r):
    return {"image": r.image, "iou": r.iou, "iou_without_floor_end": r.iou_no_end, "left": r.left, "right": r.right,
            "floor_end_v": r.floor_end_v, "status": r.status, "ms": r.ms}


def _print_floor(title, rows):
    print(f"{title} ({len(rows)} images): floor IoU below the vanishing point "
          "(floor = boundaries + image bottom + detected far end; in brackets without the far end)")
    for r in rows:
        sides = "both boundaries" if r.left and r.right else ("left only" if r.left else
                                                              ("right only" if r.right else "no boundary"))
        end = "no far end" if r.floor_end_v is None else f"far end at row {r.floor_end_v:.0f}"
        print(f"  {r.image:<14} IoU {r.iou:.3f} ({r.iou_no_end:.3f})  ({sides}, {end}, status {r.status}, "
              f"{r.ms:.1f} ms)")
    both = [r.iou for r in rows if r.left and r.right]
    if both:
        print(f"  both sides visible: mean IoU {np.mean(both):.3f} (target >= 0.85)")
    if rows:
        print(f"  every image: min IoU {min(r.iou for r in rows):.3f} (target >= 0.90 on every frame)")


def _print_peer_on(rows, pb):
    """The peer's forward error on the ok ones of `rows` and on all of them."""
    same = _summary([pb[r.image][2] for r in rows if r.status == "ok" and r.image in pb])
    alls = _summary([pb[r.image][2] for r in rows if r.image in pb])
    print(f"  Lu2017 forward, the same ok images: median {_fmt(same['median_deg'], '.2f')}, p90 "
          f"{_fmt(same['p90_deg'], '.2f')} deg; all {alls['n']}: median {_fmt(alls['median_deg'], '.2f')}, "
          f"p90 {_fmt(alls['p90_deg'], '.2f')} deg")


def _integrity_line(prefix, g, peer_ok) -> str:
    """Out-of-frame images: the confident wrong corridors, the ok ones, the peer's wrong forward directions."""
    line = (f"{prefix}ok but wrong {g['wrong_ok']}/{g['images']} ({100.0 * g['wrong_ok'] / max(1, g['images']):.0f} %), "
            f"ok {g['ok']}")
    if peer_ok:
        line += f"; Lu2017 forward > 5 deg: {g['peer_forward_wrong']}/{g['images']}"
    return line


def _fmt(v, spec="7.2f"):
    return format(v, spec) if v is not None else format("-", ">" + spec.split(".")[0])


def _print_rows(title, rows, peer_by, integrity=False):
    print(title)
    head = f"  {'image':<14} {'half':<8} {'status':<19} {'error':>7} {'conf':>5} {'ms':>6}"
    if peer_by:
        head += f" | {'Lu fwd':>7} {'Lu best':>7} {'ms':>6}"
    print(head)
    for r in rows:
        line = f"  {r.image:<14} {r.half:<8} {r.status:<19} {r.error_deg:7.2f} {r.confidence:5.2f} {r.ms:6.1f}"
        if peer_by:
            e, ms, fe = peer_by.get(r.image, (float("nan"),) * 3)
            line += f" | {fe:7.2f} {e:7.2f} {ms:6.1f}"
        if integrity and r.wrong_ok:
            line += "  <- ok but wrong"
        print(line)


def run(args) -> int:
    from .. import PerceptionParams, WheelchairVsError
    from .. import perception_eval as ev

    import cv2

    from .. import set_num_threads
    from ..still_sequence import CameraArtifacts

    if args.artifacts and not args.sequences:
        raise WheelchairVsError("--artifacts changes the rotation sequences: give it with --sequences")
    if args.upscale != 1.0 and not args.sequences:
        raise WheelchairVsError("--upscale changes the rotation sequences: give it with --sequences")
    hold = boundary_hold_option(args.boundary_hold)
    # One thread (the core's OpenCV and the cv2 module's, which the peer uses), as bench: the times compare.
    set_num_threads(1)
    cv2.setNumThreads(1)
    data = args.data
    sets = ev.find_sets(data)
    kinds = {}
    for d in sets:
        try:
            kinds[d] = ev.set_kind(d)
        except WheelchairVsError as exc:  # one malformed set does not hide the others
            print(f"wheelchair-vs eval-perception: warning: skipped {d}: {exc}", file=sys.stderr)
    if not kinds:
        raise WheelchairVsError(f"no set with a ground_truth.json under {data} (yud-indoor/, yud-more/, "
                                "cmu-corridor/ or any folder labelled alike): point --data at the shared data folder "
                                "or at one set")
    by_name = {d.name: d for d in kinds}
    for name, kind in ev.KNOWN_SETS.items():
        if name in by_name and kinds[by_name[name]] != kind:
            raise WheelchairVsError(f"{name}/ must label "
                                    + ("forward_direction_camera" if kind == ev.VP_SET else "floor_mask"))
    yud, more, cmu = by_name.get("yud-indoor"), by_name.get("yud-more"), by_name.get("cmu-corridor")
    # Sets nobody tuned on: every row held-out.
    other_vp = [d for d, k in kinds.items() if k == ev.VP_SET and d.name not in ev.KNOWN_SETS]
    other_floor = [d for d, k in kinds.items() if k == ev.FLOOR_SET and d.name not in ev.KNOWN_SETS]
    vp_sets = [d for d in (yud, more) if d is not None] + other_vp
    overrides = {k: v for k, v in (("processing_scale", args.scale), ("line_detector", args.detector),
                                   ("boundary_hold_gain", hold), ("working_width", args.working_width))
                 if v is not None}
    perception = (lambda: PerceptionParams(**overrides)) if overrides else (lambda: None)
    yrows = ev.evaluate_yud(yud, perception()) if yud is not None else []
    mrows = ev.evaluate_yud(more, perception(), halves=True) if more is not None else []
    xrows = {d.name: ev.evaluate_yud(d, perception(), label="held-out") for d in other_vp}
    crows = ev.evaluate_cmu(cmu, perception(), args.overlay) if cmu is not None else []
    xcrows = {d.name: ev.evaluate_cmu(d, perception(), None if args.overlay is None else args.overlay / d.name)
              for d in other_floor}
    peer_by = {}
    peer_ok = False
    if not args.no_peer:
        for d in vp_sets:
            p = ev.evaluate_peer_yud(d)
            if p is not None:
                peer_ok = True
                peer_by.update({n: (e, ms, fe) for n, e, ms, fe in p})
    srows = None if args.no_synthetic else ev.evaluate_synthetic(perception=perception())
    seq = None
    if args.sequences:
        # Tracking on also times OpenCV's LSD alone on each frame (the same frames, the same run).
        art = CameraArtifacts() if args.artifacts else None
        seq_sets = {mode: {d.name: ev.evaluate_sequences(d, mode == "on", perception(), lsd_baseline=mode == "on",
                                                         artifacts=art, upscale=args.upscale)
                           for d in vp_sets} for mode in ("off", "on")}
        seq = {mode: [f for frames in sets.values() for f in frames] for mode, sets in seq_sets.items()}
        seq_out = {mode: [f for d in vp_sets
                          for f in ev.evaluate_sequences(d, mode == "on", perception(), in_frame_only=False,
                                                         out_of_frame_only=True, artifacts=art, upscale=args.upscale)]
                   for mode in ("off", "on")}
    m_in = [r for r in mrows if r.in_frame]
    m_out = [r for r in mrows if not r.in_frame]
    halves = ("tuning", "held-out")
    every_vp = yrows + mrows + [r for rows in xrows.values() for r in rows]
    all_ms = [r.ms for r in every_vp]
    out = {
        "yud": {"images": [_row_json(r, peer_by) for r in yrows], **_accuracy(yrows),
                "median_ms": float(np.median([r.ms for r in yrows])) if yrows else None,
                "target": {"median_deg": 1.0, "p90_deg": 2.5}},
        "yud_more": {
            "halves": "images sorted by name: even positions tuning, odd positions held-out",
            "images": [_row_json(r, peer_by) for r in mrows],
            "in_frame": {h: _accuracy([r for r in m_in if r.half == h]) for h in halves} | {"all": _accuracy(m_in)},
            "out_of_frame": {h: _integrity([r for r in m_out if r.half == h], peer_by) for h in halves}
            | {"all": _integrity(m_out, peer_by)},
            "target_out_of_frame_wrong_ok_share": 0.05},
        # The issue-13 target is on every in-frame image of both YUD sets together (yud-indoor + yud-more's).
        "in_frame_all": {**_accuracy(yrows + m_in), "target": {"median_deg": 0.6, "p90_deg": 1.5}},
        "sets": {**{name: {"kind": ev.VP_SET, "images": [_row_json(r, peer_by) for r in rows],
                           "in_frame": _accuracy([r for r in rows if r.in_frame]),
                           "out_of_frame": _integrity([r for r in rows if not r.in_frame], peer_by)}
                    for name, rows in xrows.items()},
                 **{name: {"kind": ev.FLOOR_SET, "images": [_cmu_json(r) for r in rows]}
                    for name, rows in xcrows.items()}},
        "in_frame_every_set": _accuracy([r for r in every_vp if r.in_frame]),
        "confidence_curve": {h: confidence_curve([r for r in every_vp if r.half == h]) for h in halves}
        | {"all": confidence_curve(every_vp)},
        "median_ms": float(np.median(all_ms)) if all_ms else None,
        "cmu": {"images": [_cmu_json(r) for r in crows],
                "target_iou_both_sides": 0.85},
        "synthetic": None if srows is None else {
            "poses": [{"y_m": r.y_m, "yaw_rad": r.yaw_rad, "valid": r.valid, "x_f_error": r.x_f_error,
                       "theta_m_error_rad": r.theta_m_error} for r in srows]},
        "sequences": None if seq is None else {**{mode: sequence_summary(frames) for mode, frames in seq.items()},
                                               "speed_on": sequence_speed(seq_sets["on"]),
                                               "artifacts": None if art is None else dataclasses.asdict(art),
                                               "boundary_hold": PerceptionParams(**overrides).boundary_hold_gain,
                                               "upscale": args.upscale},
        "sequences_out_of_frame": None if seq is None else {mode: sequence_summary(frames)
                                                            for mode, frames in seq_out.items()},
        "peer_lu2017": None if not peer_ok else {
            "forward": "the one of its three orthogonal directions closest to the optical axis",
            "yud": _summary([peer_by[r.image][2] for r in yrows if r.image in peer_by]),
            "median_ms": float(np.median([v[1] for v in peer_by.values()]))},
    }
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        print()
        return 0
    pb = peer_by if peer_ok else {}
    peer_note = ("Lu fwd: error of the peer's direction closest to the optical axis (what it would follow); "
                 "Lu best: its closest direction to the truth" if peer_ok else
                 ("Lu2017: skipped (--no-peer)" if args.no_peer else
                  "Lu2017: not installed (pip install lu-vp-detect to run it side by side)"))

    def acc_line(name, a):
        med = "-" if a["median_deg"] is None else f"{a['median_deg']:.2f}"
        p90 = "-" if a["p90_deg"] is None else f"{a['p90_deg']:.2f}"
        return (f"  {name}: {a['ok']}/{a['images']} ok; error of the ok ones median {med}, p90 {p90} deg; "
                f"ok but > 5 deg: {a['wrong_ok']}")

    if yrows:
        _print_rows(f"YUD indoor ({len(yrows)} images, forward in frame): accuracy, angular error [deg]", yrows, pb)
        print(acc_line("ours", out["yud"]) + f"; median {out['yud']['median_ms']:.1f} ms/image "
              "(target: median <= 1.0, p90 <= 2.5)")
        if peer_ok:
            s = out["peer_lu2017"]["yud"]
            print(f"  Lu2017 forward: median {s['median_deg']:.2f}, p90 {s['p90_deg']:.2f} deg (always answers)")
    if mrows:
        _print_rows(f"YUD more, forward in frame ({len(m_in)} images): accuracy, angular error [deg]", m_in, pb)
        for h in halves + ("all",):
            print(acc_line(h, out["yud_more"]["in_frame"][h]))
        if peer_ok:
            for h in halves:
                s = _summary([pb[r.image][2] for r in m_in if r.half == h and r.image in pb])
                print(f"  Lu2017 forward, {h}: median {s['median_deg']:.2f}, p90 {s['p90_deg']:.2f} deg")
        if yrows:
            every = yrows + m_in
            print(acc_line(f"all {len(every)} in-frame (yud-indoor + yud-more)", out["in_frame_all"])
                  + " (target: median <= 0.6, p90 <= 1.5, better than the peer)")
            if peer_ok:
                _print_peer_on(every, pb)
        _print_rows(f"YUD more, forward OUT of frame ({len(m_out)} images): integrity (ok with > 5 deg = a "
                    "confident wrong corridor)", m_out, pb, integrity=True)
        for h in halves + ("all",):
            print(_integrity_line(f"  {h}: ", out["yud_more"]["out_of_frame"][h], peer_ok))
        print("  target: ok but wrong in at most 5 % of the out-of-frame images")
    for name, rows in xrows.items():
        s_in, s_out = [r for r in rows if r.in_frame], [r for r in rows if not r.in_frame]
        o = out["sets"][name]
        if s_in:
            _print_rows(f"{name} (not tuned on), forward in frame ({len(s_in)} images): accuracy, angular error [deg]",
                        s_in, pb)
            print(acc_line("ours", o["in_frame"]))
            if peer_ok:
                _print_peer_on(s_in, pb)
        if s_out:
            _print_rows(f"{name} (not tuned on), forward OUT of frame ({len(s_out)} images): integrity", s_out, pb,
                        integrity=True)
            print(_integrity_line("  ", o["out_of_frame"], peer_ok) + " (target: at most 5 %)")
    if xrows:
        print(acc_line(f"every set, in frame ({out['in_frame_every_set']['images']} images)", out["in_frame_every_set"]))
    print(f"  {peer_note}")
    if every_vp:
        print("Confidence curve (every vanishing-point set; not valid = confidence 0): bin, images, median error "
              "[deg], share > 5 deg")
        for h in halves:
            cells = []
            for b in out["confidence_curve"][h]:
                lo, hi = b["bin"]
                name = "0 (not valid)" if hi == 0.0 else f"({lo:.1f}, {hi:.1f}]"
                med = "-" if b["median_deg"] is None else f"{b['median_deg']:.2f}"
                ws = "-" if b["wrong_share"] is None else f"{100 * b['wrong_share']:.0f} %"
                cells.append(f"{name}: {b['images']}, {med}, {ws}")
            print(f"  {h:<8} " + " | ".join(cells))
    if crows:
        _print_floor("CMU corridor", crows)
    for name, rows in xcrows.items():
        _print_floor(f"{name} (floor set, not tuned on)", rows)
    if srows is None:
        print("Synthetic sweep: skipped or simulator not available")
    else:
        ok = [r for r in srows if r.valid]
        ex = np.array([r.x_f_error for r in ok]) if ok else np.array([np.nan])
        et = np.array([r.theta_m_error for r in ok]) if ok else np.array([np.nan])
        ys = sorted({r.y_m for r in srows})
        yaws = sorted({r.yaw_rad for r in srows})
        print(f"Synthetic sweep (simulator renderer, distorted lens, noise, a walker; lateral {ys} m x heading "
              f"{yaws} rad): {len(ok)}/{len(srows)} valid")
        print(f"  |x_f error|     median {np.median(ex):.4f}, p90 {np.percentile(ex, 90):.4f}, max {ex.max():.4f}")
        print(f"  |theta_m error| median {np.median(et):.4f}, p90 {np.percentile(et, 90):.4f}, "
              f"max {et.max():.4f} rad")
    if seq is not None:
        print_sequences(out["sequences"])
        half = {r.image: r.half for r in every_vp}
        for mode, m in out["sequences_out_of_frame"].items():
            if m["frames"]:
                w, by = m["ok_all"]["wrong_ok"], m["wrong_by_image"]
                names = ", ".join(f"{n} {k} ({half.get(n, '?')})" for n, k in by.items())
                print(f"  out of frame ({m['images']} photographs), tracking {mode}: {m['ok']}/{m['frames']} "
                      f"frames ok, {w} of them ok but > 5 deg (from {len(by)} photographs{': ' + names if by else ''})")
    if all_ms:
        print(f"Time: median {out['median_ms']:.1f} ms/image ({len(all_ms)} photographs of the vanishing-point sets, ours)"
              + (f"; Lu2017 {out['peer_lu2017']['median_ms']:.1f} ms/image" if peer_ok else ""))
    return 0

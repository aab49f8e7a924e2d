"""``wheelchair-vs eval-perception --data ../shared/data``: the perception chain on real photographs.

YUD indoor: forward vanishing-direction angular error (median, 90th percentile, per image), with Lu et al.
2017 (PyPI ``lu-vp-detect``) side by side when it is installed. CMU corridor: floor IoU per image.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np


def register(subparsers) -> None:
    p = subparsers.add_parser("eval-perception", help="accuracy of the perception chain on ../shared/data",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, default=Path("../shared/data"),
                   help="folder holding yud-indoor/ and cmu-corridor/ (default ../shared/data)")
    p.add_argument("--scale", type=float, default=None, help="LSD processing scale (default: the pipeline's)")
    p.add_argument("--no-peer", action="store_true", help="do not run lu-vp-detect even when installed")
    p.add_argument("--no-synthetic", action="store_true", help="skip the rendered sweep of poses")
    p.add_argument("--overlay", type=Path, default=None, help="write the CMU overlays into this folder")
    p.add_argument("--json", action="store_true", help="one JSON document on stdout instead of the table")
    p.set_defaults(func=run)


def _summary(errs):
    e = np.asarray(errs, float)
    return {"median_deg": float(np.median(e)), "p90_deg": float(np.percentile(e, 90)), "max_deg": float(e.max())}


def run(args) -> int:
    from .. import PerceptionParams, WheelchairVsError
    from .. import perception_eval as ev

    data = args.data
    yud, cmu = data / "yud-indoor", data / "cmu-corridor"
    for d in (yud, cmu):
        if not (d / "ground_truth.json").is_file():
            raise WheelchairVsError(f"{d / 'ground_truth.json'} not found: point --data at the shared data folder")
    perception = PerceptionParams(processing_scale=args.scale) if args.scale is not None else None
    yrows = ev.evaluate_yud(yud, perception)
    crows = ev.evaluate_cmu(cmu, perception, args.overlay)
    peer = None if args.no_peer else ev.evaluate_peer_yud(yud)
    srows = None if args.no_synthetic else ev.evaluate_synthetic(perception=perception)
    ysum = _summary([r.error_deg for r in yrows])
    out = {
        "yud": {"images": [{"image": r.image, "error_deg": r.error_deg, "ms": r.ms,
                            "vp_px": list(r.detected_px) if r.detected_px else None,
                            "truth_px": list(r.truth_px)} for r in yrows],
                **ysum, "median_ms": float(np.median([r.ms for r in yrows])),
                "target": {"median_deg": 1.0, "p90_deg": 2.5}},
        "cmu": {"images": [{"image": r.image, "iou": r.iou, "iou_without_floor_end": r.iou_no_end, "left": r.left,
                            "right": r.right, "floor_end_v": r.floor_end_v, "ms": r.ms}
                           for r in crows],
                "target_iou_both_sides": 0.85},
        "synthetic": None if srows is None else {
            "poses": [{"y_m": r.y_m, "yaw_rad": r.yaw_rad, "valid": r.valid, "x_f_error": r.x_f_error,
                       "theta_m_error_rad": r.theta_m_error} for r in srows]},
        "peer_lu2017": None if peer is None else {
            "images": [{"image": n, "error_deg": e, "ms": ms} for n, e, ms in peer],
            **_summary([e for _, e, _ in peer]), "median_ms": float(np.median([ms for _, _, ms in peer]))},
    }
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        print()
        return 0
    peer_by = {n: (e, ms) for n, e, ms in (peer or [])}
    print(f"YUD indoor ({len(yrows)} images): forward vanishing direction, angular error [deg]")
    print(f"  {'image':<14} {'ours':>7} {'ms':>7}" + (f" {'Lu2017':>8} {'ms':>7}" if peer else ""))
    for r in yrows:
        line = f"  {r.image:<14} {r.error_deg:7.2f} {r.ms:7.1f}"
        if peer:
            e, ms = peer_by.get(r.image, (float('nan'), float('nan')))
            line += f" {e:8.2f} {ms:7.1f}"
        print(line)
    print(f"  ours:   median {ysum['median_deg']:.2f}, p90 {ysum['p90_deg']:.2f}, max {ysum['max_deg']:.2f} deg, "
          f"median {out['yud']['median_ms']:.1f} ms/image (target: median <= 1.0, p90 <= 2.5)")
    if peer:
        ps = out["peer_lu2017"]
        print(f"  Lu2017: median {ps['median_deg']:.2f}, p90 {ps['p90_deg']:.2f}, max {ps['max_deg']:.2f} deg, "
              f"median {ps['median_ms']:.1f} ms/image (closest of its 3 directions)")
    elif args.no_peer:
        print("  Lu2017: skipped (--no-peer)")
    else:
        print("  Lu2017: not installed (pip install lu-vp-detect to run it side by side)")
    print(f"CMU corridor ({len(crows)} images): floor IoU below the vanishing point "
          "(floor = boundaries + image bottom + detected far end; in brackets without the far end)")
    for r in crows:
        sides = "both boundaries" if r.left and r.right else ("left only" if r.left else
                                                              ("right only" if r.right else "no boundary"))
        end = "no far end" if r.floor_end_v is None else f"far end at row {r.floor_end_v:.0f}"
        print(f"  {r.image:<14} IoU {r.iou:.3f} ({r.iou_no_end:.3f})  ({sides}, {end}, {r.ms:.1f} ms)")
    both = [r.iou for r in crows if r.left and r.right]
    if both:
        print(f"  both sides visible: mean IoU {np.mean(both):.3f} (target >= 0.85)")
    if srows is None:
        print("Synthetic sweep: simulator not available")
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
    return 0

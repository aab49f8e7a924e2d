"""Integrity before accuracy: the perception reports a status other than "ok" (features not valid, no
motion) when what it sees is not a corridor ahead to follow, and stays "ok" and accurate on the corridors.

Real photographs: yud-more's out-of-frame images (the camera faces a wall or looks across: at most 5 % may be
"ok" with more than 5 degrees of error), its in-frame ones and yud-indoor (kept ok and accurate), the CMU
frames (floor IoU). Rendered scenes: the camera turned past its field of view, a corridor of another width
than the known one. The checks were tuned on yud-indoor and the even names of yud-more; the odd names are
held out and asserted separately.
"""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from wheelchair_vs import Camera, ControlParams, PerceptionParams, Pipeline
from wheelchair_vs import perception_eval as ev
from corridor_scene import Scene, render, shared_data

CAM = Camera.from_fov(640, 480, math.radians(85.0))


@pytest.fixture(scope="module")
def more_rows():
    return ev.evaluate_yud(shared_data("yud-more"), halves=True)


@pytest.fixture(scope="module")
def indoor_rows():
    return ev.evaluate_yud(shared_data("yud-indoor"))


# --- real photographs -------------------------------------------------------------------------------------

@pytest.mark.parametrize("half", ["tuning", "held-out"])
def test_out_of_frame_photographs_are_rarely_a_confident_wrong_corridor(more_rows, half):
    out = [r for r in more_rows if not r.in_frame and r.half == half]
    assert len(out) >= 19
    wrong = [f"{r.image} ({r.error_deg:.1f} deg)" for r in out if r.wrong_ok]
    # 5 % of the 40 out-of-frame images is 2; per half at most 1 (before the checks: 26 of 40).
    assert len(wrong) <= 1, wrong


def test_out_of_frame_share_of_confident_wrong_corridors_meets_the_target(more_rows):
    out = [r for r in more_rows if not r.in_frame]
    assert len(out) == 40
    assert sum(r.wrong_ok for r in out) / len(out) <= 0.05


def test_a_camera_facing_a_wall_says_why(more_rows):
    # P1080055: the forward direction is 43 deg to the left; the old vote took the lateral one (87 deg off).
    r = {r.image: r for r in more_rows}["P1080055.jpg"]
    assert r.status == "not_a_corridor"
    assert "outside the view" in r.message and "features not valid" in r.message
    assert r.confidence == 0.0


def test_a_vanishing_point_off_the_scenes_forward_direction_is_not_a_corridor(more_rows):
    # P1080084: the vote's peak is 58 deg off; the scene's forward axis, in view, disagrees with it.
    r = {r.image: r for r in more_rows}["P1080084.jpg"]
    assert r.status == "not_a_corridor"
    assert "from the scene's forward direction" in r.message


def test_yud_indoor_corridors_stay_ok_and_accurate(indoor_rows):
    assert len(indoor_rows) == 14
    assert all(r.status == "ok" for r in indoor_rows), [(r.image, r.message) for r in indoor_rows
                                                         if r.status != "ok"]
    errs = np.array([r.error_deg for r in indoor_rows])
    assert np.median(errs) <= 1.0 and np.percentile(errs, 90) <= 2.5
    assert all(r.confidence > 0.3 for r in indoor_rows)


@pytest.mark.parametrize("half,min_ok", [("tuning", 7), ("held-out", 5)])
def test_in_frame_photographs_of_yud_more_stay_mostly_ok_and_accurate(more_rows, half, min_ok):
    rows = [r for r in more_rows if r.in_frame and r.half == half]
    ok = [r for r in rows if r.status == "ok"]
    # Measured: tuning 7 of 10 (P1080015 no_boundary, P1080020 not_a_corridor, P1020871 not_a_corridor since
    # 2026-12-23: outdoor stairs whose best Manhattan frame has a rival with 95 % of its vote), held-out 5 of 7
    # (P1080084 not_a_corridor; P1020856, ok at 5.8 deg before the Manhattan frame and the segment re-fit, is
    # now no_vanishing_point).
    assert len(ok) >= min_ok, [(r.image, r.status) for r in rows]
    assert np.median([r.error_deg for r in ok]) <= 1.5
    assert sum(r.error_deg > 6.0 for r in ok) == 0


def test_a_scene_with_two_manhattan_frames_voted_alike_is_ambiguous_not_a_corridor(more_rows):
    # P1020871 (tuning, outdoor stairs): its best frame was right by a hair (1.2 deg), a frame more than 30 deg
    # away had 95 % of its vote. It is refused, and the reason says so.
    r = {r.image: r for r in more_rows}["P1020871.jpg"]
    assert r.status == "not_a_corridor"
    assert "ambiguous" in r.message, r.message


def test_a_building_corner_seen_diagonally_is_not_followed_through_a_rotation_sequence():
    # yud-more P1040779 (tuning, out of frame): a school's two façades at about 45 deg either side, a tree
    # between. The still is refused (forward out of view), but the camera panning +-2.5 deg at a 1.15 zoom
    # found a frame in the tree's branches: 25 of 30 frames ok at 58 deg off before the ambiguity rule (the
    # façades' frame voted nearly as much). Now at most 2 (measured: 1), and the refusals name the ambiguity
    # (measured: 28).
    root = shared_data("yud-more")
    doc = json.loads((root / "ground_truth.json").read_text())
    item = next(i for i in doc["images"] if i["image"] == "P1040779.jpg")
    seq, vcam = ev.photo_sequence(root, item, Camera.from_dict(doc), n_frames=30)
    pipe = Pipeline(vcam, ControlParams.paper_defaults(), ev.yud_perception(PerceptionParams(tracking=False)))
    wrong, ambiguous = 0, 0
    for k, frame in enumerate(seq.frames):
        res = pipe.perceive(frame, k / seq.fps)
        err = ev.sequence_error_deg(seq, vcam, k, item, res.features.measured_vp_px)
        wrong += res.status == "ok" and err > ev.WRONG_DEG
        ambiguous += "ambiguous" in res.message
        assert res.features.frame_rival is None or 0.0 <= res.features.frame_rival <= 1.0
    assert wrong <= 2, wrong
    assert ambiguous >= 20, ambiguous
    # The rule off (max_rival_ratio 1: no frame outscores the best): the wrong corridor comes back.
    p = ev.yud_perception(PerceptionParams(tracking=False))
    p.max_rival_ratio = 1.0
    pipe = Pipeline(vcam, ControlParams.paper_defaults(), p)
    back = sum(pipe.perceive(f, k / seq.fps).status == "ok" for k, f in enumerate(seq.frames))
    assert back >= 20, back


def test_cmu_floor_iou_is_kept_whatever_the_status():
    rows = {r.image: r for r in ev.evaluate_cmu(shared_data("cmu-corridor"))}
    assert rows["rgb_0115.png"].iou >= 0.90
    assert rows["rgb_0185.png"].iou >= 0.85  # 0.875 before the checks too


def test_confidence_separates_the_valid_readings_on_both_halves(more_rows, indoor_rows):
    # Since the Manhattan frame and the segment re-fit (docs/perception-integrity.md), every valid reading is
    # within 2 deg but one (P1040823, 4.1 deg, confidence 0.63): the confidence no longer ranks these small
    # errors (tuning half: median 0.66 deg above 0.7 against 0.50 deg below), so what is checked is that the
    # top bin holds no wrong reading and that valid readings are far better than not-valid ones.
    for half in ("tuning", "held-out"):
        rows = [r for r in indoor_rows + more_rows if r.half == half]
        valid = [r for r in rows if r.confidence > 0]
        invalid = [r for r in rows if r.confidence == 0]
        hi = [r.error_deg for r in valid if r.confidence > 0.7]
        lo = [r.error_deg for r in valid if r.confidence <= 0.7]
        assert hi and lo and invalid
        assert max(hi) <= ev.WRONG_DEG, half
        assert np.median(lo) < np.median([r.error_deg for r in invalid]), half


def test_halves_alternate_in_name_order():
    h = ev.yud_more_half(["b.jpg", "a.jpg", "d.jpg", "c.jpg"])
    assert h == {"a.jpg": "tuning", "b.jpg": "held-out", "c.jpg": "tuning", "d.jpg": "held-out"}


def test_detect_json_reports_status_and_confidence_of_a_wall():
    more = shared_data("yud-more")
    p = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "detect", "--camera",
                        str(more / "ground_truth.json"), "--json", str(more / "P1080055.jpg")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["status"] == "not_a_corridor" and out["confidence"] == 0.0
    assert "outside the view" in out["message"]


# --- rendered scenes --------------------------------------------------------------------------------------

def _pipe(width_m=1.8, **perception):
    c = ControlParams.paper_defaults()
    c.corridor_width = width_m
    return Pipeline(CAM, c, PerceptionParams(**perception) if perception else None)


@pytest.mark.parametrize("yaw", [-0.3, 0.0, 0.25])
def test_a_rendered_corridor_ahead_passes(yaw):
    res = _pipe().step(render(CAM, Scene(yaw=yaw)), t=0.0, u_op=0.3, omega_op=0.0)
    assert res.status == "ok", res.message
    f = res.features
    assert f.check == "passed" and f.check_reason == ""
    assert math.degrees(f.forward_agreement_rad) < 1.0
    assert 0.5 < f.confidence <= 1.0


def test_turned_past_the_field_of_view_stops_with_not_a_corridor():
    res = _pipe().step(render(CAM, Scene(d_left=0.5, d_right=1.3, yaw=-0.85)), t=0.0, u_op=0.5, omega_op=0.2)
    assert res.status == "not_a_corridor", res.message
    assert not res.features.valid and res.features.confidence == 0.0
    assert res.u == 0.0 and res.omega == 0.0
    f = res.features
    assert f.vp_px is None and not f.valid_vp  # not a corridor's vanishing point...
    assert f.measured_vp_px is not None and f.measured_vp_px[0] > CAM.width  # ...but shown where it was measured


def test_a_corridor_wider_than_the_known_width_is_inconsistent():
    scene = Scene(d_left=0.9, d_right=0.9)  # 1.8 m
    assert _pipe(width_m=1.8).step(render(CAM, scene)).status == "ok"
    res = _pipe(width_m=4.0).step(render(CAM, scene), t=0.0, u_op=0.5, omega_op=0.0)
    assert res.status == "inconsistent_width", res.message
    assert "1.80 m wide" in res.message and "4.00 m" in res.message
    assert res.u == 0.0 and res.omega == 0.0
    assert res.features.check == "inconsistent_width"
    assert res.features.valid_vp and not (res.features.valid_left or res.features.valid_right)
    # Unknown geometry: the width check off.
    assert _pipe(width_m=4.0, width_tolerance=0.0).step(render(CAM, scene)).status == "ok"


def test_the_checks_can_be_switched_off():
    res = _pipe(integrity_checks=False).step(render(CAM, Scene(d_left=0.5, d_right=1.3, yaw=-0.8)))
    assert res.status == "ok"


def test_eval_perception_pools_every_in_frame_image_of_both_yud_sets(indoor_rows, more_rows):
    """The issue's accuracy target is on yud-indoor and yud-more's in-frame images together: the command's
    pooled figure is exactly those rows' (the same ok count, the same median over the ok ones)."""
    data = shared_data("yud-indoor").parent
    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "eval-perception", "--data", str(data),
                          "--json", "--no-peer", "--no-synthetic"], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    pooled = json.loads(res.stdout)["in_frame_all"]
    every = indoor_rows + [r for r in more_rows if r.in_frame]
    ok = [r.error_deg for r in every if r.status == "ok"]
    assert pooled["images"] == len(every) == 31 and pooled["ok"] == len(ok)
    assert pooled["median_deg"] == pytest.approx(float(np.median(ok)), abs=1e-9)
    assert pooled["target"] == {"median_deg": 0.6, "p90_deg": 1.5}

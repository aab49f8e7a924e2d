"""Pipeline.step on rendered corridors: features against the exact geometry, the no-motion rule on lost
frames, image checks (dtype, shape, emptiness, contiguity), zero-copy and GIL release, the overlay colours."""
import math
import threading
import time

import numpy as np
import pytest

from wheelchair_vs import Camera, ControlParams, PerceptionParams, Pipeline, WheelchairVsError
from corridor_scene import Scene, exact_theta_m, exact_vp, render

CAM = Camera.from_fov(640, 480, math.radians(85.0))


def _pipe(**perception):
    return Pipeline(CAM, ControlParams.paper_defaults(), PerceptionParams(**perception) if perception else None)


@pytest.mark.parametrize("d_left,yaw", [(0.6, 0.0), (0.9, 0.1), (1.2, -0.1), (0.5, 0.2)])
def test_features_match_the_exact_corridor_geometry(d_left, yaw):
    s = Scene(d_left=d_left, d_right=1.8 - d_left, yaw=yaw)
    res = _pipe().step(render(CAM, s), t=0.0, u_op=0.4, omega_op=0.0)
    f = res.features
    assert f.valid and f.valid_left and f.valid_right
    x, y = exact_vp(s)
    assert f.x_f == pytest.approx(x, abs=0.004)
    assert f.y_f == pytest.approx(y, abs=0.004)
    assert f.theta_m == pytest.approx(exact_theta_m(s), abs=0.01)
    assert f.rho_m == pytest.approx(f.x_f * math.cos(f.theta_m) + f.y_f * math.sin(f.theta_m), abs=1e-12)
    assert f.width_m == pytest.approx(1.8, abs=0.06)
    u, v = f.vp_px
    assert u == pytest.approx(CAM.cx + CAM.fx * x, abs=2.0)
    assert res.status == "ok"


def test_a_corridor_has_many_distinct_lines_through_its_vanishing_point():
    f = _pipe().step(render(CAM, Scene(d_left=0.7, d_right=1.1))).features
    assert f.vp_directions >= 5
    assert f.vp_inliers >= f.vp_directions
    assert f.vp_lines >= f.vp_inliers
    assert 0.0 < f.confidence <= 1.0


def test_a_lost_frame_commands_no_motion_and_says_why():
    pipe = _pipe()
    blank = np.full((480, 640), 90, np.uint8)
    res = pipe.step(blank, t=0.0, u_op=0.8, omega_op=0.3)
    assert res.status == "no_vanishing_point"
    assert "not valid" in res.message
    assert res.u == 0.0 and res.omega == 0.0
    assert list(res.force) == [0.0, 0.0]
    assert not res.features.valid
    assert res.features.vp_px is None and res.features.left_boundary is None


def test_a_frame_lost_after_a_good_one_also_stops():
    pipe = _pipe()
    good = pipe.step(render(CAM, Scene(d_left=0.7, d_right=1.1)), t=0.0, u_op=0.5)
    assert good.status == "ok" and good.u > 0
    lost = pipe.step(np.full((480, 640), 90, np.uint8), t=0.011, u_op=0.5)
    assert lost.status == "no_vanishing_point"
    assert lost.u == 0.0 and lost.omega == 0.0


def test_gray_and_bgr_give_the_same_features():
    gray = render(CAM, Scene(d_left=0.8, d_right=1.0, yaw=0.05))
    bgr = np.ascontiguousarray(np.repeat(gray[..., None], 3, axis=2))
    a = _pipe().step(gray).features
    b = _pipe().step(bgr).features
    c = _pipe().step(gray[..., None]).features  # HxWx1 is gray too
    assert a.x_f == pytest.approx(b.x_f, abs=1e-9) and a.x_f == pytest.approx(c.x_f, abs=1e-12)
    assert a.theta_m == pytest.approx(b.theta_m, abs=1e-9)


def test_timings_name_every_stage():
    detect = ["rectify", "lsd", "merge", "vanishing_point", "boundaries"]
    res = _pipe(tracking=False).step(render(CAM, Scene()), t=0.0)
    assert list(res.timings_ms) == detect + ["control", "total"]
    assert all(v >= 0.0 for v in res.timings_ms.values())
    assert res.timings_ms["total"] >= res.timings_ms["lsd"]
    # Tracking on (the default): a full detection also runs the strips on its own frame (track_calibrate); a
    # tracked frame has no LSD over the whole image.
    pipe, img = _pipe(), render(CAM, Scene())
    stages = [list(pipe.step(img, t=k / 30.0).timings_ms) for k in range(3)]
    assert stages[0] == stages[1] == detect + ["track_calibrate", "control", "total"]
    assert stages[2] == ["rectify", "track", "boundaries", "control", "total"]


@pytest.mark.parametrize("bad,needle", [
    (np.zeros((480, 640), np.float32), "dtype float32"),
    (np.zeros((480, 640, 4), np.uint8), "shape (480, 640, 4)"),
    (np.zeros((0, 640), np.uint8), "empty"),
    (np.zeros((240, 320), np.uint8), "320x240"),
    ([[0, 1], [2, 3]], "numpy"),
])
def test_a_bad_image_is_a_clear_error(bad, needle):
    with pytest.raises(WheelchairVsError) as e:
        _pipe().step(bad)
    assert needle in str(e.value)


def test_a_non_contiguous_image_is_refused_rather_than_copied():
    img = np.zeros((480, 1280), np.uint8)[:, ::2]
    with pytest.raises(WheelchairVsError, match="C-contiguous"):
        _pipe().step(img)


def test_the_image_is_not_copied_nor_changed():
    img = render(CAM, Scene())
    before = img.copy()
    ptr = img.ctypes.data
    _pipe().step(img)
    assert img.ctypes.data == ptr
    assert np.array_equal(img, before)


def test_the_gil_is_released_during_the_step():
    pipe = _pipe(processing_scale=1.0)  # ~20 ms per step: long enough to see the other thread run
    img = render(CAM, Scene())
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())

    th = threading.Thread(target=count)
    th.start()
    try:
        inside = 0
        for _ in range(10):  # up to 10 steps: on a loaded machine the other thread may wait for a core
            t0 = time.perf_counter()
            pipe.step(img)
            t1 = time.perf_counter()
            lo, hi = t0 + 0.2 * (t1 - t0), t1 - 0.2 * (t1 - t0)
            inside += sum(lo < t < hi for t in ticks[-100000:])
            if inside:
                break
    finally:
        stop.set()
        th.join()
    assert inside > 0, "no Python code ran in another thread while the C++ step worked"


def _pixel_color(img, u, v):
    return tuple(int(c) for c in img[int(round(v)), int(round(u))])


def test_overlay_colours_the_vanishing_point_by_its_activation():
    pipe = _pipe()
    # Straight ahead: x_f = 0 inside the safe interval -> h_xf = 0 -> green cross.
    img = render(CAM, Scene(d_left=0.9, d_right=0.9, yaw=0.0))
    res = pipe.step(img)
    assert res.h[0] == 0.0
    u, v = res.features.vp_px
    ov = pipe.overlay(img, res)
    assert ov.shape == (480, 640, 3) and ov.dtype == np.uint8
    b, g, r = _pixel_color(ov, u + 8, v)
    assert g > 150 and b < 100 and r < 100
    # Turned 0.45 rad: x_f ~ -0.48 beyond the safe bound -> h_xf > 0 -> blue cross.
    pipe.reset()
    img = render(CAM, Scene(d_left=0.9, d_right=0.9, yaw=0.45))
    res = pipe.step(img)
    assert res.h[0] > 0.0
    u, v = res.features.vp_px
    b, g, r = _pixel_color(pipe.overlay(img, res), u + 8, v)
    assert b > 200 and r < 100


def test_overlay_draws_the_ground_truth_in_orange_beside_the_measurement():
    pipe = _pipe()
    img = render(CAM, Scene(d_left=0.9, d_right=0.9, yaw=0.0))
    res = pipe.step(img)
    u, v = res.features.vp_px
    truth = {"valid_vp": True, "vp_u": u + 60.0, "vp_v": v + 40.0, "valid_left": False, "valid_right": False}
    plain, drawn = pipe.overlay(img, res), pipe.overlay(img, res, truth=truth)
    b, g, r = _pixel_color(drawn, u + 60 + 8, v + 40)
    assert r > 200 and 100 < g < 180 and b < 60          # orange cross at the true vanishing point
    assert _pixel_color(plain, u + 60 + 8, v + 40) != (b, g, r)
    assert np.array_equal(drawn[int(v) - 2:int(v) + 3, int(u) + 6:int(u) + 11],
                          plain[int(v) - 2:int(v) + 3, int(u) + 6:int(u) + 11])  # the measurement as before


def test_overlay_without_a_pipeline_draws_a_record_and_refuses_other_types():
    from wheelchair_vs import Overlay

    img = render(CAM, Scene(d_left=0.9, d_right=0.9, yaw=0.0))
    overlay = Overlay(CAM)
    record = {"valid_vp": 1, "vp_u": 320.0, "vp_v": 200.0, "x_f": 0.0, "y_f": -0.1, "theta_m": 0.0}
    b, g, r = _pixel_color(overlay.draw(img, record, h_xf=0.0, h_theta=0.0), 320 + 8, 200)
    assert g > 150 and b < 100 and r < 100                # green: h = 0
    assert overlay.draw(img).shape == (480, 640, 3)       # nothing measured: the panel and the legend only
    with pytest.raises(WheelchairVsError, match="features must be Features, a dict or None"):
        overlay.draw(img, [1, 2])


def test_perception_params_reject_unknown_and_bad_fields():
    with pytest.raises(WheelchairVsError, match="unknown PerceptionParams field 'scale'"):
        PerceptionParams(scale=0.5)
    with pytest.raises(WheelchairVsError, match="processing_scale"):
        PerceptionParams(processing_scale=2.0)
    with pytest.raises(WheelchairVsError, match="alpha_f"):
        PerceptionParams(alpha_f=1.0)


def test_a_person_walking_across_does_not_move_the_vanishing_point():
    """Paper Fig. 5: a person (a dark body with striped clothes) crosses the image over 12 frames at 90 fps;
    the filtered vanishing point stays on the corridor's."""
    s = Scene(d_left=0.7, d_right=1.1)
    base = render(CAM, s)
    x, y = exact_vp(s)
    u0, v0 = CAM.cx + CAM.fx * x, CAM.cy + CAM.fy * y
    pipe = _pipe()
    for k in range(12):
        img = base.copy()
        left = 40 + 45 * k
        img[90:470, left:left + 110] = 55
        for r in range(100, 460, 18):  # stripes, slanted: lines that meet nowhere near the corridor's point
            img[r:r + 6, left:left + 110] = 200
            img[r:r + 6, left + (r % 50):left + (r % 50) + 20] = 20
        res = pipe.step(img, t=k / 90.0, u_op=0.4)
        assert res.features.valid_vp, f"frame {k}: {res.message}"
        u, v = res.features.vp_px
        assert abs(u - u0) < 4.0 and abs(v - v0) < 4.0, f"frame {k}: ({u:.1f}, {v:.1f}) vs ({u0:.1f}, {v0:.1f})"


def test_a_vanishing_point_without_any_boundary_commands_no_motion():
    # Only ceiling-like lines (above the point): a vanishing point, but no wall/floor boundary below it.
    import cv2

    img = np.full((480, 640), 140, np.uint8)
    for k, a in enumerate(np.linspace(-2.9, -0.25, 12)):
        p1 = (int(320 + 40 * math.cos(a)), int(240 + 40 * math.sin(a)))
        p2 = (int(320 + 500 * math.cos(a)), int(240 + 500 * math.sin(a)))
        cv2.line(img, p1, p2, 20 if k % 2 else 250, 3, cv2.LINE_AA)
    pipe = _pipe()
    res = pipe.step(img, t=0.0, u_op=0.6, omega_op=0.1)
    assert res.features.valid_vp
    assert not res.features.valid_left and not res.features.valid_right
    assert res.status == "no_boundary"
    assert res.u == 0.0 and res.omega == 0.0 and list(res.force) == [0.0, 0.0]
    ov = pipe.overlay(img, res)
    assert (ov[440:480, :, 1] > 150).any()  # the status line is written at the bottom


def test_overlay_refuses_an_image_of_another_size():
    pipe = _pipe()
    res = pipe.step(render(CAM, Scene()))
    with pytest.raises(WheelchairVsError, match="320x240"):
        pipe.overlay(np.zeros((240, 320, 3), np.uint8), res)


def test_the_corridor_width_measured_at_start_can_be_set():
    pipe = _pipe()
    f = pipe.step(render(CAM, Scene(d_left=0.6, d_right=1.0))).features
    assert f.width_m == pytest.approx(1.6, abs=0.06)
    before = pipe.theta_interval.max
    pipe.set_corridor_width(f.width_m)
    assert pipe.corridor_width == pytest.approx(f.width_m)
    assert pipe.theta_interval.max != before
    with pytest.raises(WheelchairVsError, match="width"):
        pipe.set_corridor_width(-1.0)

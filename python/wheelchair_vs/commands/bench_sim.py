"""``wheelchair-vs bench-sim``: the simulator's rendering cost per frame against the camera's frame period.

Renders --frames frames of the default demo corridor (1.5 m, doors, posters, a walker, the simulated lens's
distortion, sensor noise) along a straight drive with a slow weave, at 640x480 (or --size), with the core's
OpenCV worker threads set to 1 and then to the machine's core count; prints median and worst wall-clock milliseconds and
the frame period of 15, 30 and 90 fps for comparison; each with every pixel shaded (shading step 1, the demo)
and one ray per 2x2 block (step 2, evaluate's batches). Then the cost of a frame in the chair's loop (one
assisted run with the real perception, split into render, perception + supervisor and the rest) and the time
of a 200-draw batch it implies. Run it on a quiet machine: other load shows up here.
"""
from __future__ import annotations

import math
import time


def register(subparsers) -> None:
    p = subparsers.add_parser("bench-sim", help="rendering cost per simulated camera frame", description=__doc__)
    p.add_argument("--frames", type=int, default=60, help="frames per thread setting (default: %(default)s)")
    p.add_argument("--size", default="640x480", help="WxH (default: %(default)s)")
    p.add_argument("--no-loop", action="store_true", help="only the renderer, not the loop's cost per frame")
    p.set_defaults(func=_run)


def _run(args) -> int:
    import numpy as np

    from .. import CameraMount, set_num_threads
    from ..sim.core import camera_pose, ChairPose, CorridorRenderer, RenderSettings
    from ..sim.closed_loop import Scenario, make_camera, make_world

    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        raise ValueError(f"--size {args.size!r} must be WxH, e.g. 640x480") from None
    if args.frames < 1:
        raise ValueError(f"--frames = {args.frames} must be >= 1")
    sc = Scenario(image_width=w, image_height=h)
    cam, world = make_camera(sc), make_world(sc)
    renderer = CorridorRenderer(cam)
    mount = CameraMount()
    import os

    before = os.cpu_count() or 1
    print(f"render {w}x{h}, {args.frames} frames per setting (frame period: 15 fps 66.7 ms, 30 fps 33.3 ms, "
          f"90 fps 11.1 ms)")
    for step in (1, 2):
        for threads in sorted({1, max(1, before)}):
            set_num_threads(threads)  # the core's OpenCV (Debian's), not the cv2 module's
            ms = []
            for k in range(args.frames):
                t = k / sc.fps
                pose = camera_pose(ChairPose(0.5 * t, 0.1 * math.sin(t), 0.1 * math.cos(t)), mount)
                settings = RenderSettings(exposure=1.0, noise_sigma=sc.noise_sigma, noise_seed=k,
                                                shading_step=step)
                t0 = time.perf_counter()
                renderer.render(world, [pose], t, settings)
                ms.append((time.perf_counter() - t0) * 1e3)
            a = np.asarray(ms)
            print(f"  shading step {step}, {threads} thread(s): median {np.median(a):.1f} ms, worst {a.max():.1f} ms, "
                  f"{1000.0 / np.median(a):.0f} frames/s")
    if not args.no_loop:
        _loop_cost(before)
    set_num_threads(-1)  # OpenCV's default
    return 0


def _loop_cost(cores: int) -> None:
    """One assisted run through the chair's loop (real perception, 1 thread, as a batch worker): the cost of a
    frame split into render, perception + supervisor and the rest (physics, user, logging), and what a batch of
    200 draws (two rendered modes of about 460 frames each, 20 m) takes on this machine's cores."""
    import numpy as np

    from .. import set_num_threads
    from ..sim import Scenario, run

    set_num_threads(1)
    print("loop (one assisted run, drifting user, 1.2 m, 8 m, real perception, 1 thread):")
    for step in (1, 2):
        sc = Scenario(user="drifting", width_m=1.2, length_m=8.0, seed=3, render_step=step)
        t0 = time.perf_counter()
        log = run(sc, "assist")
        wall = time.perf_counter() - t0
        n = len(log["t"])
        per = wall / n * 1e3
        render, perc = float(np.nanmean(log["ms_render"])), float(np.nanmean(log["ms_perception"]))
        batch_min = 200 * 2 * 460 * per / 1e3 / max(1, cores) / 60
        print(f"  render step {step}: {per:.1f} ms per frame = render {render:.1f} + perception and supervisor "
              f"{perc:.1f} + rest {per - render - perc:.1f}; 200 draws on {cores} core(s): about {batch_min:.0f} min "
              f"(if the cores scale)")

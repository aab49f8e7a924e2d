"""``wheelchair-vs replay SOURCE --camera FILE --out DIR``: the pipeline offline on a video, an image folder
or a rosbag. Writes ``DIR/log.csv``, ``DIR/overlay.mp4`` and the plots (``DIR/*.png``)."""
from __future__ import annotations

import math
import sys

import numpy as np

from . import output_folder


def register(subparsers) -> None:
    from ..devices import AxisScaling

    p = subparsers.add_parser(
        "replay", help="run the pipeline offline on a video, image folder or rosbag",
        description="Runs the perception and control on every frame of SOURCE (a video file, a folder of "
                    "images, or a rosbag with a sensor_msgs/Image topic) and writes DIR/log.csv, "
                    "DIR/overlay.mp4 and the paper-layout plots. The user command is a Joy topic of the bag, else "
                    "the joy_command of a bag the chair recorded (the node's ~rosbag with ~rosbag_images, run's "
                    "output.rosbag), else constant (--u-op, --omega-op). A chair-recorded bag's safety state per "
                    "frame is logged beside the replay's (chair_safety_state, chair_u, ...).")
    p.add_argument("source", metavar="SOURCE", help="video file, image folder or .bag")
    p.add_argument("--camera", metavar="FILE", default=None,
                   help="calibration file (required unless the bag has a camera_info topic)")
    p.add_argument("--out", metavar="DIR", required=True, help="output folder")
    p.add_argument("--config", metavar="CHAIR.yaml", default=None, help="chair configuration (control parameters)")
    p.add_argument("--fps", type=float, default=None, help="frame rate of an image folder (default 15) or "
                                                           "override of the video's rate")
    p.add_argument("--u-op", type=float, default=0.3, help="constant forward command u_op [m/s] (default 0.3)")
    p.add_argument("--omega-op", type=float, default=0.0, help="constant turn command omega_op [rad/s] (default 0)")
    p.add_argument("--pattern", default="*", help="file-name pattern of an image folder (default *, e.g. 'rgb_*.png')")
    p.add_argument("--topic", default=None, help="rosbag image topic (default: the first */image_raw)")
    p.add_argument("--joy-topic", default="joy", help="rosbag Joy topic used as the user command (default joy)")
    p.add_argument("--max-u", type=float, default=AxisScaling.max_u,
                   help="Joy full-forward speed [m/s] (default %(default)s)")
    p.add_argument("--max-omega", type=float, default=AxisScaling.max_omega,
                   help="Joy full-left turn rate [rad/s] (default %(default)s)")
    p.add_argument("--max-frames", type=int, default=None, help="stop after N frames")
    p.add_argument("--no-video", action="store_true", help="do not write overlay.mp4")
    p.add_argument("--no-plots", action="store_true", help="do not write the plots")
    p.add_argument("--bag", action="store_true", help="also write DIR/log.bag (needs rosbag)")
    p.add_argument("--safety", action="store_true",
                   help="run the chair's loop (loop.ChairLoop: the SafetySupervisor on the replay's clock), as on the "
                        "chair; default: the paper's unbounded law alone, offline only (never what a chair receives)")
    p.set_defaults(func=_run)


def _describe(settings: dict) -> str:
    """'tracking on, line_detector lsd, boundary_hold_gain 3, ...': booleans on/off, numbers as %g."""
    def text(v):
        return ("on" if v else "off") if isinstance(v, bool) else format(v, "g") if isinstance(v, float) else str(v)

    return ", ".join(f"{k} {text(v)}" for k, v in settings.items())


def _perception_of(source, configured, from_config: bool):
    """The PerceptionParams of the replay and a line saying where they come from. A bag the chair wrote records
    its perception settings (ros/bag_recorder.py): without --config the replay takes them, with --config the
    config's win and each setting that differs from the recording is named."""
    from .. import PerceptionParams
    from ..ros.messages import perception_settings

    recorded = getattr(source, "perception", None)
    params = configured if configured is not None else PerceptionParams()
    if recorded is None:
        where = "the --config's" if from_config else "the defaults'"
        return params, (f"{where}: {_describe(perception_settings(params))}"
                        + (" (the source records none; a chair bag written before 2026-12-23 had none, and that chair"
                           " detected every frame: replay it with camera.tracking: false in --config)"
                           if getattr(source, "info", None) is not None and source.info.kind == "rosbag" else ""))
    if not from_config:
        for k, v in recorded.items():
            setattr(params, k, v)
        return params, f"the chair's, recorded in the bag: {_describe(perception_settings(params))}"
    mine = perception_settings(params)
    differ = {k: v for k, v in recorded.items() if mine.get(k) != v}
    note = f"the --config's: {_describe(mine)}"
    if differ:
        note += f"; the chair recorded {_describe(differ)}: the replay does not perceive as the chair did"
    return params, note


def _run(args) -> int:
    from tqdm import tqdm

    from .. import Overlay
    from ..chair import Chair
    from ..devices import OK, AxisScaling, UserCommand, joy_to_command
    from ..frame_log import FrameLogger
    from ..sources import open_source
    from ..status import overlay_extras

    out = output_folder(args.out)
    from ..config import default_control_params

    control, perception = default_control_params(), None  # without --config: the documented default chair
    if args.config:
        from ..config import load_config

        cfg = load_config(args.config)
        control = cfg.control_params()
        perception = cfg.perception_params()
        if args.camera is None and cfg.camera.calibration:
            args.camera = cfg.path(cfg.camera.calibration)
    source = open_source(args.source, fps=args.fps, topic=args.topic, pattern=args.pattern)
    perception, perception_note = _perception_of(source, perception, bool(args.config))
    camera_info = getattr(source, "camera_info", None)
    if args.camera is None and camera_info is None:
        if getattr(source, "camera_info_error", None) is not None:
            raise source.camera_info_error  # a refused camera_info: the error names the value
        raise ValueError("no calibration: give --camera FILE (the source has no camera_info)")
    fps = source.info.fps or args.fps or 15.0
    # The replay's clock: each frame is received at its own stamp (offline, no wall time).
    replay_clock = [0.0]
    chair = Chair(control_params=control, perception_params=perception, fps=fps, clock=lambda: replay_clock[0])
    pipe = chair.pipeline(camera_file=args.camera, camera_info=None if args.camera else camera_info)
    loop = chair.loop(perceive=pipe.perceive) if args.safety else None  # else pipe.step: the raw law
    raw_errors, raw_first_error = 0, None
    scaling = AxisScaling(max_u=args.max_u, max_omega=args.max_omega)
    use_joy = bool(getattr(source, "joy", None))
    # A bag the chair wrote (ros/bag_recorder.py) has no Joy but the user command its loop got, per frame, and the
    # supervisor's state on that tick: the replay takes the one and logs the other beside its own (chair_*).
    use_recorded = not use_joy and bool(getattr(source, "user", None))
    chair_safety = bool(getattr(source, "safety", None))
    total = source.info.frame_count
    if args.max_frames:
        total = min(total or args.max_frames, args.max_frames)
    user = (f"recorded {args.joy_topic}" if use_joy else "the chair-recorded joy_command" if use_recorded
            else f"constant u_op={args.u_op} omega_op={args.omega_op}")
    print(f"replay: {source.info.summary()}; user command: {user}; "
          + ("the chair's loop (SafetySupervisor)" if args.safety else
             "the paper's law alone, UNBOUNDED (offline only: a chair always runs the SafetySupervisor)"),
          file=sys.stderr)
    print(f"replay: perception: {perception_note}", file=sys.stderr)

    writer = fallback = None
    bag = None
    if args.bag:
        from ..ros.bag_recorder import BagRecorder

        bag = BagRecorder(out / "log.bag", perception=chair.perception())
    n = valid = 0
    ms = []
    skipped: list = []  # unreadable frames of a folder: (path or index, why)
    same_state = compared = perceived_only = 0
    with FrameLogger(out / "log.csv", extra_columns=CHAIR_COLUMNS if chair_safety else ()) as logger, \
            tqdm(total=total, unit="frame", desc="replay", file=sys.stderr) as bar:
        for frame in _readable_frames(source, skipped):
            if args.max_frames and n >= args.max_frames:
                break
            if chair_safety and not source.ticked(frame.stamp):
                # perceived on the chair and replaced before a tick acted on it: perceived here too, not logged
                if loop is not None:
                    replay_clock[0] = frame.stamp
                    loop.on_frame(frame.image, frame.stamp, frame.stamp)
                else:
                    try:
                        pipe.perceive(frame.image, frame.stamp)
                    except Exception as exc:
                        raw_errors += 1
                        raw_first_error = raw_first_error or f"{type(exc).__name__}: {exc}"
                perceived_only += 1
                bar.update(1)
                continue
            on_chair = source.safety_at(frame.stamp) if chair_safety else None  # the chair's record of this frame
            if use_joy:
                axes = source.joy_at(frame.stamp)
                if axes is None:
                    cmd = UserCommand(state="none", stamp=frame.stamp, detail="no Joy yet")
                else:
                    try:
                        u, w = joy_to_command(axes, scaling)
                        cmd = UserCommand(u, w, frame.stamp, OK)
                    except ValueError as exc:
                        cmd = UserCommand(state="fault", stamp=frame.stamp, detail=str(exc))
            elif use_recorded:  # the command, device state and reading age (stale, fault, ...) the chair's loop had
                recorded = source.user_at(frame.stamp)
                state = (on_chair or {}).get("device_state") or OK
                cmd = (UserCommand(state="none", stamp=frame.stamp, detail="no joy_command yet") if recorded is None
                       else UserCommand(*recorded, frame.stamp, state, detail="" if state == OK else "recorded"))
                age = (on_chair or {}).get("joystick_age_s", math.nan)
                recorded_age = age if math.isfinite(age) and age >= 0.0 else 0.0
            else:
                cmd = UserCommand(args.u_op, args.omega_op, frame.stamp, OK)
            if loop is not None:
                replay_clock[0] = frame.stamp
                cmd.received = frame.stamp - (recorded_age if use_recorded else 0.0)
                loop.on_frame(frame.image, frame.stamp, frame.stamp)
                loop.on_user(cmd)
                out_step = loop.tick()
                record, result = out_step.record, out_step.reading.result
            else:  # the raw law, offline
                try:
                    result = pipe.step(frame.image, frame.stamp, *((cmd.u_op, cmd.omega_op) if cmd.ok else (0.0, 0.0)))
                except Exception as exc:  # one bad frame is logged, not the end of the replay
                    raw_errors += 1
                    raw_first_error = raw_first_error or f"{type(exc).__name__}: {exc}"
                    result = None
                record = record_from_result(result, frame.stamp, cmd)
                record.update(t=frame.stamp, frame=n, gate="raw_law" if result is not None else "error")
                if result is None:
                    record.update(u=0.0, omega=0.0, f_x=0.0, f_y=0.0)
            if on_chair is not None:
                record.update(chair_safety_state=on_chair["state"], chair_safety_reasons=on_chair["reasons"],
                              chair_u=on_chair["u"], chair_omega=on_chair["omega"])
                if loop is not None:  # the raw law has no supervisor state to compare
                    compared += 1
                    same_state += on_chair["state"] == record.get("safety_state")
            logger.write(record)
            if bag:
                bag.write(record, *((loop.stops, loop.last_stop_reasons) if loop else ()))
            if record.get("valid_vp"):
                valid += 1
            total_ms = record.get("ms_total")
            if isinstance(total_ms, float) and math.isfinite(total_ms):
                ms.append(total_ms)
            if not args.no_video:
                overlay = None
                if result is not None:
                    try:
                        overlay = pipe.overlay(frame.image, result, **overlay_extras(record))
                    except Exception:
                        overlay = None
                if overlay is None:  # the pipeline failed on this frame: the record's numbers
                    fallback = fallback or Overlay(pipe.camera)
                    overlay = fallback.draw(frame.image, record, status=str(record.get("gate", "")),
                                            **overlay_extras(record))
                if writer is None:
                    import imageio

                    writer = imageio.get_writer(str(out / "overlay.mp4"), fps=fps, codec="libx264",
                                                quality=7, macro_block_size=8)
                writer.append_data(np.ascontiguousarray(overlay[:, :, ::-1]))
            n += 1
            bar.update(1)
    source.close()
    if writer is not None:
        writer.close()
    if bag:
        bag.close()
    if n == 0:
        raise ValueError(f"{args.source}: no frames" + (f" ({len(skipped)} unreadable, first: {skipped[0]})" if skipped else ""))
    errors, first_error = (loop.errors, loop.first_error) if loop is not None else (raw_errors, raw_first_error)
    if errors >= n:
        raise ValueError(f"every frame failed ({first_error}); log in {out / 'log.csv'}")
    if not args.no_plots:
        from ..plots import plot_log

        bounds = {}
        if hasattr(pipe, "xf_interval"):
            bounds = {name: (iv.min, iv.safe_min, iv.safe_max, iv.max)
                      for name, iv in (("x_f", pipe.xf_interval), ("theta_m", pipe.theta_interval))}
        plot_log(out / "log.csv", out, bounds=bounds)
    median = f"{float(np.median(ms)):.1f} ms/frame median" if ms else "no timings"
    print(f"replay: {n} frames, vanishing point in {valid} ({100.0 * valid / n:.0f}%), {median}, "
          f"{errors} errors{f' (first: {first_error})' if errors else ''} -> {out / 'log.csv'}")
    if compared:
        print(f"replay: the chair's recorded safety state (bag topic safety) is the replay's on {same_state} of "
              f"{compared} frames (log.csv: chair_safety_state, chair_safety_reasons, chair_u, chair_omega)")
    if perceived_only:
        print(f"replay: {perceived_only} frame(s) the chair perceived and replaced before a tick acted on them: "
              "perceived here too, not logged")
    if skipped:
        print(f"replay: skipped {len(skipped)} unreadable frame(s), first: {skipped[0]}")
    return 0


# The chair's own record of each frame, from a bag it wrote (bag topic safety), beside the replay's.
CHAIR_COLUMNS = ("chair_safety_state", "chair_safety_reasons", "chair_u", "chair_omega")


def _readable_frames(source, skipped: list):
    """The source's frames. A folder's unreadable or truncated image (SourceError from read_image_file) is
    counted in ``skipped`` and the replay goes on with the next file; any other source's error ends it."""
    from ..sources import ImageFolderSource, SourceError

    while True:
        try:
            frame = source.read()
        except SourceError as exc:
            if not isinstance(source, ImageFolderSource):
                raise
            skipped.append(str(exc))
            print(f"replay: skipping {exc}", file=sys.stderr)
            continue
        if frame is None:
            return
        yield frame


# -- the raw law's log record (replay without --safety) --------------------------------------------------------
def _get(obj, *names, default=math.nan):
    for name in names:
        if obj is None:
            return default
        if isinstance(obj, dict) and name in obj:
            return obj[name]
        if hasattr(obj, name):
            return getattr(obj, name)
    return default


def _pair(value):
    if value is None:
        return math.nan, math.nan
    try:
        a = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        return math.nan, math.nan
    return (float(a[0]), float(a[1])) if a.size >= 2 else (math.nan, math.nan)


def _float(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def record_from_result(result, stamp: float, cmd) -> dict:
    """The log fields of a processing result (pipeline's step); missing fields are NaN. The control fields
    are read from the result itself or from its ``control`` member; ``cmd`` is the devices.UserCommand."""
    feats = _get(result, "features", default=None)
    control = _get(result, "control", default=None)

    def ctl(name):
        value = _get(result, name, default=None)
        return _get(control, name, default=None) if value is None else value

    vp_u, vp_v = _float(_get(feats, "vp_u")), _float(_get(feats, "vp_v"))
    if not math.isfinite(vp_u):
        vp_u, vp_v = _pair(_get(feats, "vp_px", default=None))
    h_xf, h_th = _pair(ctl("h"))
    f_x, f_y = _pair(ctl("force"))
    u_c, omega_c = _pair(ctl("u_c"))
    rec = {
        "stamp": stamp,
        "vp_u": vp_u, "vp_v": vp_v,
        "x_f": _float(_get(feats, "x_f")), "y_f": _float(_get(feats, "y_f")),
        "theta_l": _float(_get(feats, "theta_l")), "theta_r": _float(_get(feats, "theta_r")),
        "theta_m": _float(_get(feats, "theta_m")), "rho_m": _float(_get(feats, "rho_m")),
        "width_m": _float(_get(feats, "width_m")),
        "valid_vp": int(bool(_get(feats, "valid_vp", default=False))),
        "valid_left": int(bool(_get(feats, "valid_left", default=False))),
        "valid_right": int(bool(_get(feats, "valid_right", default=False))),
        "confidence": _float(_get(feats, "confidence")),
        "frame_rival": _float(_get(feats, "frame_rival", default=None)),
        "h_xf": h_xf, "h_thetam": h_th,
        "u_op": cmd.u_op, "omega_op": cmd.omega_op, "device_state": cmd.state,
        "u": _float(ctl("u")), "omega": _float(ctl("omega")),
        "u_c": u_c, "omega_c": omega_c, "f_x": f_x, "f_y": f_y,
        "status": str(_get(result, "status", default="")),
    }
    timings = _get(result, "timings_ms", default=None)
    if isinstance(timings, dict):
        for k, v in timings.items():
            rec[f"ms_{k}"] = _float(v)
    return rec

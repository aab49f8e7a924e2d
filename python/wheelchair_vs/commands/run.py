"""``wheelchair-vs run --config CHAIR.yaml``: drive a chair from one configuration file.

The chair's loop (``loop.ChairLoop``): camera source → perception → SafetySupervisor (with the device's newest
reading) → ``cmd_vel`` (ROS, when the configuration uses it) + force + log, ticking at least at 30 Hz whether
frames come or not. A camera that stops delivering for ``camera.timeout`` stops the chair; so does a stale
device (``device.timeout`` <= 0.2 s).
"""
from __future__ import annotations

import sys
import time


def register(subparsers) -> None:
    p = subparsers.add_parser("run", help="run the assistance on a chair described by a YAML configuration",
                              description="Runs the assistance with the camera, device and outputs of "
                                          "CHAIR.yaml (see 'wheelchair-vs config --example').")
    p.add_argument("--config", metavar="CHAIR.yaml", required=True, help="chair configuration")
    p.add_argument("--max-frames", type=int, default=None, help="stop after N frames")
    p.add_argument("--duration", type=float, default=None, help="stop after this many seconds")
    p.add_argument("--realtime", action="store_true",
                   help="pace file sources (video, image folder) at their frame rate")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from ..config import load_config

    cfg = load_config(args.config)
    return run(cfg, max_frames=args.max_frames, duration=args.duration, realtime=args.realtime)


def run(cfg, max_frames=None, duration=None, realtime=False, control_rate: float = 30.0) -> int:
    from ..chair import build_chair
    from ..frame_log import FrameLogger
    from ..sources import ImageFolderSource, SourceError, SourceTimeout, open_source

    ros = cfg.uses_ros
    cmd_pub = master = None
    if ros:
        from ..ros import master

        if not master.master_online():
            return 2
        master.init_node("wheelchair_vs_run", anonymous=False, disable_signals=False)
        cmd_pub = master.cmd_vel_publisher(cfg.output.cmd_vel_topic or "cmd_vel")

    d = cfg.device
    chair = build_chair(cfg)  # the same builders as config --check
    device = chair.device

    c = cfg.camera
    source = open_source(c.source, fps=c.fps, width=c.width, height=c.height, timeout=c.timeout,
                         realtime=realtime, fourcc=c.fourcc or None)
    # A live camera's stamps are its capture times; a file read faster than real time has synthetic ones.
    stamped = source.info.kind in ("capture", "gstreamer", "ros") or realtime
    print(f"run: {source.info.summary()}; device {d.backend}; ros {'on' if ros else 'off'}", file=sys.stderr)
    calibration = cfg.path(c.calibration)

    loop = chair.loop(camera_file=calibration) if calibration else None
    logger = FrameLogger(cfg.path(cfg.output.log_csv)) if cfg.output.log_csv else None
    bag = None
    if cfg.output.rosbag:
        from ..ros.bag_recorder import BagRecorder

        bag = BagRecorder(cfg.path(cfg.output.rosbag), perception=chair.perception())

    def publish(u, omega):
        if cmd_pub is not None:
            cmd_pub(u, omega)

    n = stops = 0
    skipped: list = []  # unreadable images of a folder source
    from ..status import StatusLine

    period = 1.0 / control_rate
    status = StatusLine(sys.stderr)  # why the chair does (not) move, live (status.py)
    t_end = time.monotonic() + duration if duration else None
    try:
        while True:
            if ros and master.is_shutdown():
                break
            if (max_frames and n >= max_frames) or (t_end and time.monotonic() > t_end):
                break
            try:
                frame = source.read(period)  # the loop ticks at least at control_rate, frames or not
            except SourceTimeout:
                frame = False
            except SourceError as exc:
                if not isinstance(source, ImageFolderSource):
                    raise
                # A folder's unreadable or truncated image is a frame that never came (the supervisor's
                # camera timeout still applies); the run goes on with the next file, as replay does.
                skipped.append(str(exc))
                print(f"run: skipping {exc}", file=sys.stderr)
                frame = False
            if frame is None:
                break
            if loop is None:  # calibration from the ROS camera_info of the source
                publish(0.0, 0.0)
                if frame and frame.camera_info is not None:
                    loop = chair.loop(camera_info=frame.camera_info)
                elif frame and getattr(source, "camera_info_error", None) is not None:
                    raise source.camera_info_error  # a refused camera_info: the error names the value
                continue
            if frame:
                loop.on_frame(frame.image, frame.stamp if stamped else None, frame.received)
                n += 1
            loop.on_user(device.latest())
            out = loop.tick()
            status.update(time.monotonic(), out.state, out.reasons, out.u, out.omega, n)
            publish(out.u, out.omega)
            device.apply_force(out.f_x, out.f_y)
            if out.must_stop and out.state == "stopping":
                stops += 1
            if frame:
                if logger:
                    logger.write(out.record)
                if bag:
                    bag.write(out.record, stops=loop.stops, last_stop_reasons=loop.last_stop_reasons)
    except KeyboardInterrupt:
        pass
    finally:
        publish(0.0, 0.0)
        try:
            device.apply_force(0.0, 0.0)
        except Exception:
            pass
        source.close()
        device.close()
        if logger:
            logger.close()
        if bag:
            bag.close()
    status.close()
    print(f"run: {status.summary()}", file=sys.stderr)
    if skipped:
        print(f"run: skipped {len(skipped)} unreadable frame(s), first: {skipped[0]}", file=sys.stderr)
    print(f"run: {n} frames, {stops} ticks stopping for a fault"
          + (f", log {cfg.path(cfg.output.log_csv)}" if cfg.output.log_csv else ""), file=sys.stderr)
    return 0

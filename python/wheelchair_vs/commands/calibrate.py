"""``wheelchair-vs calibrate --images DIR | --source SRC --board COLSxROWS --square METRES --out FILE``: the
camera's intrinsics and distortion from chessboard views, written as a ROS camera_info YAML that every
command's ``--camera`` (and a chair YAML's ``camera.calibration``) reads. docs/calibration.md."""
from __future__ import annotations

import datetime
import math
import sys
import time
from pathlib import Path

PROG = "wheelchair-vs calibrate"


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "calibrate", help="camera intrinsics + distortion from chessboard views -> camera_info YAML",
        description="Finds a chessboard in every image of --images DIR, or in the frames of a --source (taking a "
                    "view each time the board is found somewhere new, until --views or --timeout), calibrates "
                    "with OpenCV (plumb_bob: k1, k2, p1, p2, k3; --rational: rational_polynomial, k4-k6 too; "
                    "--fisheye: equidistant, OpenCV's fisheye k1-k4) and "
                    "writes a ROS camera_info YAML to --out. "
                    "Prints the corners' coverage of the image, the spread of board size and tilt, the RMS "
                    "reprojection error and each view's error. docs/calibration.md.")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--images", metavar="DIR", type=Path, help="folder of chessboard photographs")
    src.add_argument("--source", metavar="SRC",
                     help="live or recorded source: device index, /dev/videoN, GStreamer pipeline, video file, "
                          "image folder, ros:TOPIC (as `run`'s camera.source)")
    p.add_argument("--board", metavar="COLSxROWS", required=True,
                   help="INNER corners of the chessboard, e.g. 9x6 for a board of 10x7 squares")
    p.add_argument("--square", metavar="METRES", required=True, help="side of one square in metres, e.g. 0.025")
    p.add_argument("--out", metavar="FILE", type=Path, required=True, help="camera_info YAML to write")
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.add_argument("--camera-name", default="camera", help="camera_name in the YAML (default: camera)")
    p.add_argument("--min-views", type=int, default=8, metavar="N",
                   help="refuse to calibrate with fewer views of the board (default 8)")
    p.add_argument("--k3", action="store_true",
                   help="also estimate k3 (default: k3 = 0, as ROS camera_calibration; for wide-angle lenses)")
    p.add_argument("--rational", action="store_true",
                   help="OpenCV's rational model, 8 coefficients (k1-k6, p1, p2; written as rational_polynomial; "
                        "ROS camera_calibration's --k-coefficients 6): for wide-angle lenses whose 5-coefficient "
                        "fit leaves a large error in the corners; needs views reaching the image corners")
    p.add_argument("--fisheye", action="store_true",
                   help="OpenCV's fisheye model (cv2.fisheye, k1-k4 on the angle from the optical axis; written as "
                        "equidistant, as ROS camera_calibration writes a fisheye): for fisheye lenses")
    p.add_argument("--preview", metavar="DIR", type=Path, default=None,
                   help="write PNGs of the views with the detected corners and the coverage so far")
    live = p.add_argument_group("--source only")
    live.add_argument("--views", type=int, default=20, metavar="N", help="views to take (default 20)")
    live.add_argument("--timeout", type=float, default=120.0, metavar="S",
                      help="stop taking views after this long, in seconds (default 120)")
    live.add_argument("--min-move", type=float, default=0.1, metavar="D",
                      help="a new view must differ from every view taken by this much in the board's centre x "
                           "and y (fractions of the image), size (sqrt of its area fraction) and skew (0-1), "
                           "sum of the absolute differences (default 0.1; ROS camera_calibration uses 0.2)")
    live.add_argument("--width", type=int, default=None, help="requested image width of a device [px]")
    live.add_argument("--height", type=int, default=None, help="requested image height of a device [px]")
    live.add_argument("--fps", type=float, default=None, help="requested frame rate of a device [Hz]")
    p.set_defaults(func=run)


def _warn(text: str) -> None:
    print(f"{PROG}: warning: {text}", file=sys.stderr, flush=True)


def _check_args(args):
    from ..calibration import board_from_text, check_square

    board = board_from_text(args.board)
    square = check_square(args.square)
    if args.out.exists() and not args.force:
        raise ValueError(f"--out {args.out}: exists; give --force to overwrite it")
    if args.out.exists() and args.out.is_dir():
        raise ValueError(f"--out {args.out}: is a folder, give a file name (e.g. camera.yaml)")
    if args.min_views < 3:
        raise ValueError(f"--min-views {args.min_views}: must be at least 3")
    if args.views < args.min_views:
        raise ValueError(f"--views {args.views}: must be at least --min-views ({args.min_views})")
    if not (args.timeout > 0 and math.isfinite(args.timeout)):
        raise ValueError(f"--timeout {args.timeout}: must be > 0 seconds")
    if args.fisheye and (args.rational or args.k3):
        raise ValueError(f"--fisheye is a lens model of its own: not with {'--rational' if args.rational else '--k3'}")
    if not 0.0 <= args.min_move <= 1.0:
        raise ValueError(f"--min-move {args.min_move}: must be in [0, 1]")
    return board, square


def _preview(args, name: str, image, board, corners, taken, label: str) -> None:
    import cv2

    from ..calibration import draw_view

    if args.preview is None:
        return
    path = args.preview / f"{name}.png"
    if not cv2.imwrite(str(path), draw_view(image, board, corners, taken, label)):
        raise OSError(f"--preview: cannot write {path}")


def _from_images(args, board):
    from ..calibration import View, find_board
    from ..sources import IMAGE_EXTENSIONS, SourceError, read_image_file

    folder = args.images
    if not folder.is_dir():
        raise FileNotFoundError(f"--images {folder}: no such folder")
    files = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_EXTENSIONS)
    if not files:
        raise ValueError(f"--images {folder}: no image files ({', '.join(IMAGE_EXTENSIONS)})")
    views, size, skipped = [], None, []   # skipped: (file, reason)
    for path in files:
        try:
            image = read_image_file(path, grayscale=True)  # refuses empty, non-image and truncated files
        except SourceError as exc:
            reason = str(exc).split(": ", 1)[-1]
            skipped.append((path.name, f"unreadable: {reason}"))
            continue
        this = (image.shape[1], image.shape[0])
        if size is None:
            size = this
        elif this != size:
            skipped.append((path.name, f"{this[0]}x{this[1]}, not {size[0]}x{size[1]}"))
            continue
        corners = find_board(image, board)
        if corners is None:
            skipped.append((path.name, "no board"))
            continue
        views.append(View(name=path.name, corners=corners))
        _preview(args, f"{len(views):03d}_{path.stem}", image, board, corners, views[:-1],
                 f"view {len(views)}: {path.name}")
    print(f"{folder}: {len(files)} images, board {board[0]}x{board[1]} found in {len(views)}"
          + (f"; skipped {len(skipped)}: " + ", ".join(f"{n} ({r})" for n, r in skipped) if skipped else ""))
    return views, size, len(files), skipped


def _from_source(args, board):
    from ..calibration import View, coverage, find_board, moved_enough
    from ..sources import SourceError, SourceTimeout, open_source

    source = open_source(args.source, fps=args.fps, width=args.width, height=args.height, timeout=1.0)
    print(f"source {source.info.summary()}; taking {args.views} views (timeout {args.timeout:g} s)", flush=True)
    views, size = [], None
    frames = found = unreadable = 0
    deadline = time.monotonic() + args.timeout
    last_latest = -math.inf
    try:
        while len(views) < args.views and time.monotonic() < deadline:
            try:
                frame = source.read(timeout=min(1.0, max(0.05, deadline - time.monotonic())))
            except SourceTimeout:
                continue
            except SourceError as exc:
                if source.info.kind != "folder":
                    raise
                unreadable += 1  # a bad file in a folder: skip it, as --images does
                print(f"skipped: {exc}", flush=True)
                continue
            if frame is None:  # end of a file or folder
                break
            frames += 1
            image = frame.image
            this = (image.shape[1], image.shape[0])
            if size is None:
                size = this
            elif this != size:
                raise ValueError(f"--source {args.source}: frame {frame.index} is {this[0]}x{this[1]}, the "
                                 f"first was {size[0]}x{size[1]}; calibrate one image size")
            corners = find_board(image, board)
            if args.preview is not None and time.monotonic() - last_latest >= 1.0:
                last_latest = time.monotonic()  # the live view, at most once a second: latest.png
                _preview(args, "latest", image, board, corners, views,
                         f"{len(views)}/{args.views} views" + ("" if corners is not None else ", no board"))
            if corners is None:
                continue
            found += 1
            if not moved_enough(corners, views, board, size, args.min_move):
                continue
            name = Path(frame.path).name if frame.path and source.info.kind == "folder" else f"frame {frame.index}"
            views.append(View(name=name, corners=corners))
            cov = coverage(views, size)
            print(f"view {len(views)}/{args.views}: {name}, {cov.cells_covered}/9 parts of the image covered, "
                  f"board {100 * views[-1].outline_area / (size[0] * size[1]):.0f} % of the image", flush=True)
            _preview(args, f"view_{len(views):03d}", image, board, corners, views[:-1],
                     f"view {len(views)}/{args.views}  covered {cov.cells_covered}/9")
    finally:
        source.close()
    print(f"{frames} frames read" + (f" ({unreadable} unreadable, skipped)" if unreadable else "")
          + f", board found in {found}, {len(views)} views taken"
          + ("" if len(views) >= args.views else
             f" (stopped: {'end of source' if time.monotonic() < deadline else 'timeout'})"))
    return views, size, frames


def run(args) -> int:
    from .. import Camera
    from ..calibration import RMS_WARN, calibrate, camera_info_yaml, coverage

    board, square = _check_args(args)
    if args.preview is not None:
        args.preview.mkdir(parents=True, exist_ok=True)
    if args.images is not None:
        views, size, total, skipped = _from_images(args, board)
        where = f"in {total} images of {args.images}"
        advice = ("photograph the board in more positions (whole board visible, sharp, lit evenly)"
                  + ("; check --board: it counts INNER corners (10x7 squares = 9x6)" if len(views) == 0 else ""))
    else:
        views, size, total = _from_source(args, board)
        where = f"in {total} frames of {args.source}"
        advice = ("move the board slowly through the whole image, nearer/farther and tilted, or give more "
                  "--timeout" + ("; check --board: it counts INNER corners (10x7 squares = 9x6)"
                                 if len(views) == 0 else ""))
    if len(views) < args.min_views:
        raise ValueError(f"found the {board[0]}x{board[1]} board {len(views)} time(s) {where}, need at least "
                         f"{args.min_views} views: {advice}")

    cal = calibrate(views, board, square, size, k3=args.k3, rational=args.rational, fisheye=args.fisheye)
    cov = coverage(views, size)
    if cal.fisheye:
        lens = ", ".join(f"k{i + 1} {cal.D[i]:.4f}" for i in range(4)) + " (equidistant)"
    else:
        rational = "".join(f", k{i} {cal.D[i + 1]:.4f}" for i in (4, 5, 6)) if cal.D.size == 8 else ""
        lens = (f"k1 {cal.D[0]:.4f}, k2 {cal.D[1]:.4f}, p1 {cal.D[2]:.5f}, p2 {cal.D[3]:.5f}, k3 {cal.D[4]:.4f}"
                + rational + (" (rational_polynomial)" if rational else ""))
    print(f"calibrated {cal.width}x{cal.height} from {len(views)} views: fx {cal.fx:.2f}, fy {cal.fy:.2f}, "
          f"cx {cal.cx:.2f}, cy {cal.cy:.2f} px; {lens}")
    print(f"RMS reprojection error {cal.rms:.3f} px")
    print("per view: RMS error, board tilt, distance, size in the image")
    for v in views:
        print(f"  {v.name}: {v.error:.3f} px, tilt {v.tilt_deg:.0f} deg, {v.distance:.2f} m, "
              f"{100 * v.outline_area / (size[0] * size[1]):.0f} %")
    print(cov.summary())
    print(f"corners per part of the image (covered: >= {cov.min_count}):\n" + cov.grid_text())
    if cal.rms > RMS_WARN:
        worst = sorted(views, key=lambda v: -v.error)[:3]
        _warn(f"RMS reprojection error {cal.rms:.2f} px > {RMS_WARN:g} px: blurred views, a board that is not "
              f"flat, or a wrong --board; worst views: {', '.join(f'{v.name} {v.error:.2f} px' for v in worst)}")
    else:
        outliers = [v for v in views if v.error > max(3.0 * cal.rms, 0.5)]
        if outliers:
            _warn("views much worse than the rest (blur? remove them and calibrate again): "
                  + ", ".join(f"{v.name} {v.error:.2f} px" for v in outliers))
    for w in cov.warnings:
        _warn(w)
    if args.preview is not None:
        import cv2
        import numpy as np

        from ..calibration import draw_view

        blank = np.full((size[1], size[0], 3), 255, np.uint8)
        cv2.imwrite(str(args.preview / "coverage.png"),
                    draw_view(blank, board, None, views, f"{len(views)} views, RMS {cal.rms:.2f} px"))

    header = [f"wheelchair-vs calibrate, {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}",
              f"board {board[0]}x{board[1]} inner corners, square {square:g} m, {len(views)} views "
              f"({args.images if args.images is not None else args.source})",
              f"RMS reprojection error {cal.rms:.3f} px; {cov.summary()}"]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(camera_info_yaml(cal, args.camera_name, header), encoding="utf-8")
    cam = Camera.from_file(args.out)  # the reader every command uses: the file must load
    print(f"wrote {args.out} (fx {cam.fx:.2f}, fy {cam.fy:.2f}, cx {cam.cx:.2f}, cy {cam.cy:.2f})")
    return 0

#!/usr/bin/env python3
"""What each command prints for each class of bad input (issue 11), measured: every case below runs the
installed ``wheelchair-vs`` in a scratch folder and records its exit code and the line it ends with.

    .venv/bin/python scripts/bad_inputs.py [--data ../shared/data] > docs/errors.md

No ROS master is started (the no-master cases need none); ROS_MASTER_URI points at a free loopback port.
"""
from __future__ import annotations

import argparse
import os
import shutil
import socket
import subprocess
import sys
import tempfile
from pathlib import Path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=Path(__file__).resolve().parents[2] / "shared" / "data")
    args = ap.parse_args()
    yud = args.data / "yud-indoor"
    camera = yud / "ground_truth.json"
    photo = sorted(yud.glob("*.jpg"))[0]
    work = Path(tempfile.mkdtemp(prefix="wvs_bad_inputs_"))
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}", ROS_IP="127.0.0.1")

    def chair(name: str, text: str) -> Path:
        p = work / name
        p.write_text(text)
        return p

    truncated = work / "cut.jpg"
    truncated.write_bytes(photo.read_bytes()[: int(photo.stat().st_size * 0.6)])
    garbage = chair("garbage_camera.yaml", "image_width: [\n")
    folder = work / "frames"
    folder.mkdir()
    for p in sorted(yud.glob("*.jpg"))[:2]:
        shutil.copy(p, folder / p.name)
    shutil.copy(truncated, folder / "zz_cut.jpg")
    existing = chair("existing.txt", "x")
    base = f"camera:\n  source: {folder}\n  calibration: {camera}\n"
    clean = f"camera:\n  source: {yud}\n  calibration: {camera}\n"  # readable photographs only
    cases = [
        ("no ROS master", ["ros", "--camera", str(camera)]),
        ("no ROS master", ["run", "--config", str(chair("ros.yaml", base + "device:\n  backend: joy\n"))]),
        ("chair never arms (stick held)", ["run", "--config", str(chair("const.yaml", clean + "device:\n  backend: "
                                           "constant\n  constant_u: 0.2\noutput:\n  ros: false\n")),
                                           "--max-frames", "3"], "100 %"),
        ("garbage calibration", ["config", "--check", str(chair("garb.yaml", f"camera:\n  source: {folder}\n"
                                                             f"  calibration: {garbage}\n"))], "calibration  FAIL"),
        ("missing source folder", ["config", "--check", str(chair("nosrc.yaml", f"camera:\n  source: "
                                                               f"{work / 'nowhere'}\n  calibration: {camera}\n"))], "source       FAIL"),
        ("Joy device with ROS off", ["config", "--check", str(chair("joyoff.yaml", base + "device:\n  backend: joy\n"
                                                                   "output:\n  ros: false\n"))], "but output.ros is false"),
        ("missing /dev/video", ["run", "--config", str(chair("vid.yaml", f"camera:\n  source: /dev/video97\n"
                                                          f"  calibration: {camera}\ndevice:\n  backend: constant\n"
                                                          "output:\n  ros: false\n"))]),
        ("GStreamer pipeline that cannot open", ["replay", "nosuchsrc ! fakesink", "--camera", str(camera),
                                                 "--out", str(work / "gst")]),
        ("one truncated image in a replayed folder", ["replay", str(folder), "--camera", str(camera), "--out",
                                                      str(work / "rep"), "--no-video"], "skipped"),
        ("one truncated image in a run's folder", ["run", "--config", str(chair("cut.yaml", base + "device:\n"
                                                   "  backend: constant\noutput:\n  ros: false\n"))], "skipped"),
        ("existing file as --out", ["replay", str(folder), "--camera", str(camera), "--out", str(existing)]),
        ("truncated JPEG to detect", ["detect", "--camera", str(camera), str(truncated)]),
        ("YAML 1.2 number 1e9 (λ)", ["config", "--check", str(chair("num.yaml", base + "control:\n  lambda: 1e9\n"))]),
        ("duplicate YAML key", ["config", "--check", str(chair("dup.yaml", base + "mount:\n  h: 1.0\n  h: 1.2\n"))]),
        ("absurd camera height h = 1e300", ["config", "--check", str(chair("h.yaml", base + "mount:\n  h: 1e300\n"))]),
        ("focal length fx = 1e12", ["detect", "--camera", str(chair("fx.yaml", "image_width: 640\nimage_height: 480\n"
                                    "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [1e12, 0, 320, 0, 1e12, 240, 0, 0, 1]\n"
                                    "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n")),
                                    str(photo)]),
        ("boolean focal length", ["detect", "--camera", str(chair("fxb.yaml", "image_width: 640\nimage_height: 480\n"
                                  "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [true, 0, 320, 0, 600, 240, 0, 0, 1]\n"
                                  "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n")),
                                  str(photo)]),
        ("safety-loosening field", ["config", "--check", str(chair("loose.yaml", base + "device:\n  backend: joy\n"
                                                                   "  max_u: 2.0\n"))]),
    ]
    exe = [sys.executable, "-m", "wheelchair_vs.cli"]
    print("# What the commands print on bad input\n")
    print("Measured by `scripts/bad_inputs.py` (each case in a scratch folder; paths shortened to their name).\n")
    print("| bad input | command | exit | what it prints (the line that answers, else the last) |")
    print("|---|---|---|---|")
    for what, cmd, *marker in cases:
        try:
            res = subprocess.run(exe + cmd, capture_output=True, text=True, timeout=120, env=env, cwd=work)
            code = res.returncode
            lines = [l for l in (res.stdout + "\n" + res.stderr).splitlines() if l.strip() and "%|" not in l]
            picked = [l for l in lines if marker and marker[0] in l]  # the line that answers, else the last
            last = (picked or lines or [""])[0 if picked else -1]
            tb = "Traceback" in res.stderr
        except subprocess.TimeoutExpired:
            code, last, tb = "timeout", "", False
        shown = " ".join(Path(c).name if "/" in c and " " not in c else c for c in cmd)
        last = last.replace(env["ROS_MASTER_URI"], "http://127.0.0.1:PORT").replace(str(work) + "/", "").replace(str(args.data), "DATA").replace("|", "\\|")
        print(f"| {what} | `wheelchair-vs {shown}` | {code}{' (traceback!)' if tb else ''} | {last[:300]} |")
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

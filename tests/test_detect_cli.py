"""``wheelchair-vs detect --camera FILE [--json] [--overlay DIR] IMAGE...`` on the shared photographs."""
import json
import subprocess
import sys

import pytest

from corridor_scene import shared_data

KEYS = {"image", "vp_px", "left_boundary", "right_boundary", "x_f", "theta_m", "width_m", "status", "message",
        "confidence", "frame_rival", "ms"}


def _detect(*args):
    return subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "detect", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_json_gives_one_object_per_image_with_the_issue_fields():
    yud = shared_data("yud-indoor")
    doc = json.loads((yud / "ground_truth.json").read_text())
    items = doc["images"][:3]
    p = _detect("--camera", yud / "ground_truth.json", "--json", *(yud / i["image"] for i in items))
    assert p.returncode == 0, p.stderr
    lines = p.stdout.strip().splitlines()
    assert len(lines) == 3
    for line, item in zip(lines, items):
        out = json.loads(line)
        assert set(out) == KEYS
        assert out["image"].endswith(item["image"])
        u, v = out["vp_px"]
        tu, tv = item["forward_vp_px"]
        assert abs(u - tu) < 30 and abs(v - tv) < 30  # ~2.5° at f = 675 px
        assert isinstance(out["ms"], float) and out["ms"] > 0
        assert out["status"] == "ok" and out["message"].startswith("ok")
        assert 0.0 < out["confidence"] <= 1.0
        assert out["frame_rival"] is None or 0.0 <= out["frame_rival"] <= 0.6  # passed the ambiguity rule


def test_json_gives_the_rival_frames_ratio_that_refused_an_ambiguous_scene():
    """yud-more P1020871 (outdoor stairs): a second Manhattan frame 32 deg away has 95 % of the winner's vote,
    the perception refuses it (docs/perception-integrity.md); --json carries that ratio, the text its 2 digits."""
    more = shared_data("yud-more")
    p = _detect("--camera", more / "ground_truth.json", "--json", more / "P1020871.jpg")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["status"] == "not_a_corridor" and "ambiguous" in out["message"]
    assert out["confidence"] == 0.0
    assert 0.6 < out["frame_rival"] <= 1.0
    assert f"{round(100 * out['frame_rival'])} % of its vote" in out["message"]
    text = _detect("--camera", more / "ground_truth.json", more / "P1020871.jpg")
    assert f"frame rival {out['frame_rival']:.2f}, not_a_corridor" in text.stdout


def test_boundaries_are_pixel_segments_and_width_null_with_one_side():
    cmu = shared_data("cmu-corridor")
    p = _detect("--camera", cmu / "ground_truth.json", "--json", cmu / "rgb_0115.png", cmu / "rgb_0185.png")
    assert p.returncode == 0, p.stderr
    both, near = (json.loads(line) for line in p.stdout.strip().splitlines())
    for seg in (both["left_boundary"], both["right_boundary"]):
        assert len(seg) == 2 and all(len(pt) == 2 for pt in seg)
        assert max(pt[1] for pt in seg) == pytest.approx(479, abs=1)  # vanishing point -> image bottom
    assert isinstance(both["width_m"], float)
    assert near["right_boundary"] is None and near["width_m"] is None
    assert near["left_boundary"] is not None and isinstance(near["theta_m"], float)


def test_overlay_writes_one_png_per_image(tmp_path):
    cmu = shared_data("cmu-corridor")
    p = _detect("--camera", cmu / "ground_truth.json", "--overlay", tmp_path, cmu / "rgb_0115.png")
    assert p.returncode == 0, p.stderr
    assert "rgb_0115.png: vp (" in p.stdout
    png = tmp_path / "rgb_0115_overlay.png"
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_missing_calibration_fails_clearly(tmp_path):
    cmu = shared_data("cmu-corridor")
    p = _detect("--camera", tmp_path / "none.yaml", "--json", cmu / "rgb_0115.png")
    assert p.returncode == 2
    assert "none.yaml" in p.stderr and "does not exist" in p.stderr


def test_an_image_of_the_wrong_size_is_reported_and_the_others_still_run(tmp_path):
    import cv2
    import numpy as np

    small = tmp_path / "small.png"
    cv2.imwrite(str(small), np.zeros((240, 320), np.uint8))
    cmu = shared_data("cmu-corridor")
    p = _detect("--camera", cmu / "ground_truth.json", "--json", small, cmu / "rgb_0115.png")
    assert p.returncode == 2
    assert "320x240" in p.stderr
    assert len(p.stdout.strip().splitlines()) == 1


def test_images_nobody_calibrated_are_detected_with_an_assumed_field_of_view(tmp_path):
    """--hfov DEG: the pinhole of that field of view at each image's size, centred, no distortion, said on
    stderr once per size. YUD photographs (undistorted, principal point 12.4 px left of the centre) at their true
    field of view: the calibrated statuses, x_f within the principal point's offset (12.4 / 675 = 0.018)."""
    import math

    import cv2

    yud = shared_data("yud-indoor")
    doc = json.loads((yud / "ground_truth.json").read_text())
    c = doc["camera"]
    hfov = math.degrees(2.0 * math.atan(c["width"] / (2.0 * c["fx"])))
    images = [yud / i["image"] for i in doc["images"][:3]]
    small = tmp_path / "small.png"  # another size: another assumed camera
    assert cv2.imwrite(str(small), cv2.resize(cv2.imread(str(images[0])), (320, 240), interpolation=cv2.INTER_AREA))
    cal = _detect("--camera", yud / "ground_truth.json", "--json", *images)
    fov = _detect("--hfov", f"{hfov:.4f}", "--json", *images, small)
    assert cal.returncode == 0 and fov.returncode == 0, fov.stderr
    said = [line for line in fov.stderr.splitlines() if "camera assumed (--hfov" in line]
    assert len(said) == 2 and "pinhole 640x480" in said[0] and "pinhole 320x240" in said[1], fov.stderr
    rows = [json.loads(line) for line in fov.stdout.splitlines()]
    for a, b in zip(rows, (json.loads(line) for line in cal.stdout.splitlines())):
        assert a["status"] == b["status"]
        assert abs(a["x_f"] - b["x_f"]) < 0.025, (a, b)
    assert rows[3]["status"] == rows[0]["status"] and abs(rows[3]["x_f"] - rows[0]["x_f"]) < 0.01  # half size
    for extra, words in ((["--hfov", "5"], "--hfov = 5.0 deg"),
                         (["--hfov", "60", "--camera", str(yud / "ground_truth.json")], "not allowed with")):
        p = _detect(*extra, images[0])
        assert p.returncode == 2 and "Traceback" not in p.stderr and words in p.stderr, p.stderr


def test_the_width_check_is_off_without_a_chair_config_and_on_when_asked():
    """Photographs of unknown camera height and corridor width (YUD: hand-held, about 1.6 m up): without --config
    the width check is off (said on stderr), so a corridor 6.6 m wide for the default chair's camera height is not
    refused for that; --width-check on refuses it as inconsistent_width, as the default chair would; a --config
    turns it on (its mount and corridor are the images')."""
    from argparse import Namespace

    from wheelchair_vs.commands import width_check_of

    yud = shared_data("yud-indoor")
    images = [yud / "P1040843.jpg", yud / "P1040860.jpg"]
    off = _detect("--camera", yud / "ground_truth.json", *images)
    assert off.returncode == 0, off.stderr
    assert "width check off: no --config" in off.stderr
    on = _detect("--camera", yud / "ground_truth.json", "--width-check", "on", "--json", *images)
    statuses = [json.loads(line)["status"] for line in on.stdout.splitlines()]
    assert statuses == ["inconsistent_width"] * 2, on.stdout
    assert [json.loads(line)["status"] for line in
            _detect("--camera", yud / "ground_truth.json", "--json", *images).stdout.splitlines()] == ["ok"] * 2
    assert width_check_of(Namespace(config="chair.yaml", width_check=None))[0] is True
    assert width_check_of(Namespace(config="chair.yaml", width_check="off"))[0] is False
    assert width_check_of(Namespace(config=None, width_check=None))[0] is False

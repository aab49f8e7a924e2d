"""Image files a user points the tools at (issue 11): a truncated or corrupt file is an error for that image,
never features of the grey OpenCV fills it with; a replay, or a run on a folder, skips such a frame, counts it
and says so at the end; detect's overlays of two images with the same name do not overwrite each other. Real
photographs (YUD) cut short on disk, as a copy interrupted mid-way leaves them."""
import shutil
import subprocess
import sys
from pathlib import Path

import cv2
import pytest

from wheelchair_vs.frame_log import read_log
from wheelchair_vs.sources import ImageFolderSource, SourceError, read_image_file

from shared_data import DATA, require


def _yud() -> Path:
    path = DATA / "yud-indoor"
    require(path / "ground_truth.json")
    return path


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=300)


@pytest.fixture()
def photos(tmp_path):
    src = sorted(_yud().glob("*.jpg"))[:3]
    folder = tmp_path / "frames"
    folder.mkdir()
    for p in src:
        shutil.copy(p, folder / p.name)
    return folder, [folder / p.name for p in src]


def _still_chair(tmp_path: Path, folder: Path, calibration: Path) -> Path:
    """A chair YAML that runs on the image folder at 10 fps with a neutral constant stick, logging to out/log.csv
    (relative to the YAML, so tmp_path / "out") and no ROS."""
    chair = tmp_path / "chair.yaml"
    chair.write_text(f"camera:\n  source: {folder}\n  calibration: {calibration}\n  fps: 10\n"
                     "device:\n  backend: constant\n  constant_u: 0.0\n  constant_omega: 0.0\n"
                     "output:\n  log_csv: out/log.csv\n  ros: false\n")
    return chair


def _truncate(path: Path, keep: float = 0.6) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)])


def test_a_truncated_jpeg_is_an_error_naming_the_file_although_opencv_decodes_it(photos, tmp_path):
    _, files = photos
    _truncate(files[1])
    # OpenCV alone returns a full-size frame for it (the missing part grey): the reason for the check
    assert cv2.imread(str(files[1])) is not None
    with pytest.raises(SourceError, match=r"truncated JPEG.*cut short") as exc:
        read_image_file(files[1])
    assert files[1].name in str(exc.value)
    assert read_image_file(files[0]).shape[2] == 3  # an intact file reads


def test_a_truncated_png_an_empty_file_and_a_non_image_are_errors(tmp_path):
    img = cv2.imread(str(sorted(_yud().glob("*.jpg"))[0]))
    png = tmp_path / "a.png"
    cv2.imwrite(str(png), img)
    assert read_image_file(png).shape == img.shape
    _truncate(png, 0.5)
    with pytest.raises(SourceError, match="truncated PNG"):
        read_image_file(png)
    empty = tmp_path / "empty.jpg"
    empty.write_bytes(b"")
    with pytest.raises(SourceError, match="empty file"):
        read_image_file(empty)
    text = tmp_path / "notes.png"
    text.write_text("not an image")
    with pytest.raises(SourceError, match="not an image"):
        read_image_file(text)


def test_the_folder_source_goes_on_after_a_bad_file(photos):
    folder, files = photos
    _truncate(files[1])
    src = ImageFolderSource(folder)
    assert src.read().path == str(files[0])
    with pytest.raises(SourceError):
        src.read()
    assert src.read().path == str(files[2])
    assert src.read() is None


def test_replay_skips_the_unreadable_frame_counts_it_and_says_so(photos, tmp_path):
    folder, files = photos
    _truncate(files[1])
    out = tmp_path / "out"
    res = _cli("replay", folder, "--camera", _yud() / "ground_truth.json", "--out", out, "--no-video", "--no-plots")
    assert res.returncode == 0, res.stderr
    assert "skipped 1 unreadable frame(s)" in res.stdout and files[1].name in res.stdout
    assert len(read_log(out / "log.csv")["t"]) == 2


def test_detect_reports_the_truncated_image_and_still_does_the_others(photos):
    folder, files = photos
    _truncate(files[1])
    res = _cli("detect", "--camera", _yud() / "ground_truth.json", *files)
    assert res.returncode == 2
    assert "truncated JPEG" in res.stderr and files[1].name in res.stderr
    assert files[0].name in res.stdout and files[2].name in res.stdout and files[1].name not in res.stdout


def test_detect_overlays_of_images_with_the_same_name_do_not_overwrite_each_other(tmp_path):
    src = sorted(_yud().glob("*.jpg"))[:2]
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    shutil.copy(src[0], a / "img.jpg")
    shutil.copy(src[1], b / "img.jpg")
    over = tmp_path / "over"
    res = _cli("detect", "--camera", _yud() / "ground_truth.json", "--overlay", over, a / "img.jpg", b / "img.jpg")
    assert res.returncode == 0, res.stderr
    names = sorted(p.name for p in over.iterdir())
    assert names == ["b_img_overlay.png", "img_overlay.png"]


def test_run_on_a_folder_skips_a_truncated_image_counts_it_and_drives_the_others(photos, tmp_path):
    folder, files = photos
    _truncate(files[1])
    res = _cli("run", "--config", _still_chair(tmp_path, folder, _yud() / "ground_truth.json"))
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr
    assert "run: skipping" in res.stderr and files[1].name in res.stderr and "truncated JPEG" in res.stderr
    assert "run: skipped 1 unreadable frame(s)" in res.stderr
    log = read_log(tmp_path / "out" / "log.csv")
    assert len(log["t"]) == 2, "the two readable images are frames of the run"


def test_run_logs_the_rival_frames_ratio_of_each_frame_as_the_chair_loop_perceives_it(tmp_path):
    """The frame log's frame_rival (frame_log.COLUMNS) is the perception's: yud-more P1020871, refused as an
    ambiguous scene (a frame 32 deg away has 95 % of the vote), logs its ratio beside the refusal; a corridor
    that passes logs the ratio its own detection gives (Pipeline.perceive on the same photograph)."""
    from wheelchair_vs import Camera, Pipeline
    from wheelchair_vs.config import default_control_params

    more = DATA / "yud-more"
    require(more / "ground_truth.json")
    folder = tmp_path / "frames"
    folder.mkdir()
    corridor = _yud() / "P1020816.jpg"
    for p in (corridor, more / "P1020871.jpg"):  # name order: the corridor first
        shutil.copy(p, folder / p.name)
    res = _cli("run", "--config", _still_chair(tmp_path, folder, more / "ground_truth.json"))
    assert res.returncode == 0, res.stderr
    log = read_log(tmp_path / "out" / "log.csv")
    assert list(log["status"]) == ["ok", "not_a_corridor"]
    assert 0.6 < log["frame_rival"][1] <= 1.0
    pipe = Pipeline(Camera.from_file(more / "ground_truth.json"), default_control_params())
    own = pipe.perceive(read_image_file(corridor), t=0.0).features.frame_rival
    assert own is not None and log["frame_rival"][0] == pytest.approx(own, abs=1e-6)

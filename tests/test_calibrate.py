"""`wheelchair-vs calibrate` on real image files: chessboards rendered with a known camera (intrinsics and
plumb_bob distortion) under known poses, written as PNG/JPEG, calibrated through the CLI, the camera_info YAML
read back through Camera.from_file."""
from __future__ import annotations

import math
import shutil

import cv2
import numpy as np
import pytest
import yaml

from wheelchair_vs import Camera
from wheelchair_vs.calibration import View, board_from_text, check_square, moved_enough, object_points
from wheelchair_vs.cli import main

W, H = 640, 480
FX, FY, CX, CY = 610.0, 604.0, 324.5, 236.0
DIST = np.array([-0.28, 0.09, 0.0008, -0.0006, 0.0])
K = np.array([[FX, 0, CX], [0, FY, CY], [0, 0, 1.0]])
BOARD = (9, 6)          # inner corners
SQUARE = 0.025          # [m]
PX = 40                 # texture pixels per square
SS = 2                  # supersampling of the rendering

# (rot x, rot y, rot z in deg; board centre X, Y, Z in m, camera frame)
POSES = [
    (0, 0, 0, 0.0, 0.0, 0.45), (25, 0, 0, 0.0, -0.03, 0.42), (-25, 0, 5, 0.0, 0.03, 0.42),
    (0, 30, 0, -0.15, 0.0, 0.5), (0, -30, -5, 0.15, 0.0, 0.5), (15, 20, 10, -0.15, -0.1, 0.5),
    (-15, -20, -10, 0.15, 0.1, 0.5), (20, -20, 0, 0.15, -0.1, 0.5), (-20, 20, 0, -0.15, 0.1, 0.5),
    (10, 10, 30, 0.0, 0.0, 0.36), (0, 0, 0, 0.0, 0.0, 0.75), (-30, 0, 0, 0.0, 0.0, 0.5),
]


def _texture() -> np.ndarray:
    """The board with a one-square white margin: (cols+3) x (rows+3) squares; inner corner (0, 0) is at
    texture pixel (2 PX, 2 PX)."""
    nx, ny = BOARD[0] + 3, BOARD[1] + 3
    tex = np.full((ny * PX, nx * PX), 255, np.uint8)
    for b in range(1, ny - 1):
        for a in range(1, nx - 1):
            if (a + b) % 2 == 0:
                tex[b * PX:(b + 1) * PX, a * PX:(a + 1) * PX] = 0
    return tex


def _rot(ax, ay, az) -> np.ndarray:
    rx, _ = cv2.Rodrigues(np.array([math.radians(ax), 0, 0]))
    ry, _ = cv2.Rodrigues(np.array([0, math.radians(ay), 0]))
    rz, _ = cv2.Rodrigues(np.array([0, 0, math.radians(az)]))
    return rx @ ry @ rz


def _pose(p):
    R = _rot(*p[:3])
    centre = np.array([(BOARD[0] - 1) * SQUARE / 2, (BOARD[1] - 1) * SQUARE / 2, 0.0])
    t = np.array(p[3:]) - R @ centre
    return R, t


def _normalized_rays(dist=DIST, fisheye=False) -> np.ndarray:
    """For each supersampled pixel of the distorted image, its undistorted normalized coordinates."""
    u, v = np.meshgrid((np.arange(W * SS) + 0.5) / SS - 0.5, (np.arange(H * SS) + 0.5) / SS - 0.5)
    pts = np.stack([u.ravel(), v.ravel()], axis=1).reshape(-1, 1, 2)
    crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 50, 1e-12)
    if fisheye:
        return cv2.fisheye.undistortPoints(pts, K, dist, criteria=crit).reshape(H * SS, W * SS, 2)
    n = cv2.undistortPointsIter(pts, K, dist, None, None, crit).reshape(H * SS, W * SS, 2)  # 4.x: the Iter variant
    return n


def render(pose, rays, tex, rng) -> np.ndarray:
    R, t = _pose(pose)
    Hn = np.column_stack([R[:, 0], R[:, 1], t])          # board (X, Y, 1) -> normalized image
    Hinv = np.linalg.inv(Hn)
    x, y = rays[..., 0], rays[..., 1]
    X = Hinv[0, 0] * x + Hinv[0, 1] * y + Hinv[0, 2]
    Y = Hinv[1, 0] * x + Hinv[1, 1] * y + Hinv[1, 2]
    Z = Hinv[2, 0] * x + Hinv[2, 1] * y + Hinv[2, 2]
    map_x = (X / Z / SQUARE * PX + 2 * PX - 0.5).astype(np.float32)
    map_y = (Y / Z / SQUARE * PX + 2 * PX - 0.5).astype(np.float32)
    big = cv2.remap(tex, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=110)
    img = cv2.resize(big, (W, H), interpolation=cv2.INTER_AREA).astype(np.float32)
    img = 30 + img * (190 / 255.0)                       # not pure black/white
    img = cv2.GaussianBlur(img, (0, 0), 0.6) + rng.normal(0, 2.0, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


def true_corners(pose, dist=DIST, fisheye=False) -> np.ndarray:
    from wheelchair_vs.calibration import object_points

    R, t = _pose(pose)
    rv, _ = cv2.Rodrigues(R)
    obj = object_points(BOARD, SQUARE).astype(np.float64)
    if fisheye:
        proj, _ = cv2.fisheye.projectPoints(obj.reshape(-1, 1, 3), rv, t, K, dist)
    else:
        proj, _ = cv2.projectPoints(obj, rv, t, K, dist)
    return proj.reshape(-1, 2)


def _write_boards(folder, dist=DIST, poses=POSES, fisheye=False):
    rays, tex, rng = _normalized_rays(dist, fisheye), _texture(), np.random.default_rng(7)
    for i, pose in enumerate(poses):
        c = true_corners(pose, dist, fisheye)
        assert c[:, 0].min() > 15 and c[:, 0].max() < W - 15 and c[:, 1].min() > 15 and c[:, 1].max() < H - 15, pose
        ext = "jpg" if i % 4 == 3 else "png"
        params = [cv2.IMWRITE_JPEG_QUALITY, 95] if ext == "jpg" else []
        assert cv2.imwrite(str(folder / f"view_{i:02d}.{ext}"), render(pose, rays, tex, rng), params)
    return folder


@pytest.fixture(scope="module")
def board_images(tmp_path_factory):
    """12 views: PNG and JPEG files in one folder."""
    return _write_boards(tmp_path_factory.mktemp("boards"))


def _run(capsys, *argv):
    rc = main(["calibrate", *map(str, argv)])
    out, err = capsys.readouterr()
    return rc, out, err


def _error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("wheelchair-vs calibrate: error:"), err
    return lines[0]


def test_rendering_puts_the_corners_where_the_camera_model_says(board_images):
    from wheelchair_vs.calibration import find_board

    img = cv2.imread(str(board_images / "view_00.png"), cv2.IMREAD_GRAYSCALE)
    found = find_board(img, BOARD)
    assert found is not None
    err = np.linalg.norm(found.reshape(-1, 2) - true_corners(POSES[0]), axis=1)
    assert err.mean() < 0.15, err.mean()


def test_calibrate_images_recovers_the_camera(board_images, tmp_path, capsys):
    out = tmp_path / "camera.yaml"
    preview = tmp_path / "preview"
    rc, stdout, err = _run(capsys, "--images", board_images, "--board", "9x6", "--square", SQUARE, "--out", out,
                           "--camera-name", "chair_cam", "--preview", preview)
    assert rc == 0, err
    cam = Camera.from_file(out)
    assert (cam.width, cam.height) == (W, H)
    assert cam.fx == pytest.approx(FX, rel=0.01)
    assert cam.fy == pytest.approx(FY, rel=0.01)
    assert cam.cx == pytest.approx(CX, rel=0.01)
    assert cam.cy == pytest.approx(CY, rel=0.01)
    assert cam.dist[0] == pytest.approx(DIST[0], abs=0.02)
    assert cam.dist[1] == pytest.approx(DIST[1], abs=0.04)
    doc = yaml.safe_load(out.read_text())
    for key in ("image_width", "image_height", "camera_name", "camera_matrix", "distortion_model",
                "distortion_coefficients", "rectification_matrix", "projection_matrix"):
        assert key in doc, key
    assert doc["camera_name"] == "chair_cam" and doc["distortion_model"] == "plumb_bob"
    assert (doc["camera_matrix"]["rows"], doc["camera_matrix"]["cols"], len(doc["camera_matrix"]["data"])) == (3, 3, 9)
    assert (doc["projection_matrix"]["rows"], doc["projection_matrix"]["cols"]) == (3, 4)
    assert len(doc["projection_matrix"]["data"]) == 12 and len(doc["distortion_coefficients"]["data"]) == 5
    assert doc["rectification_matrix"]["data"] == [1, 0, 0, 0, 1, 0, 0, 0, 1]
    # Same numbers through the project's reader as in the file.
    k = doc["camera_matrix"]["data"]
    assert (cam.fx, cam.fy, cam.cx, cam.cy) == (k[0], k[4], k[2], k[5])
    assert list(cam.dist) == pytest.approx(doc["distortion_coefficients"]["data"])
    text = out.read_text()
    assert text.startswith("# wheelchair-vs calibrate") and "board 9x6" in text and "square 0.025 m" in text
    assert "12 views" in text and "RMS reprojection error" in text
    rms = float(stdout.split("RMS reprojection error ")[1].split()[0])
    assert rms < 0.3, stdout
    assert "12 images, board 9x6 found in 12" in stdout and "coverage:" in stdout
    assert len(list(preview.glob("*.png"))) == 13  # 12 views + coverage.png
    assert err == ""  # good views, whole image covered: no warning


# A lens of OpenCV's rational model (numerator and denominator), and views of the board that reach the image's
# corners.
RATIONAL_DIST = np.array([0.8, -0.05, 0.0008, -0.0006, 0.0, 1.1, 0.1, 0.0])
CORNER_POSES = POSES + [
    (10, -15, 0, -0.16, -0.12, 0.62), (-10, 15, 0, 0.16, 0.12, 0.62), (-10, -15, 0, 0.16, -0.12, 0.62),
    (10, 15, 0, -0.16, 0.12, 0.62),
]


def _lens_error_px(dist_a, dist_b, K_b, margin=0.1, fisheye=False) -> float:
    """Largest pixel distance between the same rays through (K, dist_a) and (K_b, dist_b), over the rays of
    the image (a grid of K's pixels, `margin` of the size inside the border, where the boards' corners
    reach): rational coefficients are not unique, what they map is."""
    u, v = np.meshgrid(np.linspace(margin * W, (1 - margin) * W, 19), np.linspace(margin * H, (1 - margin) * H, 15))
    px = np.stack([u.ravel(), v.ravel()], 1).reshape(-1, 1, 2)
    crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 50, 1e-12)
    if fisheye:
        rays = cv2.fisheye.undistortPoints(px, K, dist_a, criteria=crit).reshape(-1, 2)
        pts = np.column_stack([rays, np.ones(len(rays))]).reshape(-1, 1, 3)
        back, _ = cv2.fisheye.projectPoints(pts, np.zeros(3), np.zeros(3), K_b, np.asarray(dist_b, float))
    else:
        rays = cv2.undistortPointsIter(px, K, dist_a, None, None, crit).reshape(-1, 2)
        pts = np.column_stack([rays, np.ones(len(rays))])
        back, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), K_b, np.asarray(dist_b, float))
    return float(np.max(np.linalg.norm(back.reshape(-1, 2) - px.reshape(-1, 2), axis=1)))


def test_calibrate_rational_recovers_a_wide_angle_lens_as_rational_polynomial(tmp_path, capsys):
    """Boards seen through a lens of OpenCV's rational model: --rational writes rational_polynomial with 8
    coefficients that map the image within 1 px of the true lens, and the file reads back as that camera."""
    (tmp_path / "boards").mkdir()
    boards = _write_boards(tmp_path / "boards", RATIONAL_DIST, CORNER_POSES)
    out = tmp_path / "rational.yaml"
    rc, stdout, err = _run(capsys, "--images", boards, "--board", "9x6", "--square", SQUARE, "--out", out,
                           "--rational")
    assert rc == 0, err
    assert "(rational_polynomial)" in stdout and ", k6 " in stdout
    doc = yaml.safe_load(out.read_text())
    assert doc["distortion_model"] == "rational_polynomial"
    assert doc["distortion_coefficients"]["cols"] == 8 and len(doc["distortion_coefficients"]["data"]) == 8
    cam = Camera.from_file(out)
    assert cam.distortion_model == "rational_polynomial" and len(cam.dist) == 8
    assert list(cam.dist) == pytest.approx(doc["distortion_coefficients"]["data"])
    assert cam.fx == pytest.approx(FX, rel=0.01) and cam.cx == pytest.approx(CX, abs=3.0)
    K_fit = np.array([[cam.fx, 0, cam.cx], [0, cam.fy, cam.cy], [0, 0, 1.0]])
    # within 1 px of the true lens over the image (intrinsics and distortion together: the fit's fx, cx alone
    # are 0.1-0.5 % off, 0.3-1 px at the border)
    assert _lens_error_px(RATIONAL_DIST, cam.dist, K_fit) < 1.0
    rms = float(stdout.split("RMS reprojection error ")[1].split()[0])
    assert rms < 0.3, stdout


FISHEYE_DIST = np.array([-0.05, 0.02, -0.01, 0.002])  # OpenCV's fisheye model, k1-k4


def test_calibrate_fisheye_recovers_a_fisheye_lens_as_equidistant(tmp_path, capsys):
    """Boards seen through a lens of OpenCV's fisheye model: --fisheye writes equidistant with k1-k4, which
    map the image within 1 px of the true lens, and the file reads back as a fisheye camera; --fisheye with
    --rational is refused naming both."""
    (tmp_path / "boards").mkdir()
    boards = _write_boards(tmp_path / "boards", FISHEYE_DIST, CORNER_POSES, fisheye=True)
    out = tmp_path / "fisheye.yaml"
    rc, stdout, err = _run(capsys, "--images", boards, "--board", "9x6", "--square", SQUARE, "--out", out, "--fisheye")
    assert rc == 0, err
    assert "(equidistant)" in stdout and ", k4 " in stdout
    doc = yaml.safe_load(out.read_text())
    assert doc["distortion_model"] == "equidistant" and len(doc["distortion_coefficients"]["data"]) == 4
    cam = Camera.from_file(out)
    assert cam.fisheye and cam.distortion_model == "equidistant" and len(cam.dist) == 4
    assert cam.fx == pytest.approx(FX, rel=0.01) and cam.cx == pytest.approx(CX, abs=3.0)
    K_fit = np.array([[cam.fx, 0, cam.cx], [0, cam.fy, cam.cy], [0, 0, 1.0]])
    assert _lens_error_px(FISHEYE_DIST, cam.dist, K_fit, fisheye=True) < 1.0
    rms = float(stdout.split("RMS reprojection error ")[1].split()[0])
    assert rms < 0.3, stdout
    rc, _, err = _run(capsys, "--images", boards, "--board", "9x6", "--square", SQUARE, "--out", tmp_path / "x.yaml",
                      "--fisheye", "--rational")
    assert rc == 2 and "--fisheye" in _error_line(err) and "--rational" in _error_line(err)


def test_poor_coverage_is_warned(board_images, tmp_path, capsys):
    folder = tmp_path / "centre"
    folder.mkdir()
    for i in (0, 1, 2, 10, 11):  # boards in the middle of the image only
        shutil.copy(next(board_images.glob(f"view_{i:02d}.*")), folder)
    rc, stdout, err = _run(capsys, "--images", folder, "--board", "9x6", "--square", SQUARE,
                           "--out", tmp_path / "c.yaml", "--min-views", 5)
    assert rc == 0, err
    assert "warning: few or no corners in the top-left" in err and "bottom-right" in err


def test_existing_out_needs_force(board_images, tmp_path, capsys):
    out = tmp_path / "camera.yaml"
    out.write_text("keep me\n")
    rc, _, err = _run(capsys, "--images", board_images, "--board", "9x6", "--square", SQUARE, "--out", out)
    assert rc == 2 and "--out" in _error_line(err) and "--force" in err and str(out) in err
    assert out.read_text() == "keep me\n"


def test_unreadable_image_is_counted_and_skipped(board_images, tmp_path, capsys):
    folder = tmp_path / "imgs"
    shutil.copytree(board_images, folder)
    (folder / "broken.png").write_bytes(b"not a png at all")
    jpg = next(folder.glob("*.jpg")).read_bytes()
    (folder / "cut.jpg").write_bytes(jpg[: len(jpg) // 2])  # a copy cut short
    blank = np.full((H, W), 180, np.uint8)
    cv2.imwrite(str(folder / "wall.png"), blank)
    out = tmp_path / "cam.yaml"
    rc, stdout, err = _run(capsys, "--images", folder, "--board", "9x6", "--square", SQUARE, "--out", out)
    assert rc == 0, err
    assert "15 images, board 9x6 found in 12; skipped 3: broken.png (unreadable: not an image" in stdout
    assert "cut.jpg (unreadable: truncated JPEG" in stdout and "wall.png (no board)" in stdout
    assert Camera.from_file(out).fx == pytest.approx(FX, rel=0.01)


def test_too_few_views(board_images, tmp_path, capsys):
    folder = tmp_path / "few"
    folder.mkdir()
    for p in sorted(board_images.iterdir())[:5]:
        shutil.copy(p, folder)
    out = tmp_path / "cam.yaml"
    rc, _, err = _run(capsys, "--images", folder, "--board", "9x6", "--square", SQUARE, "--out", out)
    line = _error_line(err)
    assert rc == 2 and "5 time(s)" in line and "at least 8" in line
    assert not out.exists()


def test_no_board_wrong_size(board_images, tmp_path, capsys):
    folder = tmp_path / "two"
    folder.mkdir()
    for p in sorted(board_images.iterdir())[:2]:
        shutil.copy(p, folder)
    # 10x7 is the count of squares, not of inner corners: the board is never found.
    rc, _, err = _run(capsys, "--images", folder, "--board", "10x7", "--square", SQUARE, "--out", tmp_path / "c.yaml")
    line = _error_line(err)
    assert rc == 2 and "10x7" in line and "0 time(s)" in line and "INNER" in line


@pytest.mark.parametrize("board", ["9", "9x", "axb", "2x6", "9x60"])
def test_bad_board(tmp_path, capsys, board):
    rc, _, err = _run(capsys, "--images", tmp_path, "--board", board, "--square", "0.025", "--out", tmp_path / "c.yaml")
    line = _error_line(err)
    assert rc == 2 and f"--board {board!r}" in line


@pytest.mark.parametrize("square", ["0", "-0.02", "25", "0.001", "nan", "big"])
def test_bad_square(tmp_path, capsys, square):
    rc, _, err = _run(capsys, "--images", tmp_path, "--board", "9x6", "--square", square, "--out", tmp_path / "c.yaml")
    line = _error_line(err)
    assert rc == 2 and f"--square {square!r}" in line


def test_argument_helpers():
    assert board_from_text("9x6") == (9, 6) and board_from_text(" 7X5 ") == (7, 5)
    assert check_square("0.025") == 0.025
    with pytest.raises(ValueError, match="0.025"):
        check_square(25)  # millimetres: the hint gives the metres
    c = (object_points(BOARD, 0.025)[:, :2] * 4000 + 100).reshape(-1, 1, 2).astype(np.float32)  # 800x500 px
    assert moved_enough(c, [], BOARD, (W, H), 0.1)
    assert not moved_enough(c + 5, [View("a", c)], BOARD, (W, H), 0.1)
    assert moved_enough(c + 50, [View("a", c)], BOARD, (W, H), 0.1)       # moved 50 px in x and y
    small = (c - c.mean(axis=0)) * 0.6 + c.mean(axis=0)
    assert moved_enough(small, [View("a", c)], BOARD, (W, H), 0.1)      # same place, smaller
    keystone = c.copy().reshape(BOARD[1], BOARD[0], 2)
    keystone[..., 0] = (keystone[..., 0] - keystone[..., 0].mean()) * np.linspace(0.7, 1.0, BOARD[1])[:, None] \
        + keystone[..., 0].mean()                                      # top row narrower: tilted about x
    assert moved_enough(keystone.reshape(-1, 1, 2), [View("a", c)], BOARD, (W, H), 0.1)


def test_calibrate_from_a_source_takes_diverse_views_and_writes_previews(board_images, tmp_path, capsys):
    # A folder source where each pose is seen twice in a row (a held board): the repeat is not taken.
    folder = tmp_path / "stream"
    folder.mkdir()
    for i, p in enumerate(sorted(board_images.iterdir())):
        img = cv2.imread(str(p), cv2.IMREAD_COLOR)
        cv2.imwrite(str(folder / f"f{2 * i:03d}.png"), img)
        cv2.imwrite(str(folder / f"f{2 * i + 1:03d}.png"), img)
    cv2.imwrite(str(folder / "f998.png"), np.full((H, W, 3), 128, np.uint8))  # no board in this frame
    (folder / "f999.png").write_bytes(b"garbage")                              # unreadable: skipped
    out, preview = tmp_path / "live.yaml", tmp_path / "pv"
    rc, stdout, err = _run(capsys, "--source", folder, "--board", "9x6", "--square", SQUARE, "--out", out,
                           "--views", 12, "--timeout", 60, "--preview", preview)
    assert rc == 0, err
    assert "view 12/12: f022.png" in stdout                  # every other frame: the repeats were skipped
    assert "23 frames read, board found in 23, 12 views taken" in stdout
    assert len(list(preview.glob("view_*.png"))) == 12 and (preview / "coverage.png").is_file()
    assert (preview / "latest.png").is_file()
    cam = Camera.from_file(out)
    assert cam.fx == pytest.approx(FX, rel=0.02) and cam.fy == pytest.approx(FY, rel=0.02)
    assert cam.cx == pytest.approx(CX, rel=0.02) and cam.cy == pytest.approx(CY, rel=0.02)


def test_source_that_ends_before_enough_views(board_images, tmp_path, capsys):
    folder = tmp_path / "short"
    folder.mkdir()
    for p in sorted(board_images.iterdir())[:4]:
        shutil.copy(p, folder)
    (folder / "zz.png").write_bytes(b"garbage")
    rc, out, err = _run(capsys, "--source", folder, "--board", "9x6", "--square", SQUARE, "--out", tmp_path / "c.yaml")
    line = _error_line(err)
    assert rc == 2 and "4 time(s) in 4 frames" in line and "at least 8" in line
    assert "4 frames read (1 unreadable, skipped), board found in 4, 4 views taken (stopped: end of source)" in out

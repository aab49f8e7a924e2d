"""Camera sources on real files: videos and image folders generated here, and the real photographs in
../shared/data. ROS topics are covered in test_ros_node.py, rosbags in test_ros_bag.py."""
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from wheelchair_vs import sources as src
from wheelchair_vs.ros import messages as msgs

from shared_data import DATA, require


def shared_data(name: str) -> Path:
    path = DATA / name
    require(path)
    return path


def marked_frame(i: int, w: int = 320, h: int = 240) -> np.ndarray:
    """A frame whose bright square sits at a column that encodes i."""
    img = np.full((h, w, 3), 30, np.uint8)
    x = 10 + 20 * i
    img[100:140, x:x + 16] = 230
    return img


def marked_index(img: np.ndarray) -> int:
    col = img.mean(axis=(0, 2)) if img.ndim == 3 else img.mean(axis=0)
    x = int(np.argmax(col > 0.5 * (col.max() + col.min())))
    return int(round((x - 10) / 20))


def write_video(path: Path, frames, fps: float) -> None:
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (w, h))
    assert writer.isOpened()
    for f in frames:
        writer.write(f)
    writer.release()


def test_image_folder_is_read_in_sorted_name_order_at_a_fixed_rate(tmp_path):
    order = [3, 0, 4, 1, 2]
    for i in order:  # written out of order
        cv2.imwrite(str(tmp_path / f"frame_{i:03d}.png"), marked_frame(i))
    (tmp_path / "notes.txt").write_text("not an image")
    with src.ImageFolderSource(tmp_path, fps=20.0) as s:
        frames = list(s)
    assert [marked_index(f.image) for f in frames] == [0, 1, 2, 3, 4]
    assert [f.stamp for f in frames] == pytest.approx([0.0, 0.05, 0.10, 0.15, 0.20])
    assert [Path(f.path).name for f in frames] == [f"frame_{i:03d}.png" for i in range(5)]
    assert s.info.frame_count == 5 and s.info.kind == "folder"


def test_image_folder_of_the_real_photographs():
    folder = shared_data("yud-indoor")
    expected = sorted(p.name for p in folder.glob("*.jpg"))
    with src.open_source(folder, fps=10.0) as s:
        assert isinstance(s, src.ImageFolderSource)
        frames = list(s)
    assert [Path(f.path).name for f in frames] == expected and len(frames) == 14
    for f in frames:
        assert f.image.shape == (480, 640, 3) and f.image.dtype == np.uint8
        assert np.array_equal(f.image, cv2.imread(f.path))
    assert frames[-1].stamp == pytest.approx(13 / 10.0)


def test_image_folder_pattern_selects_the_frames():
    folder = shared_data("cmu-corridor")
    frames = list(src.open_source(folder, pattern="rgb_*.png"))
    assert [Path(f.path).name for f in frames] == ["rgb_0115.png", "rgb_0185.png"]
    with pytest.raises(src.SourceError, match="no images"):
        src.ImageFolderSource(folder, pattern="depth_*.png")


def test_image_folder_realtime_paces_delivery_to_its_rate(tmp_path):
    for i in range(5):
        cv2.imwrite(str(tmp_path / f"{i}.png"), marked_frame(i))
    t0 = time.monotonic()
    frames = list(src.ImageFolderSource(tmp_path, fps=25.0, realtime=True))
    assert len(frames) == 5
    assert time.monotonic() - t0 >= 4 / 25.0 - 0.01


def test_empty_or_missing_folder_is_a_clear_error(tmp_path):
    with pytest.raises(src.SourceError, match="no images"):
        src.ImageFolderSource(tmp_path)
    with pytest.raises(FileNotFoundError, match="not found"):
        src.open_source(tmp_path / "missing")


def test_video_file_frames_and_timestamps(tmp_path):
    path = tmp_path / "marks.avi"
    write_video(path, [marked_frame(i) for i in range(8)], fps=12.0)
    with src.open_source(path) as s:
        assert isinstance(s, src.VideoFileSource)
        assert s.info.fps == pytest.approx(12.0) and s.info.frame_count == 8
        frames = list(s)
    assert [marked_index(f.image) for f in frames] == list(range(8))
    assert [f.stamp for f in frames] == pytest.approx([i / 12.0 for i in range(8)])


def test_video_of_the_real_photographs_keeps_their_content(tmp_path):
    photos = sorted(shared_data("yud-indoor").glob("*.jpg"))[:4]
    images = [cv2.imread(str(p)) for p in photos]
    path = tmp_path / "photos.avi"
    write_video(path, images, fps=5.0)
    frames = list(src.VideoFileSource(path))
    assert len(frames) == 4
    for f, img in zip(frames, images):
        assert f.image.shape == img.shape
        assert np.abs(f.image.astype(int) - img.astype(int)).mean() < 6.0  # MJPG re-compression only


def test_capture_reports_requested_and_granted_size_and_times_out_when_the_stream_stops(tmp_path):
    path = tmp_path / "stream.avi"
    write_video(path, [marked_frame(i) for i in range(5)], fps=30.0)
    cap = src.CaptureSource(str(path), width=160, height=120, fps=60, timeout=0.2, api=cv2.CAP_FFMPEG,
                            fourcc="YUYV")
    try:
        assert cap.info.requested == {"fourcc": "YUYV", "width": 160, "height": 120, "fps": 60.0}
        assert cap.info.granted["fourcc"] == "MJPG" and cap.info.granted["fps"] == 30.0  # the file, not the request
        assert (cap.info.granted["width"], cap.info.granted["height"]) == (320, 240)  # what the "driver" gave
        assert "requested 160x120" in cap.info.summary() and "granted 320x240" in cap.info.summary()
        first = cap.read()
        assert first.image.shape == (240, 320, 3)
        assert abs(first.stamp - time.time()) < 5.0  # capture timestamps are wall-clock times
        # The grabber keeps only the newest frame; once the stream ends, read() times out instead of blocking.
        t0 = time.monotonic()
        with pytest.raises(src.SourceTimeout, match="no frame within"):
            for _ in range(10):
                cap.read()
        assert time.monotonic() - t0 < 10 * 0.2 + 1.0
    finally:
        cap.close()


def test_missing_camera_device_is_a_clear_error():
    with pytest.raises(src.SourceError, match="could not be opened"):
        src.open_source("/dev/video97", timeout=0.2)


def test_gstreamer_pipeline_opens_or_says_that_opencv_lacks_gstreamer():
    pipeline = "videotestsrc num-buffers=3 ! video/x-raw,width=64,height=48 ! videoconvert ! appsink"
    if src.gstreamer_available():
        with src.open_source(pipeline, timeout=2.0) as s:
            assert isinstance(s, src.GStreamerSource)
            assert s.read().image.shape[:2] == (48, 64)
    else:
        with pytest.raises(src.SourceError, match="no GStreamer support"):
            src.open_source(pipeline)


class _Msg:
    """The fields of a sensor_msgs/Image (the real class is used in the ROS tests)."""

    def __init__(self, img, encoding, pad=0):
        h, w = img.shape[:2]
        ch = 1 if img.ndim == 2 else img.shape[2]
        row = w * ch * img.dtype.itemsize
        buf = np.zeros((h, row + pad), np.uint8)
        buf[:, :row] = np.ascontiguousarray(img).view(np.uint8).reshape(h, row)
        self.height, self.width, self.encoding, self.step = h, w, encoding, row + pad
        self.is_bigendian = 0
        self.data = buf.tobytes()


def test_ros_image_encodings_convert_without_cv_bridge():
    bgr = cv2.imread(str(sorted(shared_data("yud-indoor").glob("*.jpg"))[0]))
    assert np.array_equal(msgs.image_from_msg(_Msg(bgr, "bgr8", pad=8)), bgr)        # padded rows
    assert np.array_equal(msgs.image_from_msg(_Msg(bgr[:, :, ::-1], "rgb8")), bgr)
    bgra = cv2.cvtColor(bgr, cv2.COLOR_BGR2BGRA)
    assert np.array_equal(msgs.image_from_msg(_Msg(bgra, "bgra8")), bgr)
    gray = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
    assert np.array_equal(msgs.image_from_msg(_Msg(gray, "mono8", pad=3)), gray)
    assert np.array_equal(msgs.image_from_msg(_Msg(gray.astype(np.uint16) * 256, "mono16")), gray)


def test_bad_ros_images_are_rejected_with_the_reason():
    img = np.zeros((4, 6, 3), np.uint8)
    with pytest.raises(src.SourceError, match="unsupported image encoding"):
        msgs.image_from_msg(_Msg(img, "yuv422"))
    m = _Msg(img, "bgr8")
    m.data = m.data[:-5]
    with pytest.raises(src.SourceError, match="inconsistent"):
        msgs.image_from_msg(m)

"""GStreamerSource on real GStreamer pipelines (PyGObject, installed by scripts/setup.sh): test sources,
stride padding, a video file through decodebin, bad pipelines, end of stream, stalls, errors and close()."""
import subprocess
import sys
import time

import cv2
import numpy as np
import pytest

from test_sources import marked_frame, marked_index, shared_data, write_video
from wheelchair_vs import sources as src

Gst, _, GstVideo = src.gst_modules()  # not gi directly: gst_modules orders the C++ unwinders first

TEST_CAPS = "video/x-raw,width=320,height=240,framerate=30/1"


def read_all(source, limit: int = 1000) -> list:
    """Every frame up to end of stream; fails instead of looping when the source never ends."""
    frames = []
    for _ in range(limit):
        frame = source.read()
        if frame is None:
            return frames
        frames.append(frame)
    pytest.fail(f"{source.info.description}: no end of stream after {limit} frames")


def test_gstreamer_is_available_through_pygobject():
    assert src.gstreamer_available()


def test_test_source_delivers_every_frame_as_bgr_with_rising_wall_clock_stamps():
    n = 12
    t0 = time.time()
    with src.GStreamerSource(f"videotestsrc num-buffers={n} ! {TEST_CAPS}", timeout=2.0) as s:
        assert s.appended and s.text.endswith("appsink name=wvs_sink")
        assert s.info.kind == "gstreamer" and s.info.description == f"videotestsrc num-buffers={n} ! {TEST_CAPS}"
        assert s.info.granted == {"width": 320, "height": 240, "fps": 30.0}
        assert s.info.fps == 30.0 and "(320x240 @ 30 fps)" in s.info.summary()
        frames = read_all(s)
        assert s.dropped == 0
    assert len(frames) == n
    assert [f.index for f in frames] == list(range(n))
    for f in frames:
        assert f.image.shape == (240, 320, 3) and f.image.dtype == np.uint8
        assert f.image.flags.c_contiguous and f.image.flags.writeable and f.image.flags.owndata
    stamps = np.array([f.stamp for f in frames])
    assert np.all(np.diff(stamps) > 0)
    assert t0 - 0.1 < stamps[0] and stamps[-1] < time.time() + 0.1  # wall clock, as CaptureSource
    # sync=true on a non-live source: played at its 30 fps, so 12 frames span about 11/30 s
    assert stamps[-1] - stamps[0] == pytest.approx((n - 1) / 30.0, abs=0.15)
    # receipt is on the loop's monotonic clock (the stamp stays the source's): rising, and recent
    received = np.array([f.received for f in frames])
    assert np.all(np.diff(received) >= 0) and abs(received[-1] - time.monotonic()) < 5.0


@pytest.mark.parametrize("rgb", [(0x10, 0x20, 0x30), (0xff, 0x00, 0x80)])
def test_odd_width_rows_are_unpadded_and_the_colour_is_exact(rgb):
    r, g, b = rgb
    width, height = 321, 241
    caps = f"video/x-raw,width={width},height={height},framerate=30/1"
    info = GstVideo.VideoInfo.new_from_caps(Gst.Caps.from_string(caps + ",format=BGR"))
    assert info.stride[0] == 964 != 3 * width  # the buffer rows carry a padding byte
    text = (f"videotestsrc num-buffers=2 pattern=solid-color foreground-color=0xff{r:02x}{g:02x}{b:02x} ! "
            f"{caps}")
    with src.GStreamerSource(text, timeout=2.0) as s:
        frames = read_all(s)
    assert len(frames) == 2
    for f in frames:
        assert f.image.shape == (height, width, 3)
        assert np.array_equal(np.unique(f.image.reshape(-1, 3), axis=0), [[b, g, r]])  # every pixel, BGR


def test_image_from_sample_follows_the_stride_and_offset_of_the_video_meta():
    width, height, stride, offset = 5, 3, 20, 7
    image = np.arange(height * width * 3, dtype=np.uint8).reshape(height, width, 3)
    raw = np.full(offset + stride * height, 0xEE, np.uint8)  # padding bytes that must not show
    for y in range(height):
        raw[offset + y * stride: offset + y * stride + 3 * width] = image[y].ravel()
    buf = Gst.Buffer.new_wrapped(raw.tobytes())
    GstVideo.buffer_add_video_meta_full(buf, GstVideo.VideoFrameFlags.NONE, GstVideo.VideoFormat.BGR, width,
                                        height, 1, [offset, 0, 0, 0], [stride, 0, 0, 0])
    caps = Gst.Caps.from_string(f"video/x-raw,format=BGR,width={width},height={height}")
    out = src.image_from_sample(Gst.Sample.new(buf, caps, None, None))
    assert np.array_equal(out, image) and out.flags.owndata
    with pytest.raises(src.SourceError, match="expected video/x-raw,format=BGR"):
        src.image_from_sample(Gst.Sample.new(buf, Gst.Caps.from_string(
            f"video/x-raw,format=RGBA,width={width},height={height}"), None, None))
    short = Gst.Buffer.new_wrapped(bytes(10))
    with pytest.raises(src.SourceError, match="inconsistent with its caps: 5x3"):
        src.image_from_sample(Gst.Sample.new(short, caps, None, None))


def test_video_file_through_decodebin_keeps_order_and_content(tmp_path):
    path = tmp_path / "marks.avi"
    write_video(path, [marked_frame(i) for i in range(8)], fps=30.0)  # MJPG in AVI, OpenCV's writer
    with src.GStreamerSource(f"filesrc location={path} ! decodebin", timeout=2.0) as s:
        assert s.info.granted == {"width": 320, "height": 240, "fps": 30.0}
        frames = read_all(s)
    assert [marked_index(f.image) for f in frames] == list(range(8))
    for f, i in zip(frames, range(8)):
        assert np.abs(f.image.astype(int) - marked_frame(i).astype(int)).mean() < 3.0


def test_video_of_the_real_photographs_matches_opencvs_decoding(tmp_path):
    photos = sorted(shared_data("yud-indoor").glob("*.jpg"))[:3]
    images = [cv2.imread(str(p)) for p in photos]
    path = tmp_path / "photos.avi"
    write_video(path, images, fps=10.0)
    with src.GStreamerSource(f'filesrc location="{path}" ! decodebin ! videoconvert ! appsink', 2.0) as s:
        assert not s.appended  # the user's appsink, its caps forced to BGR
        gst_frames = [f.image for f in read_all(s)]
    cv_frames = [f.image for f in src.VideoFileSource(path)]
    assert len(gst_frames) == len(cv_frames) == 3
    for g, c, img in zip(gst_frames, cv_frames, images):
        assert g.shape == c.shape == img.shape
        assert np.abs(g.astype(int) - c.astype(int)).mean() < 3.0   # two JPEG decoders and colour converters
        assert np.abs(g.astype(int) - img.astype(int)).mean() < 6.0  # plus the MJPG re-compression


def test_the_users_appsink_is_used_with_bgr_caps_and_its_own_properties():
    text = f"videotestsrc num-buffers=3 ! {TEST_CAPS},format=I420 ! videoconvert ! appsink name=mine sync=false"
    with src.GStreamerSource(text, timeout=2.0) as s:
        assert not s.appended and s.text == text
        sink = s.pipeline.get_by_name("mine")
        assert sink.get_property("caps").to_string() == "video/x-raw, format=(string)BGR"
        assert sink.get_property("sync") is False and sink.get_property("max-buffers") == 1
        assert s.pipeline.get_by_name(src.GST_SINK_NAME) is None
        assert s.read().image.shape == (240, 320, 3)


def test_a_live_pipeline_gets_an_unsynchronised_sink():
    with src.GStreamerSource(f"videotestsrc is-live=true ! {TEST_CAPS}", timeout=1.0) as s:
        assert s.live
        assert s.pipeline.get_by_name(src.GST_SINK_NAME).get_property("sync") is False
        assert s.read().image.shape == (240, 320, 3)
    with src.GStreamerSource(f"videotestsrc num-buffers=1 ! {TEST_CAPS}", timeout=1.0) as s:
        assert not s.live and s.pipeline.get_by_name(src.GST_SINK_NAME).get_property("sync") is True


def test_the_words_of_a_pipeline_decide_whether_an_appsink_is_appended():
    assert src.GStreamerSource.names_appsink("v4l2src ! videoconvert ! appsink drop=true")
    assert src.GStreamerSource.names_appsink("videotestsrc!appsink")
    assert not src.GStreamerSource.names_appsink("filesrc location=/tmp/appsink.avi ! decodebin")
    assert not src.GStreamerSource.names_appsink('filesrc location="my appsink.avi" ! decodebin')


@pytest.mark.parametrize("text, message", [
    ("videotestsrc ! nosuchelement", 'could not be parsed: no element "nosuchelement"'),
    ("videotestsrc pattern=plaid", 'could not be parsed: could not set property "pattern"'),
    ("videotestsrc ! ! videoconvert", "could not be parsed: syntax error"),
    ("videotestsrc ! fakesink", "could not be parsed: could not link fakesink"),
    ("videotestsrc ! tee name=t ! queue ! appsink t. ! queue ! appsink", "needs exactly one appsink, found 2"),
    ("v4l2src device=/dev/video97", r"set to PLAYING: v4l2src\d+: Cannot identify device '/dev/video97'"),
    ("filesrc location=/nonexistent/ride.avi ! decodebin", 'No such file "/nonexistent/ride.avi"'),
    ("videotestsrc ! video/x-raw,format=GRAY8 ! appsink", "not-negotiated.*put videoconvert before it"),
])
def test_a_bad_pipeline_is_a_source_error_naming_it_and_gstreamers_reason(text, message):
    t0 = time.monotonic()
    with pytest.raises(src.SourceError, match=message) as err:
        src.GStreamerSource(text, timeout=0.5)
    assert f"GStreamer pipeline {text!r}"[:-1] in str(err.value)  # the text, maybe with the appended sink
    assert time.monotonic() - t0 < 2.0


def test_a_pipeline_that_never_prerolls_is_an_error_within_the_open_timeout():
    t0 = time.monotonic()  # a valve that drops everything: PAUSED is never reached
    with pytest.raises(src.SourceError, match="did not reach PLAYING within 0.5 s"):
        src.GStreamerSource(f"videotestsrc ! {TEST_CAPS} ! valve drop=true", timeout=0.5, open_timeout=0.5)
    assert time.monotonic() - t0 < 2.0


def test_the_open_source_string_with_a_bang_is_a_gstreamer_source():
    with src.open_source(f"videotestsrc num-buffers=2 ! {TEST_CAPS}", timeout=1.0) as s:
        assert isinstance(s, src.GStreamerSource) and len(read_all(s)) == 2


def test_end_of_stream_is_none_at_once_and_stays_none():
    with src.GStreamerSource(f"videotestsrc num-buffers=3 ! {TEST_CAPS}", timeout=5.0) as s:
        assert len(read_all(s)) == 3
        t0 = time.monotonic()
        assert s.read() is None and s.read() is None
        assert time.monotonic() - t0 < 0.5  # not the 5 s timeout: the end is known


def test_a_stalled_pipeline_times_out_within_the_timeout():
    text = f"videotestsrc is-live=true ! {TEST_CAPS} ! valve name=gate ! videoconvert ! appsink"
    with src.GStreamerSource(text, timeout=0.3) as s:
        assert s.read().image.shape == (240, 320, 3)
        s.pipeline.get_by_name("gate").set_property("drop", True)  # the camera stops delivering
        t0 = time.monotonic()
        with pytest.raises(src.SourceTimeout, match=r"no frame within 0\.300 s"):
            for _ in range(30):  # at most the one frame already on its way, then the timeout
                s.read()
        assert time.monotonic() - t0 < 0.3 + 0.1 + 0.5
        t0 = time.monotonic()
        with pytest.raises(src.SourceTimeout, match=r"no frame within 0\.100 s"):
            s.read(timeout=0.1)  # the per-call timeout wins
        assert 0.09 < time.monotonic() - t0 < 0.5


def test_an_error_while_running_times_out_and_names_gstreamers_message():
    text = f"videotestsrc is-live=true ! capsfilter name=f caps={TEST_CAPS} ! videoconvert ! appsink"
    with src.GStreamerSource(text, timeout=0.3) as s:
        assert s.read().image.shape == (240, 320, 3)
        s.pipeline.get_by_name("f").set_property("caps", Gst.Caps.from_string("image/jpeg"))  # unreachable
        t0 = time.monotonic()
        with pytest.raises(src.SourceTimeout, match="no frame within 0.300 s.*not-negotiated"):
            for _ in range(30):
                s.read()
        assert time.monotonic() - t0 < 0.3 + 0.1 + 0.5
        with pytest.raises(src.SourceTimeout, match="not-negotiated"):  # and keeps saying so
            s.read()


def test_close_sets_the_pipeline_to_null_and_is_idempotent():
    s = src.GStreamerSource(f"videotestsrc is-live=true ! {TEST_CAPS}", timeout=1.0)
    assert s.read() is not None
    t0 = time.monotonic()
    s.close()
    s.close()
    assert time.monotonic() - t0 < 1.0
    assert s.pipeline.get_state(0)[1] == Gst.State.NULL
    assert not s._thread.is_alive()
    t0 = time.monotonic()
    s.read()  # at most the last frame, then the end
    assert s.read() is None and time.monotonic() - t0 < 0.5
    with src.GStreamerSource(f"videotestsrc num-buffers=1 ! {TEST_CAPS}") as s2:
        pass
    s2.close()  # after the context manager closed it
    assert s2.pipeline.get_state(0)[1] == Gst.State.NULL


def test_without_pygobject_the_error_names_the_apt_packages():
    code = ("import sys; sys.modules['gi'] = None  # as on a machine without python3-gi\n"
            "from wheelchair_vs import sources as src\n"
            "print(src.gstreamer_available())\n"
            "src.open_source('v4l2src ! videoconvert ! appsink')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode != 0 and out.stdout.strip() == "False"
    assert "SourceError: no GStreamer support" in out.stderr
    assert "apt-get install python3-gi gir1.2-gstreamer-1.0 gir1.2-gst-plugins-base-1.0" in out.stderr


def test_cpp_exceptions_are_still_caught_after_gstreamer_started():
    # libgstreamer brings libunwind; without gst_modules' fix this sequence crashed (SIGSEGV / abort).
    code = ("import cv2\n"
            "from wheelchair_vs import sources, ControlParams, AssistanceController\n"
            "with sources.GStreamerSource('videotestsrc num-buffers=1 ! video/x-raw,width=64,height=48') as s:\n"
            "    assert s.read().image.shape == (48, 64, 3)\n"
            "params = ControlParams.paper_defaults()\n"
            "params.corridor_width = 0.1\n"
            "try:\n"
            "    AssistanceController(params)\n"
            "except Exception as exc:\n"
            "    print('caught', type(exc).__name__)\n"
            "import matplotlib\n"
            "matplotlib.use('Agg')\n"
            "import matplotlib.pyplot  # its ft2font throws and catches C++ exceptions while loading\n"
            "print('alive')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["caught", "WheelchairVsError", "alive"]

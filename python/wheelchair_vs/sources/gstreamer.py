"""GStreamer through PyGObject (gi.repository.Gst): the pipeline's own streaming threads feed an appsink, one
grabber thread of ours pulls from it, so that a stalled pipeline cannot block read()."""
from __future__ import annotations

import shlex
import threading
import time
from typing import Optional

import numpy as np

from .frame_source import SourceError, SourceInfo
from .live import _GrabberSource

GST_APT_PACKAGES = ("python3-gi", "gir1.2-gstreamer-1.0", "gir1.2-gst-plugins-base-1.0",
                    "gstreamer1.0-plugins-base", "gstreamer1.0-plugins-good")
GST_SINK_NAME = "wvs_sink"                       # name of the appsink appended by GStreamerSource
GST_BGR_TAIL = f"videoconvert ! video/x-raw,format=BGR ! appsink name={GST_SINK_NAME}"
_gst_modules: Optional[tuple] = None


def _unwinder_first() -> None:
    """Puts libgcc_s in the global symbol scope before libgstreamer brings libunwind there.

    Debian's libgstreamer links libunwind, which exports ``_Unwind_*`` too; once it is global, C++ code already
    loaded (cv2, ``wheelchair_vs._core``, matplotlib's ft2font) mixes the two unwinders and a C++ exception
    aborts or crashes the process instead of being caught (measured here: cv2, then ``Gst.init``, then any
    exception thrown by ``_core`` → SIGSEGV). With libgcc_s global first, every lookup finds libgcc_s.
    """
    import ctypes

    try:
        ctypes.CDLL("libgcc_s.so.1", mode=ctypes.RTLD_GLOBAL)
    except OSError:  # not a glibc/libgcc system: nothing to order
        pass


def gst_modules() -> tuple:
    """``(Gst, GstApp, GstVideo)``, initialised once; :class:`SourceError` naming the apt packages if missing.

    Use this rather than ``Gst.init`` in a process that also runs C++ code (see :func:`_unwinder_first`).
    """
    global _gst_modules
    if _gst_modules is None:
        install = f"apt-get install {' '.join(GST_APT_PACKAGES)}"
        _unwinder_first()
        try:
            import gi

            for name in ("Gst", "GstApp", "GstVideo"):
                gi.require_version(name, "1.0")
            from gi.repository import Gst, GstApp, GstVideo
        except (ImportError, ValueError) as exc:
            raise SourceError(f"no GStreamer support: PyGObject's GStreamer bindings could not be imported "
                              f"({exc}); install them with: {install}") from None
        if not Gst.is_initialized():
            Gst.init(None)
        for factory in ("appsink", "videoconvert"):
            if Gst.ElementFactory.find(factory) is None:
                raise SourceError(f"no GStreamer support: element {factory!r} is missing; install: {install}")
        _gst_modules = (Gst, GstApp, GstVideo)
    return _gst_modules


def gstreamer_available() -> bool:
    """True when GStreamer can be used from Python (PyGObject's Gst, GstApp, GstVideo, appsink, videoconvert)."""
    try:
        gst_modules()
    except SourceError:
        return False
    return True


def image_from_sample(sample) -> np.ndarray:
    """A ``Gst.Sample`` of BGR video → HxWx3 uint8 BGR (a copy owned by numpy; row stride padding removed).

    Rows are read at the stride of the buffer's ``GstVideoMeta`` when it has one, else at the stride that the
    caps imply (``GstVideo.VideoInfo``: rows of a 321-px BGR image are 964 bytes, not 963).
    """
    Gst, _, GstVideo = gst_modules()
    caps, buf = sample.get_caps(), sample.get_buffer()
    if caps is None or buf is None:
        raise SourceError("GStreamer sample without caps or buffer")
    info = GstVideo.VideoInfo.new_from_caps(caps)
    if info is None or info.finfo.format != GstVideo.VideoFormat.BGR:
        raise SourceError(f"GStreamer sample caps {caps.to_string()!r}: expected video/x-raw,format=BGR")
    w, h, stride, offset = info.width, info.height, info.stride[0], info.offset[0]
    meta = GstVideo.buffer_get_video_meta(buf)
    if meta is not None:
        w, h, stride, offset = meta.width, meta.height, meta.stride[0], meta.offset[0]
    size = buf.get_size()
    needed = offset + stride * (h - 1) + 3 * w  # the last row needs no padding
    if w <= 0 or h <= 0 or stride < 3 * w or size < needed:
        raise SourceError(f"GStreamer BGR buffer inconsistent with its caps: {w}x{h}, stride {stride} B, "
                          f"offset {offset} B, {size} B")
    data = buf.extract_dup(offset, needed - offset)  # copied out: no mapped memory is kept
    rows = np.frombuffer(data, np.uint8)
    return np.lib.stride_tricks.as_strided(rows, shape=(h, w, 3), strides=(stride, 3, 1), writeable=False).copy()


class GStreamerSource(_GrabberSource):
    """A GStreamer pipeline (PyGObject) whose appsink gives HxWx3 uint8 BGR frames.

    The sink rule, so that frames are always BGR:

    - no word of the text is ``appsink`` → `` ! videoconvert ! video/x-raw,format=BGR ! appsink
      name=wvs_sink`` is appended (``v4l2src device=/dev/video0`` is enough);
    - one ``appsink`` (OpenCV style, ``... ! videoconvert ! appsink sync=false``) → it is used, its ``caps`` set
      to ``video/x-raw,format=BGR``, so the text must convert before it; its other properties are kept;
    - two or more → :class:`SourceError`.

    Every sink is set to ``max-buffers=1 drop=true`` and the grabber keeps only the newest frame, like the other
    live sources: a slow reader drops frames, it never sees old ones. The appended sink has ``sync=false`` when
    the pipeline is live (a camera: frames as soon as captured) and GStreamer's ``sync=true`` otherwise (a file
    or ``videotestsrc`` plays at its own rate). Stamps are wall-clock arrival times (``time.time()`` as the
    frame leaves the appsink) in [s], as for :class:`CaptureSource`.

    ``read`` returns None once the pipeline reached end-of-stream (``num-buffers``, ``filesrc``) and its last
    frame was read; it raises :class:`SourceTimeout` after ``timeout`` [s] without a frame (a stalled pipeline,
    or one stopped by an error, whose message the exception carries). Opening waits up to ``open_timeout`` [s]
    for PLAYING and negotiated caps; ``info.granted`` holds the negotiated width, height [px] and fps [Hz].
    ``pipeline`` is the ``Gst.Pipeline`` itself, ``text`` the text parsed, ``live`` whether it is live.
    """

    def __init__(self, pipeline: str, timeout: float = 1.0, open_timeout: float = 5.0) -> None:
        super().__init__(timeout)
        if open_timeout <= 0:
            raise ValueError(f"open_timeout must be > 0 s, got {open_timeout}")
        Gst, GstApp, _ = gst_modules()
        self._closed = True  # until the pipeline is built
        self.text = str(pipeline).strip()
        self.appended = False  # whether the sink rule appended GST_BGR_TAIL
        self.live = False
        self.pipeline, sink = self._build(Gst, GstApp)
        self._sink = sink
        self._bus = self.pipeline.get_bus()
        self._closed = False
        try:
            caps = self._start(Gst, float(open_timeout))
        except BaseException:
            self.pipeline.set_state(Gst.State.NULL)
            self._closed = True
            raise
        self.info = SourceInfo(kind="gstreamer", description=str(pipeline), granted=self._granted(caps))
        self.info.fps = self.info.granted["fps"] or None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._grab_loop, name="wvs-gstreamer", daemon=True)
        self._thread.start()

    # -- set-up ------------------------------------------------------------------------------------------------
    def _parse(self, Gst, text: str):
        try:
            return Gst.parse_launch(text)
        except Exception as exc:  # GLib.Error: syntax, unknown element or property, link failure
            raise SourceError(f"GStreamer pipeline {text!r} could not be parsed: "
                              f"{getattr(exc, 'message', exc)}") from None

    @staticmethod
    def _appsinks(element, Gst, GstApp) -> list:
        """The appsink elements of ``element``, searched through nested bins."""
        if not isinstance(element, Gst.Bin):  # a single element
            return [element] if isinstance(element, GstApp.AppSink) else []
        found, it = [], element.iterate_recurse()
        while True:
            result, child = it.next()
            if result == Gst.IteratorResult.RESYNC:
                found = []
                it.resync()
            elif result != Gst.IteratorResult.OK:
                return found
            elif isinstance(child, GstApp.AppSink):
                found.append(child)

    @staticmethod
    def names_appsink(text: str) -> bool:
        """True when a word of the pipeline text is the element name ``appsink`` (quotes and ``!`` respected)."""
        lexer = shlex.shlex(text, posix=True, punctuation_chars="!")
        lexer.whitespace_split = True
        try:
            return "appsink" in list(lexer)
        except ValueError:  # unbalanced quotes: GStreamer's parser will say so
            return False

    def _build(self, Gst, GstApp) -> tuple:
        """Parses ``self.text`` by the sink rule; ``(pipeline, appsink)``, ``self.text`` the text parsed."""
        self.appended = not self.names_appsink(self.text)
        if self.appended:
            self.text = f"{self.text} ! {GST_BGR_TAIL}"
        parsed = self._parse(Gst, self.text)
        sinks = self._appsinks(parsed, Gst, GstApp)
        if len(sinks) != 1 or not isinstance(parsed, Gst.Pipeline):
            names = ", ".join(s.get_name() for s in sinks)
            raise SourceError(f"GStreamer pipeline {self.text!r}: needs exactly one appsink, found "
                              f"{len(sinks)} ({names or 'none'})")
        sink = sinks[0]
        sink.set_property("caps", Gst.Caps.from_string("video/x-raw,format=BGR"))
        sink.set_property("max-buffers", 1)
        sink.set_property("drop", True)
        return parsed, sink

    def _bus_error(self, Gst, wait: float = 0.0) -> Optional[str]:
        """The first error message on the bus within ``wait`` [s] (others are discarded), or None."""
        msg = self._bus.timed_pop_filtered(int(wait * Gst.SECOND), Gst.MessageType.ERROR)
        if msg is None:
            return None
        err, debug = msg.parse_error()
        text = f"{msg.src.get_name() if msg.src else '?'}: {err.message}"
        if debug:
            text += f" ({debug.splitlines()[-1]})"
        if "not-negotiated" in text:
            text += "; the appsink takes video/x-raw,format=BGR: put videoconvert before it"
        return text

    def _fail(self, what: str, Gst) -> SourceError:
        error = self._bus_error(Gst, wait=0.5)  # a failed preroll can be reported before its error is posted
        return SourceError(f"GStreamer pipeline {self.text!r} {what}" + (f": {error}" if error else ""))

    def _start(self, Gst, open_timeout: float):
        """Sets PLAYING, waits for it and for the appsink's negotiated caps (≤ ``open_timeout`` [s])."""
        deadline = time.monotonic() + open_timeout
        paused = self.pipeline.set_state(Gst.State.PAUSED)  # NO_PREROLL here is how a live pipeline says so
        self.live = paused == Gst.StateChangeReturn.NO_PREROLL
        if self.live and self.appended:  # a camera's frames as soon as captured, not one latency later
            self._sink.set_property("sync", False)
        if paused == Gst.StateChangeReturn.FAILURE or \
                self.pipeline.set_state(Gst.State.PLAYING) == Gst.StateChangeReturn.FAILURE:
            raise self._fail("could not be set to PLAYING", Gst)
        result, _, _ = self.pipeline.get_state(int(open_timeout * Gst.SECOND))
        if result == Gst.StateChangeReturn.FAILURE:
            raise self._fail("could not reach PLAYING", Gst)
        if result == Gst.StateChangeReturn.ASYNC:
            raise self._fail(f"did not reach PLAYING within {open_timeout:g} s", Gst)
        pad = self._sink.get_static_pad("sink")
        while True:  # a live source reaches PLAYING before it negotiates
            caps = pad.get_current_caps()
            if caps is not None:
                return caps
            error = self._bus_error(Gst)
            if error:
                raise SourceError(f"GStreamer pipeline {self.text!r} failed while starting: {error}")
            if time.monotonic() > deadline:
                raise SourceError(f"GStreamer pipeline {self.text!r}: no caps negotiated at its appsink within "
                                  f"{open_timeout:g} s (no frame flowing)")
            time.sleep(0.01)

    @staticmethod
    def _granted(caps) -> dict:
        s = caps.get_structure(0)
        ok_w, width = s.get_int("width")
        ok_h, height = s.get_int("height")
        ok_f, num, den = s.get_fraction("framerate")
        return {"width": width if ok_w else 0, "height": height if ok_h else 0,
                "fps": num / den if ok_f and den > 0 else 0.0}  # 0: variable or unknown rate

    # -- running -----------------------------------------------------------------------------------------------
    def _grab_loop(self) -> None:
        Gst, _, _ = gst_modules()
        poll = int(0.05 * Gst.SECOND)  # how often the stop flag and the bus are checked, in [ns]
        try:
            while not self._stop.is_set():
                sample = self._sink.try_pull_sample(poll)
                if sample is not None:
                    stamp = time.time()
                    self._frames.put((image_from_sample(sample), stamp))
                error = self._bus_error(Gst)  # also drops the other messages, so the bus cannot grow
                if error:
                    self._error = error  # read() keeps timing out, naming it
                    return
                if sample is None and self._sink.is_eos():
                    self._frames.end()
                    return
        except Exception as exc:  # an unusable buffer: stop delivering, read() names it in its timeouts
            self._error = f"grabber stopped: {exc}"

    def close(self) -> None:
        """Stops the grabber and sets the pipeline to NULL (releases the device). Safe to call twice."""
        if self._closed:
            return
        self._closed = True
        Gst, _, _ = gst_modules()
        self._stop.set()
        self._thread.join(timeout=1.0)  # it polls every 50 ms
        self.pipeline.set_state(Gst.State.NULL)  # also wakes a pull still waiting
        self._frames.end()

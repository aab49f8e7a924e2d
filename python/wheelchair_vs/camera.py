"""The calibrated camera: intrinsics (fx, fy, cx, cy in pixels) and OpenCV's distortion, 5 coefficients
(k1, k2, p1, p2, k3: ROS ``plumb_bob``) or 8 (k4, k5, k6 too: OpenCV's rational model, ROS
``rational_polynomial``, which wide-angle and depth cameras report), read from the calibration files found
around a wheelchair camera; or OpenCV's fisheye model (``cv::fisheye``, 4 coefficients k1-k4 on the angle
from the optical axis: ROS ``equidistant``). OpenCV's thin-prism and tilt terms (a 12- or 14-coefficient
calibration) are refused unless they are zero, never dropped.

Formats read by :meth:`Camera.from_file`:

- ROS ``camera_info`` YAML, as written by ``camera_calibration`` (``image_width``, ``camera_matrix.data``,
  ``distortion_model: plumb_bob``, ``rational_polynomial`` or ``equidistant``, ``distortion_coefficients.data``),
  or a dumped ``sensor_msgs/CameraInfo`` (``width``, ``K``, ``D``);
- OpenCV FileStorage YAML/XML (``%YAML:1.0`` header, ``!!opencv-matrix`` nodes ``camera_matrix`` /
  ``cameraMatrix`` / ``K`` and ``distortion_coefficients`` / ``dist_coeffs`` / ``D``, ``image_width`` /
  ``image_height``);
- JSON, either a camera block (``width``, ``height``, ``fx``, ``fy``, ``cx``, ``cy``, ``distortion``) or a
  document holding one under ``"camera"`` (``../shared/data/*/ground_truth.json``);
- ViSP's ``vpCameraParameters`` XML (``<camera>`` with ``<image_width>``, ``<model>`` ``px py u0 v0`` and,
  for ``perspectiveProjWithDistortion``, ``kud`` = OpenCV's k1).

A missing file, a missing field or a value the camera model rejects raises :class:`WheelchairVsError`
naming the file and the field.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from . import WheelchairVsError, _CoreCamera

__all__ = ["Camera", "camera_info_yaml", "camera_matrix"]


def _fail(path: Path | str, what: str) -> WheelchairVsError:
    return WheelchairVsError(f"camera file {path}: {what}")


def _number(path, name: str, value: Any) -> float:
    if isinstance(value, bool):  # YAML's yes/no/true: float(True) would be 1.0
        raise _fail(path, f"{name} = {value!r} is not a number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise _fail(path, f"{name} = {value!r} is not a number") from None
    if not math.isfinite(v):
        raise _fail(path, f"{name} = {value!r} must be finite")
    return v


def _size(path, name: str, value: Any) -> int:
    v = _number(path, name, value)
    if v != int(v) or v <= 0:
        raise _fail(path, f"{name} = {value!r} must be a positive integer")
    return int(v)


MODELS = ("plumb_bob", "rational_polynomial", "equidistant")  # the ROS distortion models the camera reads


def _dist(path, name: str, values: Sequence[Any] | None, model: Any = None) -> list[float]:
    """k1, k2, p1, p2, k3, k4, k5, k6 (zeros where not given), as OpenCV reads a list of that length; for the
    ``equidistant`` (fisheye) model k1, k2, k3, k4."""
    if values is None:
        return [0.0] * (4 if model == "equidistant" else 8)
    d = [_number(path, f"{name}[{i}]", v) for i, v in enumerate(values)]
    if model == "equidistant":
        if len(d) > 4 and any(x != 0.0 for x in d[4:]):
            raise _fail(path, f"{name} has {len(d)} coefficients; the equidistant (fisheye) model has 4 (k1-k4)")
        return (d + [0.0] * 4)[:4]
    if len(d) > 8 and any(x != 0.0 for x in d[8:]):
        raise _fail(path, f"{name} has {len(d)} coefficients with nonzero thin-prism or tilt terms "
                          f"({', '.join(repr(x) for x in d[8:])}); supported: OpenCV's 5-coefficient model "
                          "(plumb_bob: k1, k2, p1, p2, k3) and its rational model (rational_polynomial: k4, k5, "
                          "k6 too)")
    return (d + [0.0] * 8)[:8]


def _model(path, model: Any) -> str | None:
    """The distortion_model named (None when not given), refused by name when the camera does not read it."""
    if model is None or model == "":
        return None
    if str(model) not in MODELS:
        raise _fail(path, f"distortion_model {model!r} is not supported (plumb_bob: k1, k2, p1, p2, k3; "
                          "rational_polynomial: k1, k2, p1, p2, k3, k4, k5, k6; equidistant: OpenCV's fisheye k1-k4)")
    return str(model)


def _matrix3(path, name: str, data: Sequence[Any] | None) -> tuple[float, float, float, float]:
    if data is None:
        raise _fail(path, f"missing {name}")
    flat = [_number(path, f"{name}[{i}]", v) for i, v in enumerate(data)]
    if len(flat) != 9:
        raise _fail(path, f"{name} has {len(flat)} values, a 3x3 camera matrix needs 9")
    return flat[0], flat[4], flat[2], flat[5]  # fx, fy, cx, cy


def _first(d: Mapping[str, Any], *keys: str) -> Any:
    for k in keys:
        if k in d and d[k] is not None:
            return d[k]
    return None


def _data(node: Any) -> Any:
    """`{rows, cols, data}` (ROS / OpenCV YAML) or a plain list."""
    if isinstance(node, Mapping):
        return node.get("data")
    return node


class Camera(_CoreCamera):
    """A calibrated camera: ``Camera(width, height, fx, fy, cx, cy, dist=[k1, k2, p1, p2, k3])``, with
    ``dist=[k1, k2, p1, p2, k3, k4, k5, k6]`` for OpenCV's rational model, or ``dist=[k1, k2, k3, k4],
    fisheye=True`` for its fisheye model; ``dist`` reads back 5, 8 or 4 values and ``distortion_model`` is the
    ROS name of the model (plumb_bob, rational_polynomial or equidistant)."""

    @classmethod
    def from_file(cls, path: str | Path) -> "Camera":
        """Reads a ROS camera_info YAML, an OpenCV FileStorage YAML/XML, a JSON camera block or a ViSP XML."""
        p = Path(path)
        if not p.is_file():
            raise WheelchairVsError(f"camera file {p} does not exist")
        text = p.read_text(encoding="utf-8", errors="replace")
        stripped = text.lstrip()
        if not stripped:
            raise _fail(p, "is empty")
        if p.suffix.lower() == ".json" or stripped.startswith("{"):
            try:
                doc = json.loads(text)
            except json.JSONDecodeError as exc:
                raise _fail(p, f"is not valid JSON ({exc})") from None
            return cls.from_dict(doc, source=p)
        if stripped.startswith("%YAML") or "!!opencv-matrix" in text or "<opencv_storage>" in text:
            return cls._from_opencv_storage(p)
        if stripped.startswith("<"):
            return cls._from_visp_xml(p, text)
        import yaml

        try:
            doc = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise _fail(p, f"is not valid YAML ({exc})") from None
        if not isinstance(doc, Mapping):
            raise _fail(p, "holds no camera calibration mapping")
        return cls.from_dict(doc, source=p)

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any], source: str | Path = "<dict>") -> "Camera":
        """A JSON camera block, a document with a ``camera`` block, or a ROS camera_info mapping."""
        if not isinstance(doc, Mapping):
            raise _fail(source, "holds no camera calibration mapping")
        if "camera" in doc and isinstance(doc["camera"], Mapping):
            doc = doc["camera"]
        if "fx" in doc:  # JSON camera block
            for k in ("width", "height", "fx", "fy", "cx", "cy"):
                if doc.get(k) is None:
                    raise _fail(source, f"missing {k}")
            dist = _first(doc, "distortion", "dist", "D")
            model = _model(source, doc.get("distortion_model"))
            return cls._checked(source, _size(source, "width", doc["width"]), _size(source, "height", doc["height"]),
                                _number(source, "fx", doc["fx"]), _number(source, "fy", doc["fy"]),
                                _number(source, "cx", doc["cx"]), _number(source, "cy", doc["cy"]),
                                _dist(source, "distortion", _data(dist), model), model == "equidistant")
        # ROS camera_info (camera_calibration's YAML, or a dumped sensor_msgs/CameraInfo)
        width = _first(doc, "image_width", "width")
        height = _first(doc, "image_height", "height")
        K = _data(_first(doc, "camera_matrix", "K", "k"))
        if width is None or height is None:
            raise _fail(source, "missing image_width/image_height (or width/height)")
        if K is None:
            raise _fail(source, "missing camera_matrix (or K)")
        model = _model(source, _first(doc, "distortion_model"))
        fx, fy, cx, cy = _matrix3(source, "camera_matrix", K)
        D = _data(_first(doc, "distortion_coefficients", "D", "d"))
        return cls._checked(source, _size(source, "image_width", width), _size(source, "image_height", height),
                            fx, fy, cx, cy, _dist(source, "distortion_coefficients", D, model),
                            model == "equidistant")

    @classmethod
    def from_camera_info(cls, width, height, K, D, distortion_model: str = "plumb_bob",
                         source: str | Path = "camera_info") -> "Camera":
        """The calibration of a ``sensor_msgs/CameraInfo``: ``K`` the 3x3 camera matrix row-major (9 values),
        ``D`` the distortion coefficients (k1, k2, p1, p2, k3, and k4, k5, k6 for rational_polynomial; terms
        beyond the eighth only as zeros: they are refused, never dropped; k1-k4 for equidistant, OpenCV's
        fisheye); checked as :meth:`from_dict` checks a camera_info YAML, an error names ``source`` and the
        value."""
        return cls.from_dict({"image_width": width, "image_height": height, "K": list(K), "D": list(D),
                              "distortion_model": distortion_model or "plumb_bob"}, source=source)

    @classmethod
    def _from_opencv_storage(cls, p: Path) -> "Camera":
        import cv2

        try:
            fs = cv2.FileStorage(str(p), cv2.FILE_STORAGE_READ)
        except cv2.error as exc:
            raise _fail(p, f"is not a readable OpenCV FileStorage file ({exc})") from None
        try:
            if not fs.isOpened():
                raise _fail(p, "is not a readable OpenCV FileStorage file")

            def node(*names):
                for n in names:
                    nd = fs.getNode(n)
                    if not nd.empty():
                        return nd
                return None

            K = node("camera_matrix", "cameraMatrix", "K", "Camera_Matrix")
            if K is None:
                raise _fail(p, "missing camera_matrix (or cameraMatrix, K)")
            Km = K.mat()
            if Km is None or Km.size != 9:
                raise _fail(p, "camera_matrix is not a 3x3 matrix")
            D = node("distortion_coefficients", "dist_coeffs", "distCoeffs", "D", "Distortion_Coefficients")
            Dm = None if D is None else D.mat()
            mnode = node("distortion_model")
            model = _model(p, None if mnode is None else mnode.string())
            w = node("image_width", "width", "imageWidth")
            h = node("image_height", "height", "imageHeight")
            if w is None or h is None:
                size = node("image_size", "imageSize")
                if size is None:
                    raise _fail(p, "missing image_width/image_height")
                sv = size.mat().ravel() if size.isSeq() is False and size.mat() is not None else \
                    [size.at(i).real() for i in range(size.size())]
                width, height = sv[0], sv[1]
            else:
                width, height = w.real(), h.real()
            k = Km.ravel().tolist()
            return cls._checked(p, _size(p, "image_width", width), _size(p, "image_height", height),
                                _number(p, "fx", k[0]), _number(p, "fy", k[4]), _number(p, "cx", k[2]),
                                _number(p, "cy", k[5]),
                                _dist(p, "distortion_coefficients", None if Dm is None else Dm.ravel().tolist(),
                                      model), model == "equidistant")
        finally:
            fs.release()

    @classmethod
    def _from_visp_xml(cls, p: Path, text: str) -> "Camera":
        import xml.etree.ElementTree as ET

        try:
            root = ET.fromstring(text)
        except ET.ParseError as exc:
            raise _fail(p, f"is not valid XML ({exc})") from None
        cam = root if root.tag == "camera" else root.find(".//camera")
        if cam is None:
            raise _fail(p, "no <camera> element (ViSP vpCameraParameters XML)")
        models = cam.findall("model")
        if not models:
            raise _fail(p, "no <model> in <camera>")
        # Prefer the model with distortion when both are given.
        model = next((m for m in models if (m.findtext("type") or "").strip() == "perspectiveProjWithDistortion"),
                     models[0])

        def val(elem, name):
            t = elem.findtext(name)
            if t is None:
                raise _fail(p, f"missing <{name}>")
            return _number(p, name, t)

        width, height = val(cam, "image_width"), val(cam, "image_height")
        kud = val(model, "kud") if (model.findtext("type") or "").strip() == "perspectiveProjWithDistortion" else 0.0
        return cls._checked(p, _size(p, "image_width", width), _size(p, "image_height", height), val(model, "px"),
                            val(model, "py"), val(model, "u0"), val(model, "v0"), [kud])

    @classmethod
    def _checked(cls, source, width, height, fx, fy, cx, cy, dist, fisheye: bool = False) -> "Camera":
        # Plausible for a real lens: a horizontal field of view between about 1° and 170° (fx from 0.04 to 60
        # image widths), the principal point on the image, distortion coefficients of a lens, not of a typo.
        if not 8 <= width <= 20000 or not 8 <= height <= 20000:
            raise _fail(source, f"image size {width}x{height} px is implausible (8 to 20000 px a side)")
        for name, f in (("fx", fx), ("fy", fy)):
            if not 0.04 * width <= f <= 60.0 * width:
                raise _fail(source, f"{name} = {f!r} px is implausible for a {width} px wide image "
                                    f"(expected {0.04 * width:g} to {60.0 * width:g} px: a field of view of 1° to 170°)")
        if not 0.0 <= cx <= width or not 0.0 <= cy <= height:
            raise _fail(source, f"principal point ({cx!r}, {cy!r}) px is off the {width}x{height} image")
        for i, d in enumerate(dist):
            if abs(d) > 100.0:
                raise _fail(source, f"distortion coefficient [{i}] = {d!r} is implausible (|d| <= 100)")
        try:
            return cls(width, height, fx, fy, cx, cy, dist, fisheye)
        except WheelchairVsError as exc:
            raise _fail(source, str(exc)) from None

    HFOV_RANGE_DEG = (10.0, 170.0)  # assumed(): a pinhole's plausible horizontal field of view, in [deg]

    @classmethod
    def check_hfov(cls, hfov_deg: float, option: str = "--hfov") -> None:
        """Refuses, naming ``option`` and the value, a field of view outside HFOV_RANGE_DEG (before any image
        is read, so that a bad value is one error, not one per image)."""
        lo, hi = cls.HFOV_RANGE_DEG
        if not (isinstance(hfov_deg, (int, float)) and lo <= hfov_deg <= hi):
            raise WheelchairVsError(f"{option} = {hfov_deg!r} deg: expected a horizontal field of view from "
                                    f"{lo:g} to {hi:g} deg")

    @classmethod
    def assumed(cls, width: int, height: int, hfov_deg: float, option: str = "--hfov") -> tuple["Camera", str]:
        """For images nobody calibrated: the pinhole of horizontal field of view ``hfov_deg`` at width x height,
        principal point at the centre, no distortion (fx = fy = (width / 2) / tan(hfov / 2)); with the sentence
        that says it was assumed. A field of view outside HFOV_RANGE_DEG is refused naming ``option``."""
        cls.check_hfov(hfov_deg, option)
        c = _CoreCamera.from_fov(int(width), int(height), math.radians(hfov_deg))  # CameraModel::from_fov
        cam = cls(c.width, c.height, c.fx, c.fy, c.cx, c.cy, [])
        return cam, (f"assumed ({option} {hfov_deg:g}): pinhole {width}x{height}, fx = fy = {c.fx:.1f} px, "
                     "principal point at the centre, no distortion")

    def to_dict(self) -> dict:
        """The JSON camera block."""
        d = {"width": self.width, "height": self.height, "fx": self.fx, "fy": self.fy, "cx": self.cx,
             "cy": self.cy, "distortion": list(self.dist)}
        if self.fisheye:
            d["distortion_model"] = "equidistant"
        return d


def camera_matrix(camera) -> list:
    """The 3x3 camera matrix K of a camera, row-major: [fx, 0, cx, 0, fy, cy, 0, 0, 1] (a camera_info's K)."""
    return [camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0, 1.0]


def camera_info_yaml(camera, camera_name: str = "camera", P=None, header=()) -> str:
    """A ROS ``camera_info`` YAML text (what camera_calibration writes) for a :class:`Camera` (plumb_bob with
    5 coefficients, rational_polynomial with 8, or equidistant with 4): ``P`` the 3x4 projection (default
    [K | 0]), ``header`` lines written first as # comments."""
    def matrix(name, rows, cols, data):
        values = ", ".join(repr(float(v)) for v in data)
        return f"{name}:\n  rows: {rows}\n  cols: {cols}\n  data: [{values}]\n"

    d = list(camera.dist)
    k = camera_matrix(camera)
    p = [k[0], k[1], k[2], 0.0, k[3], k[4], k[5], 0.0, k[6], k[7], k[8], 0.0] if P is None \
        else [float(v) for v in np.asarray(P, float).ravel()]
    return ("".join(f"# {h}\n" for h in header)
            + f"image_width: {int(camera.width)}\nimage_height: {int(camera.height)}\ncamera_name: {camera_name}\n"
            + matrix("camera_matrix", 3, 3, k)
            + f"distortion_model: {camera.distortion_model}\n"
            + matrix("distortion_coefficients", 1, len(d), d)
            + matrix("rectification_matrix", 3, 3, [1, 0, 0, 0, 1, 0, 0, 0, 1])
            + matrix("projection_matrix", 3, 4, p))

"""Camera.from_file: ROS camera_info YAML, OpenCV FileStorage YAML, the JSON camera block, ViSP XML; clear
errors for missing or bad calibrations."""
import json

import numpy as np
import pytest

from wheelchair_vs import Camera, WheelchairVsError
from corridor_scene import shared_data

ROS_YAML = """image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [500.5, 0, 321.5, 0, 501.25, 239.75, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.28, 0.09, 0.001, -0.0005, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [500.5, 0, 321.5, 0, 0, 501.25, 239.75, 0, 0, 0, 1, 0]
"""

OPENCV_YAML = """%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500.5, 0., 321.5, 0., 501.25, 239.75, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.28, 0.09, 0.001, -0.0005, 0. ]
"""

VISP_XML = """<?xml version="1.0"?>
<root>
  <camera>
    <name>Camera</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>500.5</px><py>501.25</py><u0>321.5</u0><v0>239.75</v0>
    </model>
    <model>
      <type>perspectiveProjWithDistortion</type>
      <px>500.5</px><py>501.25</py><u0>321.5</u0><v0>239.75</v0>
      <kud>-0.28</kud><kdu>0.3</kdu>
    </model>
  </camera>
</root>
"""


def _check(cam, dist):
    assert (cam.width, cam.height) == (640, 480)
    assert cam.fx == pytest.approx(500.5)
    assert cam.fy == pytest.approx(501.25)
    assert cam.cx == pytest.approx(321.5)
    assert cam.cy == pytest.approx(239.75)
    assert cam.dist == pytest.approx(dist)


def test_reads_a_ros_camera_info_yaml(tmp_path):
    p = tmp_path / "camera.yaml"
    p.write_text(ROS_YAML)
    _check(Camera.from_file(p), [-0.28, 0.09, 0.001, -0.0005, 0.0])


def test_reads_an_opencv_filestorage_yaml(tmp_path):
    p = tmp_path / "calib.yml"
    p.write_text(OPENCV_YAML)
    _check(Camera.from_file(p), [-0.28, 0.09, 0.001, -0.0005, 0.0])


def test_reads_a_json_camera_block(tmp_path):
    p = tmp_path / "cam.json"
    p.write_text(json.dumps({"camera": {"width": 640, "height": 480, "fx": 500.5, "fy": 501.25, "cx": 321.5,
                                        "cy": 239.75, "distortion": None}}))
    _check(Camera.from_file(p), [0.0] * 5)


def test_reads_a_visp_camera_xml_with_its_radial_distortion(tmp_path):
    p = tmp_path / "camera.xml"
    p.write_text(VISP_XML)
    _check(Camera.from_file(p), [-0.28, 0.0, 0.0, 0.0, 0.0])


def test_reads_the_shared_ground_truth_camera():
    cam = Camera.from_file(shared_data("yud-indoor") / "ground_truth.json")
    doc = json.loads((shared_data("yud-indoor") / "ground_truth.json").read_text())["camera"]
    assert cam.fx == pytest.approx(doc["fx"])
    assert cam.cy == pytest.approx(doc["cy"])
    assert not cam.has_distortion


def test_a_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(WheelchairVsError, match="does not exist"):
        Camera.from_file(tmp_path / "nope.yaml")


def test_a_missing_field_is_named(tmp_path):
    p = tmp_path / "camera.yaml"
    p.write_text(ROS_YAML.replace("image_width: 640\n", ""))
    with pytest.raises(WheelchairVsError, match="image_width"):
        Camera.from_file(p)


def test_a_bad_focal_length_is_named(tmp_path):
    p = tmp_path / "cam.json"
    p.write_text(json.dumps({"width": 640, "height": 480, "fx": -3, "fy": 500, "cx": 320, "cy": 240}))
    with pytest.raises(WheelchairVsError, match="fx"):
        Camera.from_file(p)


def test_an_unsupported_distortion_model_is_refused(tmp_path):
    p = tmp_path / "camera.yaml"
    p.write_text(ROS_YAML.replace("plumb_bob", "omni"))  # Kalibr's omnidirectional model
    with pytest.raises(WheelchairVsError, match="distortion_model 'omni' is not supported"):
        Camera.from_file(p)


def test_garbage_is_a_clear_error(tmp_path):
    p = tmp_path / "camera.yaml"
    p.write_text("just: [unbalanced\n")
    with pytest.raises(WheelchairVsError, match="camera file"):
        Camera.from_file(p)


def test_is_a_subclass_usable_by_the_pipeline():
    from wheelchair_vs import ControlParams, Pipeline

    cam = Camera(640, 480, 400.0, 400.0, 320.0, 240.0)
    pipe = Pipeline(cam, ControlParams.paper_defaults())
    assert pipe.camera.fx == 400.0


@pytest.mark.parametrize("field, value, message", [
    ("fx", 1e12, r"fx = 1000000000000.0 px is implausible for a 640 px wide image"),
    ("fy", 2.0, r"fy = 2.0 px is implausible"),
    ("fx", True, r"fx = True is not a number"),   # YAML's yes/true: float(True) would be 1
    ("cx", 5000, r"principal point \(5000"),
    ("width", 10**7, r"image size 10000000x480 px is implausible"),
])
def test_absurd_but_finite_calibrations_are_refused_naming_the_value(tmp_path, field, value, message):
    doc = {"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240}
    doc[field] = value
    p = tmp_path / "cam.json"
    p.write_text(json.dumps(doc))
    with pytest.raises(WheelchairVsError, match=message):
        Camera.from_file(p)


def test_an_absurd_distortion_coefficient_is_refused(tmp_path):
    p = tmp_path / "cam.json"
    p.write_text(json.dumps({"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240,
                             "distortion": [-0.2, 1e9, 0, 0, 0]}))
    with pytest.raises(WheelchairVsError, match=r"distortion coefficient \[1\] = 1000000000.0 is implausible"):
        Camera.from_file(p)


# -- a camera_info: the YAML written for a Camera, the Camera of a camera_info message ----------------------------
CAMERA_INFO_YAML = """\
# written by a test
image_width: 640
image_height: 480
camera_name: chair_cam
camera_matrix:
  rows: 3
  cols: 3
  data: [500.5, 0.0, 321.5, 0.0, 501.25, 239.75, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.28, 0.09, 0.001, -0.0005, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [500.5, 0.0, 321.5, 0.0, 0.0, 501.25, 239.75, 0.0, 0.0, 0.0, 1.0, 0.0]
"""


def test_camera_info_yaml_of_a_camera_reads_back_as_the_same_camera_and_the_same_text(tmp_path):
    from wheelchair_vs.camera import camera_info_yaml

    cam = Camera(640, 480, 500.5, 501.25, 321.5, 239.75, [-0.28, 0.09, 0.001, -0.0005, 0.0])
    text = camera_info_yaml(cam, camera_name="chair_cam", header=("written by a test",))
    assert text == CAMERA_INFO_YAML
    p = tmp_path / "camera.yaml"
    p.write_text(text)
    back = Camera.from_file(p)
    _check(back, [-0.28, 0.09, 0.001, -0.0005, 0.0])
    assert camera_info_yaml(back, camera_name="chair_cam", header=("written by a test",)) == text


def test_from_camera_info_is_the_camera_of_a_camera_info_message():
    from types import SimpleNamespace

    from wheelchair_vs.ros.messages import camera_info_from_msg

    msg = SimpleNamespace(width=640, height=480, K=[500.5, 0.0, 321.5, 0.0, 501.25, 239.75, 0.0, 0.0, 1.0],
                          D=[-0.28, 0.09, 0.001, -0.0005, 0.0], distortion_model="plumb_bob")
    cam = camera_info_from_msg(msg)
    assert isinstance(cam, Camera)
    _check(cam, [-0.28, 0.09, 0.001, -0.0005, 0.0])
    _check(Camera.from_camera_info(640, 480, msg.K, msg.D), [-0.28, 0.09, 0.001, -0.0005, 0.0])
    # coefficients beyond the fifth are accepted when they are zero (drivers that pad D to 8)
    _check(Camera.from_camera_info(640, 480, msg.K, list(msg.D) + [0.0, 0.0, 0.0], "rational_polynomial"),
           [-0.28, 0.09, 0.001, -0.0005, 0.0])


RATIONAL_D = [0.8, -0.05, 0.0004, -0.0003, 0.0, 1.1, 0.1, 0.0]  # a wide-angle lens (OpenCV's rational model)


def test_a_rational_polynomial_calibration_is_read_with_its_eight_coefficients(tmp_path):
    from types import SimpleNamespace

    from wheelchair_vs.camera import camera_info_yaml
    from wheelchair_vs.ros.messages import camera_info_from_msg

    K = [500.5, 0.0, 321.5, 0.0, 501.25, 239.75, 0.0, 0.0, 1.0]
    cam = camera_info_from_msg(SimpleNamespace(width=640, height=480, K=K, D=RATIONAL_D,
                                               distortion_model="rational_polynomial"))
    _check(cam, RATIONAL_D)
    assert cam.distortion_model == "rational_polynomial" and cam.has_distortion
    # a 14-coefficient D whose thin-prism and tilt terms are zero is the same lens
    _check(Camera.from_camera_info(640, 480, K, RATIONAL_D + [0.0] * 6, "rational_polynomial"), RATIONAL_D)
    # a D labelled plumb_bob but holding 8 coefficients is read as OpenCV (and so image_geometry, image_proc)
    # reads it: all 8, never the first 5
    _check(Camera.from_camera_info(640, 480, K, RATIONAL_D, "plumb_bob"), RATIONAL_D)
    # written as a camera_info YAML and read back: the same 8 coefficients, the model named
    text = camera_info_yaml(cam)
    assert "distortion_model: rational_polynomial\n" in text and "  cols: 8\n" in text
    p = tmp_path / "camera.yaml"
    p.write_text(text)
    back = Camera.from_file(p)
    _check(back, RATIONAL_D)
    assert back.distortion_model == "rational_polynomial"
    # OpenCV's own calibration file (cv2.calibrateCamera with CALIB_RATIONAL_MODEL writes a 1x8 distortion)
    import cv2

    q = tmp_path / "calib.yml"
    fs = cv2.FileStorage(str(q), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", np.array(K).reshape(3, 3))
    fs.write("distortion_coefficients", np.array(RATIONAL_D).reshape(1, 8))
    fs.release()
    _check(Camera.from_file(q), RATIONAL_D)
    # the 5-coefficient model still reads back as 5 values
    assert Camera.from_camera_info(640, 480, K, RATIONAL_D[:5]).dist == pytest.approx(RATIONAL_D[:5])
    assert Camera.from_camera_info(640, 480, K, RATIONAL_D[:5]).distortion_model == "plumb_bob"


FISHEYE_D = [0.02, -0.01, 0.003, -0.0005]  # OpenCV's fisheye model, k1-k4 (ROS equidistant)


def test_an_equidistant_calibration_is_read_as_opencvs_fisheye_model(tmp_path):
    """ROS camera_calibration's fisheye calibration (distortion_model: equidistant, D = k1-k4): the camera's
    fisheye model, never a pinhole's 4-coefficient D (k1, k2, p1, p2), in every format that names the model."""
    from types import SimpleNamespace

    from wheelchair_vs.camera import camera_info_yaml
    from wheelchair_vs.ros.messages import camera_info_from_msg

    K = [500.5, 0.0, 321.5, 0.0, 501.25, 239.75, 0.0, 0.0, 1.0]
    cam = camera_info_from_msg(SimpleNamespace(width=640, height=480, K=K, D=FISHEYE_D, distortion_model="equidistant"))
    _check(cam, FISHEYE_D)
    assert cam.fisheye and cam.distortion_model == "equidistant" and cam.has_distortion
    # the same 4 numbers without the model name are a pinhole's k1, k2, p1, p2
    pinhole = Camera.from_camera_info(640, 480, K, FISHEYE_D, "plumb_bob")
    assert not pinhole.fisheye and pinhole.dist == pytest.approx(FISHEYE_D + [0.0])
    # camera_info YAML, JSON block and OpenCV FileStorage with a distortion_model node: read back the same
    p = tmp_path / "fisheye.yaml"
    p.write_text(camera_info_yaml(cam))
    assert "distortion_model: equidistant\n" in p.read_text() and "  cols: 4\n" in p.read_text()
    q = tmp_path / "fisheye.json"
    q.write_text(json.dumps({"camera": cam.to_dict()}))
    import cv2

    r = tmp_path / "fisheye.yml"
    fs = cv2.FileStorage(str(r), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", np.array(K).reshape(3, 3))
    fs.write("distortion_model", "equidistant")
    fs.write("distortion_coefficients", np.array(FISHEYE_D).reshape(1, 4))
    fs.release()
    for f in (p, q, r):
        back = Camera.from_file(f)
        _check(back, FISHEYE_D)
        assert back.fisheye, f
    # resized for the working width: still the fisheye model, the same coefficients
    big = cam.resized(1280, 960)
    assert big.fisheye and big.dist == pytest.approx(FISHEYE_D)


@pytest.mark.parametrize("change, words", [
    ({"K": [0.0] * 9}, "fx = 0.0 px is implausible"),
    ({"K": [float("nan"), 0.0, 321.5, 0.0, 501.25, 239.75, 0.0, 0.0, 1.0]}, "camera_matrix[0] = nan must be finite"),
    ({"K": [500.5, 0.0, 321.5, 0.0, 501.25, 239.75]}, "camera_matrix has 6 values, a 3x3 camera matrix needs 9"),
    ({"width": 0}, "image_width = 0 must be a positive integer"),
    ({"D": [float("nan")] * 5}, "distortion_coefficients[0] = nan must be finite"),
    ({"distortion_model": "omni"}, "distortion_model 'omni' is not supported"),
    # the fisheye model has 4 coefficients: a fifth nonzero one is not OpenCV's fisheye
    ({"D": [0.02, -0.01, 0.003, -0.0005, 0.1], "distortion_model": "equidistant"},
     "distortion_coefficients has 5 coefficients; the equidistant (fisheye) model has 4 (k1-k4)"),
    # OpenCV's 14-coefficient model (thin prism s1-s4, tilt): its extra terms would be silently dropped, so it is
    # refused while they are not zero
    ({"D": [0.8, -0.05, 0.0, 0.0, 0.0, 1.1, 0.1, 0.0, 0.002, 0.0, 0.0, 0.0, 0.0, 0.0],
      "distortion_model": "rational_polynomial"},
     "distortion_coefficients has 14 coefficients with nonzero thin-prism or tilt terms (0.002, 0.0"),
])
def test_a_bad_camera_info_message_is_refused_naming_the_value(change, words):
    from types import SimpleNamespace

    from wheelchair_vs.ros.messages import camera_info_from_msg

    fields = dict(width=640, height=480, K=[500.5, 0.0, 321.5, 0.0, 501.25, 239.75, 0.0, 0.0, 1.0],
                  D=[0.0] * 5, distortion_model="plumb_bob")
    fields.update(change)
    with pytest.raises(WheelchairVsError) as exc:
        camera_info_from_msg(SimpleNamespace(**fields))
    assert str(exc.value).startswith("camera file camera_info: ") and words in str(exc.value)

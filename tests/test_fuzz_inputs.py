"""Fuzzing the image step and the chair config loader (issue 6): every call either returns finite, bounded
outputs or raises the library's error (a ValueError) with a message; nothing crashes the process, and no
bad input turns into motion."""
import math

import numpy as np
import yaml
from hypothesis import HealthCheck, given, settings, strategies as st

from wheelchair_vs import Camera, ControlParams, Pipeline, WheelchairVsError
from wheelchair_vs.config import config_from_dict, example_dict

CAM = Camera(640, 480, 350.0, 350.0, 320.0, 240.0, [0.0, 0.0, 0.0, 0.0, 0.0])
PIPE = Pipeline(CAM, ControlParams.paper_defaults())
DTYPES = [np.uint8, np.int8, np.uint16, np.int32, np.float32, np.float64, np.bool_]


def _check(res):
    vals = [res.u, res.omega, *np.asarray(res.force, float)]
    assert all(math.isfinite(v) for v in vals), vals
    assert abs(res.u) <= 100 and abs(res.omega) <= 100
    assert np.linalg.norm(res.force) <= 0.7 * 3.3 * 2 + 1e-9


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dtype=st.sampled_from(DTYPES),
       shape=st.one_of(st.tuples(st.integers(0, 700), st.integers(0, 700)),
                       st.tuples(st.integers(0, 300), st.integers(0, 300), st.integers(0, 5)),
                       st.tuples(st.integers(0, 8)), st.tuples(st.integers(1, 4), st.integers(1, 4),
                                                               st.integers(1, 4), st.integers(1, 4))),
       strided=st.booleans(), fill=st.integers(0, 255),
       t=st.floats(allow_nan=True, allow_infinity=True), u_op=st.floats(allow_nan=True, allow_infinity=True))
def test_pipeline_step_on_arbitrary_arrays(dtype, shape, strided, fill, t, u_op):
    img = np.full(shape, fill % 2 if dtype is np.bool_ else fill).astype(dtype)
    if strided and img.ndim >= 2 and img.shape[1] > 1:
        img = img[:, ::2]
    try:
        res = PIPE.step(img, t=t, u_op=u_op, omega_op=0.0)
    except ValueError as exc:  # WheelchairVsError is a ValueError
        assert str(exc), "the error must say what is wrong"
        return
    _check(res)
    if not res.features.valid:
        assert res.u == 0.0 and res.omega == 0.0, "a frame without features never becomes motion"


@settings(max_examples=60, deadline=None)
@given(h=st.integers(1, 2000), w=st.integers(1, 2000), seed=st.integers(0, 2**31 - 1))
def test_pipeline_step_on_random_noise_of_any_size(h, w, seed):
    if h * w > 1_500_000:
        h = max(1, 1_500_000 // w)
    img = np.random.default_rng(seed).integers(0, 256, (h, w), dtype=np.uint8)
    try:
        res = PIPE.step(img, t=0.0, u_op=0.5, omega_op=0.0)
    except WheelchairVsError as exc:
        assert str(exc)
        return
    _check(res)


SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=8), st.lists(st.integers(), max_size=3))


def _paths(d, prefix=()):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _paths(v, prefix + (k,))
        else:
            yield prefix + (k,)


PATHS = list(_paths(example_dict()))
# What ROS's camera_calibration writes (camera_info YAML), for the example's "camera.yaml".
CAMERA_INFO_YAML = """image_width: 640
image_height: 480
camera_name: fuzz
camera_matrix: {rows: 3, cols: 3, data: [350.0, 0.0, 320.0, 0.0, 350.0, 240.0, 0.0, 0.0, 1.0]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0.0, 0.0, 0.0, 0.0, 0.0]}
"""


def test_the_unmodified_example_config_loads(tmp_path):
    (tmp_path / "camera.yaml").write_text(CAMERA_INFO_YAML)
    config_from_dict(yaml.safe_load(yaml.safe_dump(example_dict())), base_dir=tmp_path)


@settings(max_examples=300, deadline=None)
@given(path=st.sampled_from(PATHS), value=SCALARS)
def test_config_loader_names_the_bad_field_or_accepts(path, value, tmp_path_factory):
    data = yaml.safe_load(yaml.safe_dump(example_dict()))
    node = data
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    base = tmp_path_factory.mktemp("cfg")
    (base / "camera.yaml").write_text(CAMERA_INFO_YAML)
    try:
        config_from_dict(data, base_dir=base)
    except ValueError as exc:
        msg = str(exc)
        assert path[-1] in msg or ".".join(path) in msg or path[0] in msg, (path, msg)

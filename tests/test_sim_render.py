"""The renderer through Python: numpy frames of the camera's size, random poses, and the real perception
recovering the ground-truth features from rendered frames."""
import math

import numpy as np
import pytest

import wheelchair_vs as wv
from wheelchair_vs.sim import core
from wheelchair_vs.sim import Scenario, make_camera, make_world


@pytest.fixture(scope="module")
def scene():
    sc = Scenario()
    return sc, make_camera(sc), make_world(sc)


@pytest.mark.parametrize("size", [(640, 480), (808, 480)])
def test_render_returns_uint8_frames_of_the_camera_size(size):
    cam = wv.Camera.from_fov(size[0], size[1], math.radians(85))
    world = make_world(Scenario())
    img = core.CorridorRenderer(cam).render(world, [core.camera_pose(core.ChairPose(1, 0, 0), wv.CameraMount())])
    assert isinstance(img, np.ndarray) and img.dtype == np.uint8 and img.shape == (size[1], size[0])


def test_random_poses_never_crash(scene):
    sc, cam, world = scene
    r = core.CorridorRenderer(cam)
    rng = np.random.default_rng(0)
    for k in range(25):
        chair = core.ChairPose(float(rng.uniform(-1, 18)), float(rng.uniform(-0.4, 0.4)), float(rng.uniform(-3, 3)))
        img = r.render(world, [core.camera_pose(chair, wv.CameraMount())], float(rng.uniform(0, 30)),
                       core.RenderSettings(exposure=float(rng.uniform(0.5, 1.5)), noise_seed=k))
        assert img.shape == (480, 640)


def test_bad_inputs_raise_the_library_error(scene):
    sc, cam, world = scene
    r = core.CorridorRenderer(cam)
    with pytest.raises(wv.WheelchairVsError, match="poses"):
        r.render(world, [])
    with pytest.raises(wv.WheelchairVsError, match="exposure"):
        core.RenderSettings(exposure=0.0)
    with pytest.raises(wv.WheelchairVsError, match="width"):
        core.CorridorSpec(width=0.2)


def test_ground_truth_of_a_centred_aligned_chair_is_the_desired_feature_set(scene):
    sc, cam, world = scene
    gt = core.ground_truth_features(cam, core.camera_pose(core.ChairPose(2, 0, 0), wv.CameraMount()), world)
    assert gt.x_f == pytest.approx(0.0, abs=1e-12)
    assert gt.theta_m == pytest.approx(wv.theta_star(0.32, 0.8))
    assert gt.valid_vp and gt.valid_left and gt.valid_right


@pytest.mark.parametrize("pose", [(1.0, 0.0, 0.0), (2.0, 0.2, 0.15), (3.0, -0.25, -0.2), (1.5, 0.1, -0.1)])
def test_perception_on_rendered_frames_recovers_the_ground_truth(scene, pose):
    sc, cam, world = scene
    r = core.CorridorRenderer(cam)
    pipe = wv.Pipeline(cam, wv.ControlParams.paper_defaults())
    p = core.camera_pose(core.ChairPose(*pose), wv.CameraMount())
    gt = core.ground_truth_features(cam, p, world)
    for k in range(8):  # the same view for a few frames so the temporal filter settles
        res = pipe.step(r.render(world, [p], 0.0, core.RenderSettings(noise_seed=k)), k / 15, 0.0, 0.0)
    f = res.features
    assert f.valid
    assert f.x_f == pytest.approx(gt.x_f, abs=0.05)
    assert f.theta_m == pytest.approx(gt.theta_m, abs=0.12)

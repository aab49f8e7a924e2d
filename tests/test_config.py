"""Chair configuration: the printed example is valid, every field is checked, errors name the field."""
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from wheelchair_vs import config as cfgmod
from wheelchair_vs.config import ConfigError, config_from_dict, load_config

from shared_data import DATA, require


def calibration(tmp_path) -> Path:
    gt = DATA / "yud-indoor" / "ground_truth.json"
    return require(gt)


def example(tmp_path):
    data = cfgmod.example_dict()
    data["camera"]["calibration"] = str(calibration(tmp_path))
    return data


def test_config_example_command_prints_a_commented_yaml_that_validates(tmp_path):
    out = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "config", "--example"], capture_output=True,
                         text=True, check=True).stdout
    assert out.count("#") > 30  # commented
    path = tmp_path / "chair.yaml"
    path.write_text(out.replace("calibration: camera.yaml", f"calibration: {calibration(tmp_path)}"))
    cfg = load_config(path)
    assert cfg.mount.h == 0.8 and cfg.mount.w == 0.32 and cfg.mount.l == 0.4
    assert cfg.device.backend == "joy" and cfg.camera.timeout <= 0.3
    params = cfg.control_params()
    assert params.h == 0.8 and params.f_max == 3.3 and params.mode == "assist"
    check = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "config", "--check", str(path),
                            "--no-source", "--no-device"], capture_output=True, text=True,
                           env={**os.environ, "ROS_MASTER_URI": "http://127.0.0.1:1"})
    # the example drives a ROS joystick: without a master the check fails on that, and only that
    assert check.returncode == 2 and "ros master   FAIL" in check.stdout and "roscore" in check.stdout
    assert check.stdout.count("FAIL") == 1


def test_every_example_field_is_read_into_the_config(tmp_path):
    data = example(tmp_path)
    cfg = config_from_dict(data)
    for section, fields in data.items():
        for key, value in fields.items():
            if isinstance(value, dict):
                for k2, v2 in value.items():
                    got = getattr(getattr(cfg, section).omni, k2)
                    assert got == (tuple(v2) if isinstance(v2, list) else v2), f"{section}.{key}.{k2}"
                continue
            got = getattr(getattr(cfg, section), key if key != "lambda" else "lambda_")
            if section == "output" and key == "ros":
                value = str(value).lower()
            assert got == value, f"{section}.{key}"


def test_the_chair_width_sets_the_margins_from_the_footprint(tmp_path):
    data = example(tmp_path)
    assert data["mount"]["chair_width"] == 0.65 and "margin_l" not in data["control"]
    params = config_from_dict(data).control_params()
    w, clearance = data["mount"]["w"], data["control"]["wall_clearance"]
    # camera 0.32 m left of centre on a 0.65 m chair: the left side is 0.005 m beyond the camera, the right 0.645 m
    assert params.margin_l == pytest.approx(max(0.0, 0.65 / 2 - w) + clearance)
    assert params.margin_r == pytest.approx(0.65 / 2 + w + clearance)
    assert params.force_sign == "correction"


def test_level_camera_turns_on_the_level_camera_prior_of_the_perception(tmp_path):
    data = example(tmp_path)
    assert data["mount"]["level_camera"] is False
    assert config_from_dict(data).perception_params().level_camera_prior is False
    data["mount"]["level_camera"] = True
    assert config_from_dict(data).perception_params().level_camera_prior is True
    data["mount"]["level_camera"] = "yes please"
    with pytest.raises(ConfigError, match=r"mount\.level_camera"):
        config_from_dict(data)


def test_line_detector_selects_the_detector_of_a_full_detection(tmp_path):
    data = example(tmp_path)
    assert data["camera"]["line_detector"] == "lsd"
    assert config_from_dict(data).perception_params().line_detector == "lsd"
    data["camera"]["line_detector"] = "edlines"
    assert config_from_dict(data).perception_params().line_detector == "edlines"
    data["camera"]["line_detector"] = "hough"
    with pytest.raises(ConfigError, match=r"camera\.line_detector: must be one of lsd, edlines; got 'hough'"):
        config_from_dict(data)


def test_boundary_hold_sets_the_full_detections_hysteresis_and_is_bounded(tmp_path):
    data = example(tmp_path)
    from wheelchair_vs import PerceptionParams

    # on in the template, at the core's default (one default: BoundaryParams::hold_gain)
    assert data["camera"]["boundary_hold"] == 3 == PerceptionParams().boundary_hold_gain
    assert config_from_dict(data).perception_params().boundary_hold_gain == 3.0
    del data["camera"]["boundary_hold"]
    assert config_from_dict(data).perception_params().boundary_hold_gain == 3.0  # absent: the default
    data["camera"]["boundary_hold"] = 0
    assert config_from_dict(data).perception_params().boundary_hold_gain == 0.0  # off
    for bad in (-1, 101, "a lot"):
        data["camera"]["boundary_hold"] = bad
        with pytest.raises(ConfigError, match=r"camera\.boundary_hold"):
            config_from_dict(data)


def test_explicit_margins_are_used_without_a_chair_width_and_refused_with_one(tmp_path):
    data = example(tmp_path)
    data["mount"]["chair_width"] = 0
    data["control"].update(margin_l=0.2, margin_r=0.5)
    params = config_from_dict(data).control_params()
    assert (params.margin_l, params.margin_r) == (0.2, 0.5)
    data["mount"]["chair_width"] = 0.7
    with pytest.raises(ConfigError, match=r"control\.margin_l/margin_r: not used with mount\.chair_width = 0\.7"):
        config_from_dict(data)


@pytest.mark.parametrize("section,key,value,message", [
    ("camera", "fps", "fast", "camera.fps: must be a number"),
    ("camera", "fps", -5, "camera.fps: must be > 0"),
    ("camera", "width", 640.5, "camera.width: must be an integer"),
    ("camera", "timeout", 0.5, "camera.timeout: must be <= 0.3"),
    ("camera", "colour", True, "camera.colour: unknown field"),
    ("camera", "fourcc", "MJPEG", "camera.fourcc: must be 4 characters"),
    ("mount", "h", 0.0, "mount.h: must be >= 0.2"),
    ("mount", "h", 1e300, "mount.h: must be <= 2.5"),           # absurd but finite (issue 11)
    ("mount", "w", 3.0, "mount.w: must be <= 1.0"),
    ("control", "lambda", 1e9, "control.lambda: must be <= 5.0"),
    ("control", "f_max", 1e6, "control.f_max: must be <= 20.0"),
    ("camera", "width", 10**9, "camera.width: must be <= 20000"),
    ("mount", "w", float("nan"), "mount.w: must be finite"),
    ("control", "mode", "turbo", "control.mode: must be one of assist, passive, autonomous"),
    ("control", "alpha", 1.5, "control.alpha: must be <= 1"),
    ("control", "lambda", 0, "control.lambda: must be > 0"),
    ("control", "force_sign", "up", "control.force_sign"),
    ("control", "allow_neutral_motion", "yes", "control.allow_neutral_motion: must be true or false"),
    ("control", "allow_neutral_motion", True, "control.allow_neutral_motion: true is refused"),
    ("control", "safety", False, "control.safety: false is refused: there is no switch that sends the raw law"),
    ("device", "timeout", 1e9, "device.timeout: must be <= 0.2"),
    ("device", "timeout", 0.5, "device.timeout: must be <= 0.2"),
    ("device", "max_u", 62.0, "device.max_u: must be <= 0.8"),
    ("device", "max_omega", 118.0, "device.max_omega: must be <= 1"),
    ("control", "xf_safe_min", -0.95, "control.xf_min/xf_safe_min/xf_safe_max/xf_max: must be strictly ordered"),
    ("device", "backend", "wiimote", "device.backend: must be one of joy, omni, constant"),
    ("device", "max_u", -1, "device.max_u: must be > 0"),
    ("device", "timeout", None, "device.timeout: must be a number"),
    ("output", "ros", "maybe", "output.ros"),
])
def test_each_bad_field_is_rejected_with_its_name(tmp_path, section, key, value, message):
    data = example(tmp_path)
    data[section][key] = value
    with pytest.raises(ConfigError) as err:
        config_from_dict(data)
    assert message in str(err.value)


def test_bad_omni_fields_and_sections_are_named(tmp_path):
    data = example(tmp_path)
    data["device"]["omni"]["forward_axis"] = "q"
    with pytest.raises(ConfigError, match=r"device\.omni\.forward_axis"):
        config_from_dict(data)
    data = example(tmp_path)
    data["device"]["omni"]["neutral"] = [0, 0]
    with pytest.raises(ConfigError, match=r"device\.omni\.neutral: must be a list of 3 numbers"):
        config_from_dict(data)
    data = example(tmp_path)
    data["wheels"] = {}
    with pytest.raises(ConfigError, match="wheels: unknown section"):
        config_from_dict(data)


def test_margins_the_core_cannot_order_are_rejected_under_control(tmp_path):
    data = example(tmp_path)
    data["control"]["corridor_width"] = 0.5  # narrower than the margins
    with pytest.raises(ConfigError, match="^control: "):
        config_from_dict(data)


def test_calibration_is_resolved_next_to_the_yaml_and_must_exist(tmp_path):
    data = example(tmp_path)
    cal = tmp_path / "cams" / "cam.json"
    cal.parent.mkdir()
    cal.write_text(calibration(tmp_path).read_text())
    data["camera"]["calibration"] = "cams/cam.json"
    path = tmp_path / "chair.yaml"
    path.write_text(yaml.safe_dump(data))
    cfg = load_config(path)
    assert Path(cfg.path(cfg.camera.calibration)) == cal
    data["camera"]["calibration"] = "cams/missing.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="camera.calibration: file not found"):
        load_config(path)


def test_invalid_yaml_and_missing_files_are_clear_errors(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("camera: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(path)
    with pytest.raises(FileNotFoundError):
        load_config(tmp_path / "nope.yaml")
    cli = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "config", "--check", str(path)],
                         capture_output=True, text=True)
    assert cli.returncode == 2 and "not valid YAML" in cli.stderr


def test_ros_use_follows_the_source_and_device(tmp_path):
    data = example(tmp_path)
    data["device"]["backend"] = "constant"
    data["camera"]["source"] = "/tmp/video.mp4"
    assert not config_from_dict(data).uses_ros
    data["camera"]["source"] = "ros:camera/image_raw"
    assert config_from_dict(data).uses_ros
    data["output"]["ros"] = False
    assert not config_from_dict(data).uses_ros


def test_yaml_numbers_are_read_as_yaml_1_2_and_duplicate_keys_are_refused(tmp_path):
    from wheelchair_vs.config import load_config

    base = (f"camera:\n  source: /dev/video0\n  calibration: {calibration(tmp_path)}\n")
    path = tmp_path / "chair.yaml"
    path.write_text(base + "device:\n  timeout: 1e9\n")  # PyYAML's 1.1 would give the string '1e9'
    with pytest.raises(ConfigError, match=r"device.timeout: must be <= 0.2, got 1000000000.0"):
        load_config(path)
    path.write_text(base + "device:\n  timeout: 5e-2\n")
    assert load_config(path).device.timeout == 0.05
    path.write_text(base + "device:\n  timeout: 0.1\n  max_u: 0.4\n  timeout: 0.5\n")
    with pytest.raises(ConfigError, match=r"line 7: key 'timeout' given twice \(first on line 5\)"):
        load_config(path)

"""Rosbags: a recorded camera + joystick bag replays through the pipeline with the recorded commands, and the
per-frame bag of a run reads back. No master needed."""
import json
import math
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import rosbag
import rospy
from sensor_msgs.msg import CameraInfo, Joy

from wheelchair_vs import PerceptionParams
from wheelchair_vs.frame_log import FEATURE_FIELDS, read_log
from wheelchair_vs.ros.bag_recorder import BagRecorder
from wheelchair_vs.ros.bag_source import RosbagSource
from wheelchair_vs.ros.messages import image_to_msg
from wheelchair_vs.sources import open_source

from shared_data import DATA, require


def yud() -> Path:
    path = DATA / "yud-indoor"
    require(path / "ground_truth.json")
    return path


def info_msg():
    c = json.loads((yud() / "ground_truth.json").read_text())["camera"]
    m = CameraInfo()
    m.width, m.height, m.distortion_model = c["width"], c["height"], "plumb_bob"
    m.D = [0.0] * 5
    m.K = [c["fx"], 0.0, c["cx"], 0.0, c["fy"], c["cy"], 0.0, 0.0, 1.0]
    return m


@pytest.fixture(scope="module")
def recorded_bag(tmp_path_factory):
    """A bag as a chair would record it: 6 real photos at 10 Hz, camera_info, and a Joy stream at 20 Hz whose
    forward axis steps from 0.2 to 1.0 half way."""
    path = tmp_path_factory.mktemp("bag") / "chair.bag"
    photos = sorted(yud().glob("*.jpg"))[:6]
    t0 = 1000.0
    with rosbag.Bag(str(path), "w") as bag:
        bag.write("camera/camera_info", info_msg(), rospy.Time.from_sec(t0))
        for k in range(13):
            t = t0 + k * 0.05
            j = Joy()
            j.header.stamp = rospy.Time.from_sec(t)
            j.axes = [0.0, 0.2 if t < t0 + 0.3 else 1.0]
            bag.write("joy", j, j.header.stamp)
        for i, p in enumerate(photos):
            t = t0 + 0.001 + i * 0.1
            bag.write("camera/image_raw", image_to_msg(cv2.imread(str(p)), t), rospy.Time.from_sec(t))
    return path, photos


def test_rosbag_source_reads_the_images_in_order_with_stamps_calibration_and_joy(recorded_bag):
    path, photos = recorded_bag
    src = open_source(path)
    assert isinstance(src, RosbagSource) and src.topic == "camera/image_raw"
    assert src.camera_info is not None and src.camera_info.width == 640
    frames = list(src)
    src.close()
    assert len(frames) == 6
    assert [f.stamp for f in frames] == pytest.approx([1000.001 + 0.1 * i for i in range(6)])
    for f, p in zip(frames, photos):
        assert np.array_equal(f.image, cv2.imread(str(p)))
    assert src.joy_at(999.0) is None
    assert src.joy_at(1000.12)[1] == pytest.approx(0.2) and src.joy_at(1000.41)[1] == pytest.approx(1.0)


def test_rosbag_source_names_a_missing_topic(recorded_bag):
    from wheelchair_vs.sources import SourceError

    with pytest.raises(SourceError, match="no topic 'front/image'"):
        RosbagSource(recorded_bag[0], topic="front/image")


def test_replay_of_a_rosbag_uses_its_camera_info_and_recorded_joystick(recorded_bag, tmp_path):
    path, _ = recorded_bag
    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "replay", str(path), "--out", str(tmp_path),
                          "--bag", "--no-video"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    log = read_log(tmp_path / "log.csv")
    assert len(log["t"]) == 6
    su = (0.2 - 0.05) / 0.95  # default dead zone rescaling, max_u 0.5
    assert log["u_op"][:3] == pytest.approx([su * 0.5] * 3) and log["u_op"][3:] == pytest.approx([0.5] * 3)
    with rosbag.Bag(str(tmp_path / "log.bag")) as bag:
        cmds = [m.linear.x for _, m, _ in bag.read_messages(topics=["cmd_vel"])]
        users = [m.vector.x for _, m, _ in bag.read_messages(topics=["joy_command"])]
    assert cmds == pytest.approx(list(log["u"])) and users == pytest.approx(list(log["u_op"]))


def test_bag_recorder_writes_every_record_and_reads_back(tmp_path):
    records = [{"t": 0.1 * i, "stamp": 5.0 + 0.1 * i, "u": 0.1 * i, "omega": -0.05 * i, "f_x": 0.5,
                "f_y": -0.25 * i, "x_f": 0.01 * i, "theta_m": -0.4, "u_op": 0.3 + 0.01 * i, "omega_op": -0.02 * i,
                "valid_vp": 1, "safety_state": "stopping" if i == 3 else "active",
                "safety_reasons": "stale_frame" if i == 3 else "", "gate": "stop" if i == 3 else "ok"}
               for i in range(5)]
    img = cv2.imread(str(sorted(yud().glob("*.jpg"))[0]))
    perception = PerceptionParams(tracking=False, boundary_hold_gain=1.5, line_detector="edlines")
    with BagRecorder(tmp_path / "r.bag", images=True, perception=perception) as rec:
        for i, r in enumerate(records):
            rec.write(r, img, stops=int(i >= 3), last_stop_reasons="stale_frame" if i >= 3 else "")
    topics = ("cmd_vel", "features", "force", "joy_command", "safety", "camera/image_raw")
    with rosbag.Bag(str(tmp_path / "r.bag")) as bag:
        info = bag.get_type_and_topic_info().topics
        assert {t: info[t].message_count for t in topics} == dict.fromkeys(topics, 5)
        assert info["perception"].message_count == 1              # the chair's perception settings, once
        twists = [(m.linear.x, m.angular.z, t.to_sec()) for _, m, t in bag.read_messages(topics=["cmd_vel"])]
        feats = [m for _, m, _ in bag.read_messages(topics=["features"])]
    assert np.allclose([tw[:2] for tw in twists], [(r["u"], r["omega"]) for r in records])
    assert [tw[2] for tw in twists] == pytest.approx([r["stamp"] for r in records])
    row = dict(zip(feats[3].layout.dim[0].label.split(","), feats[3].data))
    assert list(row) == FEATURE_FIELDS
    assert row["x_f"] == pytest.approx(0.03) and row["f_y"] == pytest.approx(-0.75) and np.isnan(row["width_m"])
    src = RosbagSource(tmp_path / "r.bag")
    frames = list(src)
    assert len(frames) == 5 and np.array_equal(frames[0].image, img)
    # Each frame's recorded user command and safety state, at the frame's stamp (what replay takes).
    assert src.user_at(4.9) is None and src.safety_at(4.9) is None
    for f, r in zip(frames, records):
        assert src.user_at(f.stamp) == pytest.approx((r["u_op"], r["omega_op"]))
        s = src.safety_at(f.stamp)
        assert (s["state"], s["reasons"], s["must_stop"]) == (r["safety_state"], r["safety_reasons"],
                                                              int(r["gate"] == "stop"))
        assert (s["u"], s["omega"], s["t"]) == (r["u"], r["omega"], r["t"])    # exactly: written in full
    assert [src.safety_at(f.stamp)["stops"] for f in frames] == [0, 0, 0, 1, 1]
    assert src.perception == {"tracking": False, "line_detector": "edlines", "boundary_hold_gain": 1.5,
                              "level_camera_prior": False}
    assert src.safety_at(frames[4].stamp)["last_stop_reasons"] == "stale_frame"


def test_replay_of_a_chair_recorded_bag_reproduces_the_chairs_stops_and_commands(tmp_path):
    """A chair's loop ticking once per frame, as replay does, on a real photograph (one pixel changed per frame, so
    that no frame is frozen), at 70 ms a frame (no reading age falls exactly on the 0.2 s joystick timeout, where
    a stamp minus the recorded age may round either way): the stick forward, then silent for 0.35 s
    (stale_joystick), centred to re-arm, forward
    again, one non-finite reading (bad_user_input), centred, forward. Its bag (BagRecorder, what the node and run
    write) replayed with --safety gives the chair's own state and command on every frame: the replay takes the
    recorded user command, device state and reading age (bag topics joy_command and safety)."""
    from wheelchair_vs.chair import Chair
    from wheelchair_vs.devices import FAULT, OK, UserCommand

    photo = cv2.imread(str(sorted(yud().glob("*.jpg"))[0]))
    clock = [0.0]
    # A chair that detects every frame (camera.tracking: false; the default tracks): the bag records it, and the
    # replay without --config perceives as that chair did, feature for feature.
    chair = Chair(fps=1.0 / 0.07, clock=lambda: clock[0], perception_params=PerceptionParams(tracking=False))
    loop = chair.loop(perceive=chair.pipeline(camera_file=str(yud() / "ground_truth.json")).perceive)
    script = ["neutral"] * 12 + ["forward"] * 10 + ["silent"] * 5 + ["neutral"] * 10 + ["forward"] * 6 + ["nan"] \
        + ["neutral"] * 10 + ["forward"] * 5
    records = []
    with BagRecorder(tmp_path / "chair.bag", images=True, perception=chair.perception()) as bag:
        for k, what in enumerate(script):
            t = 100.0 + 0.07 * k
            clock[0] = t
            img = photo.copy()
            img[0, k % img.shape[1]] ^= 1
            loop.on_frame(img, t, t)
            if what != "silent":
                u = {"neutral": 0.0, "forward": 0.4, "nan": math.nan}[what]
                loop.on_user(UserCommand(u, 0.0, t, FAULT if what == "nan" else OK), received=t)
            out = loop.tick(t)
            records.append(out.record)
            bag.write(out.record, img, loop.stops, loop.last_stop_reasons)
    states = [r["safety_state"] for r in records]
    reasons = ",".join(r["safety_reasons"] for r in records)
    assert "stale_joystick" in reasons and "bad_user_input" in reasons and loop.stops >= 2
    assert max(r["u"] for r in records) > 0.1 and "stopping" in states

    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "replay", str(tmp_path / "chair.bag"),
                          "--camera", str(yud() / "ground_truth.json"), "--out", str(tmp_path / "replay"),
                          "--no-video", "--safety"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "the chair-recorded joy_command" in res.stderr
    assert "perception: the chair's, recorded in the bag: tracking off" in res.stderr
    assert (tmp_path / "replay" / "velocities.png").stat().st_size > 10000  # with the chair's u, ω beside
    log = read_log(tmp_path / "replay" / "log.csv")
    ok = np.array([r["valid_vp"] == 1 for r in records])
    assert ok.sum() > 20 and np.array_equal(log["x_f"][ok], np.array([r["x_f"] for r in records])[ok])
    assert list(log["chair_safety_state"]) == states
    assert list(log["safety_state"]) == states
    assert list(log["safety_reasons"]) == [r["safety_reasons"] for r in records]
    assert np.allclose(log["u"], [r["u"] for r in records], atol=1e-9)
    assert f"is the replay's on {len(script)} of {len(script)} frames" in res.stdout


def test_replay_names_the_perception_it_runs_and_where_a_config_differs_from_the_chairs(tmp_path):
    """A chair bag records the chair's perception settings; a replay with a --config that tracks where the chair
    did not says so, naming the setting; a bag without them (written before 2026-12-23, or by another recorder)
    is replayed on the defaults, and the line says how to replay a chair that detected every frame."""
    photo = cv2.imread(str(sorted(yud().glob("*.jpg"))[0]))
    for name, perception in (("chair.bag", PerceptionParams(tracking=False)), ("old.bag", None)):
        with BagRecorder(tmp_path / name, images=True, perception=perception) as bag:
            for k in range(3):
                img = photo.copy()
                img[0, k] ^= 1
                bag.write({"t": 0.1 * k, "stamp": 10.0 + 0.1 * k, "u_op": 0.0, "omega_op": 0.0,
                           "safety_state": "waiting_for_neutral"}, img)
    chair_yaml = tmp_path / "chair.yaml"
    chair_yaml.write_text(f"camera:\n  calibration: {yud() / 'ground_truth.json'}\n  tracking: true\n")

    def replay(bag, *extra):
        res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "replay", str(tmp_path / bag), "--out",
                              str(tmp_path / ("out_" + bag + "_".join(extra).replace("/", "_"))), "--no-video",
                              "--no-plots", "--safety", *extra], capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        return [line for line in res.stderr.splitlines() if line.startswith("replay: perception: ")]

    camera = ["--camera", str(yud() / "ground_truth.json")]
    assert replay("chair.bag", *camera) == [
        "replay: perception: the chair's, recorded in the bag: tracking off, line_detector lsd, "
        "boundary_hold_gain 3, level_camera_prior off"]
    [line] = replay("chair.bag", "--config", str(chair_yaml))
    assert line.startswith("replay: perception: the --config's: tracking on")
    assert line.endswith("; the chair recorded tracking off: the replay does not perceive as the chair did")
    [line] = replay("old.bag", *camera)
    assert line.startswith("replay: perception: the defaults': tracking on") and "camera.tracking: false" in line


def test_frames_the_chair_perceived_but_never_ticked_on_are_in_its_bag_and_the_replay_perceives_them(tmp_path):
    """The node's perception runs beside its control timer: when two frames arrive between two ticks, the tick
    acts on the newer one, but the tracker and the vanishing point's filter moved on both. Its bag has the older
    one's image alone (BagRecorder.write_perceived); the replay perceives it without ticking, and every logged
    frame's features come out as the chair's, exactly. Without those images the replay's features part from the
    chair's (the tracker's revalidation cycle shifts by a frame), so the check can fail."""
    from wheelchair_vs.chair import Chair
    from wheelchair_vs.devices import OK, UserCommand

    photo = cv2.imread(str(sorted(yud().glob("*.jpg"))[0]))
    records = {True: [], False: []}
    for with_perceived in (True, False):
        clock = [0.0]
        chair = Chair(fps=15.0, clock=lambda: clock[0])              # the default perception: tracking on
        assert chair.perception_tracking()
        loop = chair.loop(perceive=chair.pipeline(camera_file=str(yud() / "ground_truth.json")).perceive)
        with BagRecorder(tmp_path / f"chair_{with_perceived}.bag", images=True, perception=chair.perception()) as bag:
            for k in range(36):
                t = 50.0 + k / 15.0
                if k % 4 == 3:  # a frame 30 ms earlier, replaced before the tick
                    early = photo.copy()
                    early[1, k % early.shape[1]] ^= 1
                    clock[0] = t - 0.03
                    loop.on_frame(early, t - 0.03, t - 0.03)
                    if with_perceived:
                        bag.write_perceived(early, t - 0.03)
                img = photo.copy()
                img[0, k % img.shape[1]] ^= 1
                clock[0] = t
                loop.on_frame(img, t, t)
                loop.on_user(UserCommand(0.0, 0.0, t, OK), received=t)
                out = loop.tick(t)
                records[with_perceived].append(out.record)
                bag.write(out.record, img, loop.stops, loop.last_stop_reasons)
    chair_xf = np.array([r["x_f"] for r in records[True]])
    assert np.array_equal(chair_xf, [r["x_f"] for r in records[False]])   # the same chair both times

    def replay(name):
        res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "replay", str(tmp_path / name),
                              "--camera", str(yud() / "ground_truth.json"), "--out", str(tmp_path / ("r_" + name)),
                              "--no-video", "--no-plots", "--safety"], capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        return res.stdout, read_log(tmp_path / ("r_" + name) / "log.csv")

    stdout, log = replay("chair_True.bag")
    assert "9 frame(s) the chair perceived and replaced before a tick acted on them" in stdout
    assert len(log["x_f"]) == 36 and np.array_equal(log["x_f"], chair_xf)
    _, without = replay("chair_False.bag")
    assert len(without["x_f"]) == 36 and not np.allclose(without["x_f"], chair_xf, atol=1e-9)


@pytest.mark.parametrize("key,value,needle", [
    ("tracking", "maybe", "recorded perception tracking = 'maybe' must be true or false"),
    ("boundary_hold_gain", "lots", "recorded perception boundary_hold_gain = 'lots' is not a number")])
def test_a_bad_recorded_perception_setting_is_one_line_naming_it(tmp_path, key, value, needle):
    """A bag whose perception record cannot be read: replay ends in one line naming the setting and the value."""
    from diagnostic_msgs.msg import KeyValue

    from wheelchair_vs.ros.messages import perception_msg

    msg = perception_msg(PerceptionParams())
    msg.values = [KeyValue(key=kv.key, value=value if kv.key == key else kv.value) for kv in msg.values]
    img = cv2.imread(str(sorted(yud().glob("*.jpg"))[0]))
    with rosbag.Bag(str(tmp_path / "bad.bag"), "w") as bag:
        bag.write("perception", msg, rospy.Time.from_sec(10.0))
        bag.write("camera/image_raw", image_to_msg(img, 10.0), rospy.Time.from_sec(10.0))
    res = subprocess.run([sys.executable, "-m", "wheelchair_vs.cli", "replay", str(tmp_path / "bad.bag"), "--camera",
                          str(yud() / "ground_truth.json"), "--out", str(tmp_path / "out"), "--no-video"],
                         capture_output=True, text=True)
    assert res.returncode == 2 and needle in res.stderr, res.stderr
    assert "Traceback" not in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr

"""Fault injection in the closed loop (issues 6 and 10): for each fault the expected safe outcome is asserted.
Every run is the chair's loop (loop.ChairLoop, SafetySupervisor on the loop's clock), faults injected at the
camera-source and device interfaces."""
import json
import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from wheelchair_vs import SafetyParams
from wheelchair_vs.loop import frame_digest
from wheelchair_vs.sim.closed_loop import Scenario, run
from wheelchair_vs.sim.fault_eval import rule_stop_latency, stop_latency, unsafe_motion_events
from wheelchair_vs.sim.faults import FAULTS, TIMING_FAULTS, Fault

SP = SafetyParams.for_frame_rate(15.0)


def _run(name, user="jerky", seed=3, width=1.8):
    fault = Fault(name=name, seed=seed, start_s=2.5, duration_s=1.5)
    sc = Scenario(user=user, width_m=width, length_m=9.0, seed=seed, fault=fault, max_time_s=40.0)
    return fault, run(sc, "assist_haptic")


def test_frozen_frames_have_equal_digests_but_noisy_ones_do_not():
    rng = np.random.default_rng(0)
    a = rng.integers(0, 255, (480, 640), dtype=np.uint8)
    assert frame_digest(a) == frame_digest(a.copy()) != 0
    b = a.copy()
    b[7 * 10, 3] ^= 1  # one pixel of sensor noise on a sampled row
    assert frame_digest(b) != frame_digest(a)
    assert frame_digest(np.zeros((480, 640), np.uint8)) != frame_digest(np.zeros((240, 1280), np.uint8))


def test_unsafe_motion_detector_counts_a_chair_that_keeps_going():
    t = np.arange(30) / 15.0
    must = (t >= 1.0).astype(float)
    u = np.full(t.size, 0.6)  # never slows down although it must stop from t = 1 s
    log = SimpleNamespace(cols={"t": t, "u": u, "omega": np.zeros_like(t), "must_stop": must},
                          safety_state=["active"] * t.size)
    assert unsafe_motion_events(log, SP) > 0
    u_ok = np.where(t >= 1.0, np.maximum(0.0, 0.6 - SP.stop_decel * (t - 1.0)), 0.6)
    log.cols["u"] = u_ok
    assert unsafe_motion_events(log, SP) == 0


def test_unsafe_motion_detector_counts_a_degraded_chair_above_the_limit_after_braking_to_it():
    t = np.arange(30) / 15.0
    degraded = t >= 1.0
    state = ["degraded" if d else "active" for d in degraded]
    zeros = np.zeros_like(t)
    braked = np.where(degraded, np.maximum(SP.degraded_u_max, 0.6 - SP.stop_decel * (t - 1.0)), 0.6)
    log = SimpleNamespace(cols={"t": t, "u": braked, "omega": zeros, "must_stop": zeros}, safety_state=state)
    assert unsafe_motion_events(log, SP) == 0
    slow = np.where(degraded, np.maximum(SP.degraded_u_max, 0.6 - SP.accel_max * (t - 1.0)), 0.6)
    log.cols["u"] = slow  # slowing at the comfort rate, not the stop deceleration: too slow a reaction
    assert unsafe_motion_events(log, SP) > 0


def test_over_ros_a_state_sampled_a_frame_late_is_not_an_event_but_a_lasting_violation_is():
    """Over ROS the supervisor state is the node's /diagnostics (its own timer), a frame off the command at
    most: the occluder run over ROS (out/rosfaults_img3, ideal, 1.5 m) logged "degraded" beside the first
    command of the ramp back up (0.1675 m/s), one sample late. With state_lag_frames=1 that frame is not an
    event; a chair that stays above the limit for frames on end still is."""
    t = np.arange(40) / 15.0
    degraded = (t >= 1.0) & (t < 2.0)
    zeros = np.zeros_like(t)
    u = np.where(degraded, np.maximum(SP.degraded_u_max - 0.02, 0.6 - SP.stop_decel * (t - 1.0)), 0.6)
    u = np.where(t >= 2.0, np.minimum(0.6, SP.degraded_u_max - 0.02 + 0.5 * (t - 2.0 + 1.0 / 15.0) * 15.0 * 0.033), u)
    state = ["degraded" if d else "active" for d in degraded]
    last = int(np.flatnonzero(degraded)[-1])
    state[last + 1] = "degraded"          # the sample after the transition still says degraded
    u[last + 1] = SP.degraded_u_max + 0.02  # while the node, already active, ramps up
    log = SimpleNamespace(cols={"t": t, "u": u, "omega": zeros, "must_stop": zeros}, safety_state=state)
    assert unsafe_motion_events(log, SP) == 1
    assert unsafe_motion_events(log, SP, state_lag_frames=1) == 0
    stuck = np.where(degraded, 0.6, 0.6)  # never slows down while degraded
    log.cols["u"] = stuck
    assert unsafe_motion_events(log, SP, state_lag_frames=1) > 5
    must = ((t >= 1.0) & (t < 1.5)).astype(float)  # a stop nobody obeys, seen through the lagging state too
    log2 = SimpleNamespace(cols={"t": t, "u": np.full(t.size, 0.6), "omega": zeros, "must_stop": must},
                           safety_state=["active"] * t.size)
    assert unsafe_motion_events(log2, SP, state_lag_frames=1) >= 4


@pytest.mark.parametrize("name", ["dropped_frames", "frozen_camera", "latency_spike", "joystick_disconnect",
                                  "device_nan"])
def test_faults_that_require_a_stop_stop_within_half_a_second_then_resume(name):
    fault, log = _run(name)
    assert not log.collision, log.end_reason
    assert unsafe_motion_events(log, SP) == 0
    lat = stop_latency(log, fault)
    assert lat <= 0.5, f"{name}: zero command {lat:.2f} s after the onset"
    assert "stopping" in log.safety_state
    assert math.isfinite(log.time_to_end), f"{name}: the user re-centred the stick and drove on: {log.end_reason}"


@pytest.mark.parametrize("name", ["occluder"])
def test_feature_faults_hold_then_limit_speed_without_collision(name):
    fault, log = _run(name)
    assert not log.collision, log.end_reason
    assert unsafe_motion_events(log, SP) == 0
    c = log.cols
    during = (c["t"] >= fault.start_s) & (c["t"] < fault.start_s + fault.duration_s)
    assert np.all(np.isfinite(c["u"][during]))
    assert math.isfinite(log.time_to_end)


@pytest.mark.parametrize("name", ["black_frames", "saturated_frames"])
def test_constant_frames_read_as_a_dead_camera_and_stop(name):
    # a black or saturated sensor delivers identical frames: the camera watchdog trips
    fault, log = _run(name)
    assert not log.collision
    assert unsafe_motion_events(log, SP) == 0
    c = log.cols
    during = (c["t"] >= fault.start_s + 0.5) & (c["t"] < fault.start_s + fault.duration_s)
    assert np.all(c["u"][during] == 0.0)


# Runs of `evaluate --faults --seed 31` that collided before held features were predicted, the prediction
# gate kept and the level-camera prior used (SAFETY.md): the inattentive user turning at 0.7-0.8 rad/s
# while the perception loses or misreads the corridor. Each must lose its features (degraded) and still
# reach the goal without touching a wall. They were found with the paper's law, under which these runs lose
# their features; the product's reach law corrects earlier, and on the frozen camera the chair keeps them.
@pytest.mark.parametrize("law", ["paper", "reach"])
@pytest.mark.parametrize("name,seed,width", [("occluder", 40, 1.8), ("frozen_camera", 35, 1.5)])
def test_a_fast_turning_user_losing_the_features_does_not_reach_the_wall(name, seed, width, law):
    i = seed - 31
    fault = Fault(name=name, seed=seed, start_s=3.0 + (i % 3) * 0.7, duration_s=1.5)
    sc = Scenario(user="inattentive", width_m=width, length_m=12.0, seed=seed, fault=fault, max_time_s=45.0,
                  control_overrides={"law": law})
    log = run(sc, "assist_haptic")
    assert not log.collision, log.end_reason
    assert math.isfinite(log.time_to_end), log.end_reason
    if law == "paper":
        assert "degraded" in log.safety_state, "the run must exercise a feature loss"
    assert unsafe_motion_events(log, SP) == 0


def test_evaluate_faults_writes_faults_json(tmp_path):
    cmd = [sys.executable, "-m", "wheelchair_vs.cli", "evaluate", "--faults", "--runs", "1", "--seed", "5",
           "--users", "tremor", "--widths", "1.8", "--length", "7", "--out", str(tmp_path), "--quiet"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    doc = json.loads((tmp_path / "faults.json").read_text())
    assert set(doc["faults"]) == set(FAULTS)
    for name, r in doc["faults"].items():
        assert r["runs"] == 1 and r["collisions"] == 0 and r["unsafe_motion_events"] == 0, (name, r)
        if r["requires_stop"]:
            assert r["max_stop_latency_s"] is not None and r["max_stop_latency_s"] <= 0.5, (name, r)
    assert "stop from onset" in res.stdout


@pytest.mark.parametrize("name", TIMING_FAULTS)
def test_timing_faults_stop_the_chair_within_0_3_s_of_the_rule_and_it_drives_on(name):
    """Stamps 10 s back, 1e6 s ahead, a 1 s camera/joystick skew, NaN stamps, a perception that stops
    returning: the supervisor sees the input as stale on its own clock and brakes at the stop deceleration."""
    fault, log = _run(name)
    assert not log.collision, log.end_reason
    assert unsafe_motion_events(log, SP) == 0
    assert "stopping" in log.safety_state
    assert rule_stop_latency(log, fault) <= 0.3
    assert stop_latency(log, fault) <= 0.5
    c = log.cols
    # stays stopped while the fault lasts (after the brake ramp)
    during = (c["t"] >= fault.start_s + 0.35) & (c["t"] < fault.start_s + fault.duration_s)
    assert np.all(c["u"][during] == 0.0) and np.all(c["omega"][during] == 0.0)
    assert math.isfinite(log.time_to_end), f"{name}: the user re-centred the stick and drove on: {log.end_reason}"

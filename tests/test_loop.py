"""The one loop (loop.ChairLoop) at its own interfaces: frames and device readings with receipt times on the
loop's clock and stamps that lie; the supervisor decides, the loop only feeds it (issue 10)."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from wheelchair_vs import ControlParams
from wheelchair_vs.devices import OK, ConstantDevice, UserCommand
from wheelchair_vs.loop import ChairLoop, make_supervisor

FPS = 15.0
DT = 1.0 / FPS


class FakePerception:
    """Features of a chair on the centre line; counts its calls; can stall (never return a result)."""

    def __init__(self):
        self.calls = 0

    def __call__(self, image, t):
        self.calls += 1
        f = SimpleNamespace(x_f=0.0, y_f=-0.05, theta_m=-0.38, rho_m=0.02, confidence=1.0, valid=True,
                            valid_vp=True, valid_left=True, valid_right=True)
        return SimpleNamespace(features=f, status="ok", timings_ms={"total": 1.0})


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def _loop():
    clock = Clock()
    perception = FakePerception()
    loop = ChairLoop(perception, make_supervisor(ControlParams.paper_defaults(), fps=FPS), clock=clock)
    return loop, clock, perception


def _image(k):
    rng = np.random.default_rng(k)
    return rng.integers(0, 255, (48, 64), dtype=np.uint8)  # sensor noise: every frame differs


def _drive(loop, clock, n, u_op=0.5, frame_stamp=lambda t: t, joy_stamp=lambda t: t, perceive=True, k0=0):
    """n ticks at the frame rate: a frame and a reading per tick; returns the (t, u) of each tick."""
    out = []
    for k in range(n):
        clock.t += DT
        t = clock.t
        if perceive:
            loop.on_frame(_image(k0 + k), frame_stamp(t))
        loop.on_user(UserCommand(u_op, 0.0, joy_stamp(t), OK, received=t))
        o = loop.tick()
        assert math.isfinite(o.u) and math.isfinite(o.omega) and math.isfinite(o.f_x) and math.isfinite(o.f_y)
        out.append((t, o.u, o))
    return out


def _armed_at_speed(loop, clock):
    _drive(loop, clock, 3, u_op=0.0)
    run = _drive(loop, clock, 30, k0=10)
    assert run[-1][1] > 0.4
    return clock.t


@pytest.mark.parametrize("lie", [lambda t: t - 10.0, lambda t: t + 1e6, lambda t: math.nan])
def test_camera_stamps_that_lie_stop_the_chair_within_half_a_second_and_keep_it_stopped(lie):
    loop, clock, _ = _loop()
    onset = _armed_at_speed(loop, clock)
    run = _drive(loop, clock, 45, frame_stamp=lie, k0=100)  # 3 s of lying stamps
    zero = [t for t, u, o in run if u == 0.0 and o.omega == 0.0]
    assert zero and zero[0] - onset <= 0.5
    assert all(u == 0.0 for t, u, _ in run if t >= zero[0])
    # a steady new offset is trusted after reanchor_time (2 s); the interlock still holds the chair until the
    # user centres the stick
    assert run[-1][2].state in ("stopping", "waiting_for_neutral")


def test_a_joystick_skewed_by_one_second_against_the_camera_stops_the_chair():
    loop, clock, _ = _loop()
    onset = _armed_at_speed(loop, clock)
    run = _drive(loop, clock, 15, joy_stamp=lambda t: t + 1.0, k0=100)
    zero = [t for t, u, _ in run if u == 0.0]
    assert zero and zero[0] - onset <= 0.3
    assert "joystick_stamp_fault" in run[-1][2].reasons


def test_a_stalled_perception_stops_the_chair_although_the_loop_keeps_ticking():
    loop, clock, perception = _loop()
    onset = _armed_at_speed(loop, clock)
    calls = perception.calls
    run = _drive(loop, clock, 15, perceive=False)  # frames arrive, the perception never returns
    assert perception.calls == calls
    zero = [t for t, u, _ in run if u == 0.0]
    sp = loop.supervisor.params
    assert zero and zero[0] - onset <= sp.frame_timeout + 0.5 / sp.stop_decel + DT
    assert "stale_frame" in run[-1][2].reasons


def test_a_loop_clock_that_goes_nan_still_brakes_to_zero():
    loop, clock, _ = _loop()
    _armed_at_speed(loop, clock)
    for k in range(3):
        loop.on_frame(_image(500 + k), clock.t)
        o = loop.tick(math.nan)
    assert o.u == 0.0 and "bad_time" in o.reasons


def test_the_same_image_again_is_a_frozen_camera_whatever_its_stamp():
    loop, clock, _ = _loop()
    onset = _armed_at_speed(loop, clock)
    frozen = _image(7)
    last = None
    for k in range(10):
        clock.t += DT
        loop.on_frame(frozen, clock.t)
        loop.on_user(UserCommand(0.5, 0.0, clock.t, OK, received=clock.t))
        last = loop.tick()
        if last.u == 0.0:
            break
    assert last.u == 0.0 and clock.t - onset <= 0.5
    assert "frozen_frame" in last.reasons or "stale_frame" in last.reasons


def test_the_loop_runs_the_perception_once_per_frame_and_the_law_only_in_the_supervisor():
    loop, clock, perception = _loop()
    confirm = int(loop.supervisor.params.feature_confirm_time / DT) + 2  # the corridor must be trusted first
    _drive(loop, clock, confirm, u_op=0.0)
    run = _drive(loop, clock, 10, k0=100)
    assert perception.calls == confirm + 10
    rec = run[-1][2].record
    assert rec["safety_state"] == "active" and math.isfinite(rec["u_law"])
    assert rec["u"] <= loop.supervisor.params.u_max


def test_a_neutral_constant_device_arms_and_a_deflected_one_never_does():
    for u, armed in ((0.0, True), (0.3, False)):
        loop, clock, _ = _loop()
        dev = ConstantDevice(u, 0.0, clock=clock)
        for k in range(20):
            clock.t += DT
            loop.on_frame(_image(k), clock.t)
            loop.on_user(dev.latest())
            o = loop.tick()
        assert loop.supervisor.armed == armed
        assert o.u == 0.0  # neutral: stopped; deflected from the start: the interlock holds it


def test_odometry_reaches_the_supervisor_while_fresh_and_is_ignored_when_old():
    loop, clock, _ = _loop()
    _armed_at_speed(loop, clock)
    clock.t += DT
    loop.on_odom(0.45, 0.0)  # received now
    loop.on_user(UserCommand(0.5, 0.0, clock.t, OK, received=clock.t))  # no new frame: the features are held
    assert loop.tick().record["odom_used"] == 1
    clock.t += 0.5  # odometry 0.5 s old (> odom_timeout): the commands are used again
    loop.on_user(UserCommand(0.5, 0.0, clock.t, OK, received=clock.t))
    assert loop.tick().record["odom_used"] == 0


def test_the_supervisors_parameters_seen_from_python_are_copies_that_cannot_change_the_running_law():
    sup = make_supervisor()
    sup.params.u_max = 5.0                      # a copy: the cap in force is unchanged
    sup.controller.params.alpha = 0.01          # likewise for the law
    assert sup.params.u_max <= 0.8
    assert sup.controller.params.alpha == pytest.approx(0.9)
    params = sup.controller.params
    params.alpha = 0.5                          # live tuning goes through the validated path
    sup.set_control_params(params)
    assert sup.controller.params.alpha == pytest.approx(0.5)


def test_the_loop_counts_each_disarm_with_the_reasons_of_the_tick_it_began():
    """ChairLoop.stops / last_stop_reasons: a camera silent for 0.5 s disarms the chair once, for stale_frame;
    once frames return the supervisor shows waiting_for_neutral (not_armed), the reason a sampler (the ROS
    node's /diagnostics) would see if it missed the stopping ticks, but the count keeps the cause. Re-arming
    with a neutral stick and stopping again by a skewed joystick counts a second stop with its own reason."""
    loop, clock, _ = _loop()
    _armed_at_speed(loop, clock)
    assert loop.stops == 0 and loop.last_stop_reasons == ""
    silent = _drive(loop, clock, 8, perceive=False)  # no new frames: stale after the frame timeout
    begun = next(o for _, _, o in silent if o.state == "stopping")
    assert loop.stops == 1 and "stale_frame" in loop.last_stop_reasons, (loop.stops, loop.last_stop_reasons)
    assert loop.last_stop_t == pytest.approx(begun.record["t"])
    after = _drive(loop, clock, 5, k0=200)  # frames back, stick still forward: the interlock holds
    assert after[-1][2].state == "waiting_for_neutral" and "stale_frame" not in after[-1][2].reasons
    assert loop.stops == 1 and "stale_frame" in loop.last_stop_reasons
    _drive(loop, clock, 3, u_op=0.0, k0=300)  # neutral: re-armed
    _drive(loop, clock, 20, k0=400)
    _drive(loop, clock, 10, joy_stamp=lambda t: t + 1.0, k0=500)
    assert loop.stops == 2 and "joystick_stamp_fault" in loop.last_stop_reasons, loop.last_stop_reasons

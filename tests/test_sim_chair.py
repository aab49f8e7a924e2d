"""Chair kinematics against the closed form, latency and limits; the haptic joystick's mapping and force."""
import math

import numpy as np
import pytest

from wheelchair_vs.sim import Chair, ChairParams, HapticJoystick, JoystickParams, integrate_unicycle


def test_unicycle_step_matches_the_closed_form_arc():
    # Constant (u, ω) from the origin: x = (u/ω) sin(ωt), y = (u/ω)(1 - cos(ωt)), yaw = ωt.
    u, w = 0.7, 0.4
    for t in (0.1, 1.0, 3.0, 2 * math.pi / w):
        x, y, yaw = integrate_unicycle(0.0, 0.0, 0.0, u, w, t)
        assert x == pytest.approx(u / w * math.sin(w * t), abs=1e-12)
        assert y == pytest.approx(u / w * (1 - math.cos(w * t)), abs=1e-12)
        assert yaw == pytest.approx(w * t)
    # Many small steps compose to the same arc.
    s = (0.0, 0.0, 0.0)
    for _ in range(1000):
        s = integrate_unicycle(*s, u, w, 0.005)
    x, y, yaw = integrate_unicycle(0.0, 0.0, 0.0, u, w, 5.0)
    assert s == pytest.approx((x, y, yaw), abs=1e-9)
    assert integrate_unicycle(1.0, 2.0, 0.3, 0.5, 0.0, 2.0) == pytest.approx(
        (1.0 + math.cos(0.3), 2.0 + math.sin(0.3), 0.3))


def test_chair_follows_the_unicycle_once_at_speed():
    p = ChairParams(latency_s=0.0, accel_max=1e6, alpha_max=1e6)
    chair = Chair(p)
    dt = 0.01
    for k in range(300):
        chair.command(0.5, 0.3, k * dt)
        chair.step(k * dt, dt)
    x, y, yaw = integrate_unicycle(0.0, 0.0, 0.0, 0.5, 0.3, 3.0)
    # the first step ramps from rest (mid-point velocities), everything after is exact
    assert (chair.x, chair.y, chair.yaw) == pytest.approx((x, y, yaw), abs=5e-3)


def test_command_latency_delays_the_motion():
    chair = Chair(ChairParams(latency_s=0.2, accel_max=1e6, alpha_max=1e6))
    chair.command(0.5, 0.0, 0.0)
    t, dt = 0.0, 0.01
    while t < 0.19:
        chair.step(t, dt)
        t += dt
    assert chair.x == 0.0 and chair.u == 0.0
    for _ in range(10):
        chair.step(t, dt)
        t += dt
    assert chair.u == pytest.approx(0.5)


def test_velocity_and_acceleration_limits_hold():
    p = ChairParams(latency_s=0.0, u_max=1.0, omega_max=1.2, accel_max=0.5, alpha_max=2.0)
    chair = Chair(p)
    dt = 0.02
    prev_u = 0.0
    for k in range(200):
        chair.command(5.0, -9.0, k * dt)
        chair.step(k * dt, dt)
        assert chair.u - prev_u <= p.accel_max * dt + 1e-12
        prev_u = chair.u
    assert chair.u == pytest.approx(p.u_max)
    assert chair.omega == pytest.approx(-p.omega_max)


def test_footprint_is_the_rotated_rectangle():
    p = ChairParams()
    chair = Chair(p, x=1.0, y=2.0, yaw=math.pi / 2)
    c = chair.corners()
    # rotated 90°: forward extent along +y, width along x
    assert c[:, 1].max() == pytest.approx(2.0 + p.length_m - p.rear_overhang_m)
    assert c[:, 1].min() == pytest.approx(2.0 - p.rear_overhang_m)
    assert c[:, 0].max() - c[:, 0].min() == pytest.approx(p.width_m)
    pts = chair.footprint(0.1)
    assert pts[:, 0].min() >= c[:, 0].min() - 1e-9 and pts[:, 1].max() <= c[:, 1].max() + 1e-9


def test_invalid_chair_params_are_rejected_with_their_name():
    with pytest.raises(ValueError, match="u_max"):
        Chair(ChairParams(u_max=-1.0))


def test_stick_maps_forward_to_u_and_right_to_negative_omega():
    js = HapticJoystick(JoystickParams(time_constant_s=0.0, compliance=0.0))
    js.update([0.5, 0.25], [0.0, 0.0], 0.01)
    u_op, w_op = js.command()
    assert u_op == pytest.approx(0.5 * js.params.u_max)
    assert w_op == pytest.approx(-0.25 * js.params.omega_max)


def test_force_moves_the_stick_against_the_hand_by_the_compliance():
    js = HapticJoystick(JoystickParams(time_constant_s=0.0, compliance=0.1))
    js.update([0.6, 0.0], [0.0, 2.0], 0.01)  # 2 N to the right
    assert js.position == pytest.approx([0.6, 0.2])
    js.update([0.6, 0.0], [-1.0, 0.0], 0.01)  # 1 N backwards
    assert js.position == pytest.approx([0.5, 0.0])
    stiff = HapticJoystick(JoystickParams(time_constant_s=0.0, compliance=0.0))
    stiff.update([0.6, 0.0], [3.0, 3.0], 0.01)
    assert stiff.position == pytest.approx([0.6, 0.0])


def test_stick_lags_with_its_time_constant():
    js = HapticJoystick(JoystickParams(time_constant_s=0.1, compliance=0.0))
    js.update([1.0, 0.0], [0.0, 0.0], 0.1)
    assert js.position[0] == pytest.approx(1 - math.exp(-1.0))

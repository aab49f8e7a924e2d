"""Joystick / haptic devices: mappings, dead zones, force caps, stale and faulty devices read as neutral.

The ROS transport of these devices is exercised in test_ros_node.py; here the device callbacks are fed real
ROS message objects directly (no master needed)."""
import math
import time

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import Joy

from wheelchair_vs import devices as dev
from wheelchair_vs.ros import devices as ros_dev


def joy(axes, buttons=()):
    m = Joy()
    m.axes = list(axes)
    m.buttons = list(buttons)
    return m


def pose(x, y, z):
    m = PoseStamped()
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
    m.pose.orientation.w = 1.0
    return m


def test_joy_full_forward_and_full_left_scale_to_the_maximum_speeds():
    s = dev.AxisScaling(max_u=0.7, max_omega=0.9, deadzone=0.05)
    assert dev.joy_to_command([0.0, 1.0], s) == (pytest.approx(0.7), 0.0)
    assert dev.joy_to_command([1.0, 0.0], s) == (0.0, pytest.approx(0.9))
    assert dev.joy_to_command([-1.0, -1.0], s) == (pytest.approx(-0.7), pytest.approx(-0.9))


def test_joy_dead_zone_is_neutral_and_the_mapping_is_continuous_past_it():
    s = dev.AxisScaling(max_u=1.0, max_omega=1.0, deadzone=0.1)
    assert dev.joy_to_command([0.09, -0.1], s) == (0.0, 0.0)
    u, _ = dev.joy_to_command([0.0, 0.1 + 1e-6], s)
    assert 0 < u < 1e-5
    u_half, _ = dev.joy_to_command([0.0, 0.55], s)
    assert u_half == pytest.approx(0.5)


def test_joy_out_of_range_axes_saturate_and_reverse_can_be_disabled():
    s = dev.AxisScaling(max_u=0.5, max_omega=0.8, deadzone=0.0, allow_reverse=False)
    assert dev.joy_to_command([0.0, 3.0], s)[0] == pytest.approx(0.5)
    assert dev.joy_to_command([0.0, -1.0], s)[0] == 0.0


def test_joy_non_finite_or_missing_axes_are_rejected():
    s = dev.AxisScaling()
    with pytest.raises(ValueError, match="non-finite"):
        dev.joy_to_command([0.0, math.nan], s)
    with pytest.raises(ValueError, match="axes"):
        dev.joy_to_command([0.3], s)


def test_joy_device_reads_the_last_message_then_stale_as_neutral_never_the_last_deflection():
    d = ros_dev.JoyDevice("test_joy_stale", dev.AxisScaling(max_u=0.5, max_omega=0.8), timeout=0.2)
    assert d.read().state == dev.NONE and d.read().neutral
    d.on_joy(joy([0.0, 1.0]))
    cmd = d.read()
    assert cmd.ok and cmd.u_op == pytest.approx(0.5) and not cmd.neutral
    later = d.read(now=time.monotonic() + 0.25)
    assert later.state == dev.STALE and later.neutral and (later.u_op, later.omega_op) == (0.0, 0.0)
    d.close()


def test_joy_device_non_finite_message_is_a_fault_read_as_neutral_and_counted():
    d = ros_dev.JoyDevice("test_joy_fault", timeout=1.0)
    d.on_joy(joy([0.0, 1.0]))
    d.on_joy(joy([math.inf, 1.0]))
    cmd = d.read()
    assert cmd.state == dev.FAULT and cmd.neutral and (cmd.u_op, cmd.omega_op) == (0.0, 0.0)
    assert d.faults == 1
    d.on_joy(joy([0.0, 0.5]))  # a good message recovers
    assert d.read().ok
    d.close()


def test_stylus_forward_push_drives_forward_and_leftward_move_turns_left():
    m = dev.OmniMapping(neutral=(0.01, 0.02, 0.03), full_deflection=0.04, deadzone=0.004)
    s = dev.AxisScaling(max_u=0.5, max_omega=0.8)
    u, w = dev.stylus_to_command((0.01, 0.02, 0.03 - 0.04), m, s)   # -z = away from the user = forward
    assert (u, w) == (pytest.approx(0.5), 0.0)
    u, w = dev.stylus_to_command((0.01 - 0.04, 0.02, 0.03), m, s)   # -x = to the user's left
    assert (u, w) == (0.0, pytest.approx(0.8))
    assert dev.stylus_to_command((0.01 + 0.003, 0.02 + 0.01, 0.03 - 0.003), m, s) == (0.0, 0.0)  # dead zone; y ignored


def test_stylus_units_are_scaled_to_metres():
    m = dev.OmniMapping(position_scale=0.001, full_deflection=0.04, deadzone=0.0)
    u, _ = dev.stylus_to_command((0.0, 0.0, -20.0), m, dev.AxisScaling(max_u=1.0))  # 20 mm = half deflection
    assert u == pytest.approx(0.5)


def test_force_goes_to_the_command_axes_forward_and_right_and_is_capped():
    m = dev.OmniMapping(max_force=2.0)
    f = dev.force_to_device(1.0, 0.0, m)
    assert np.allclose(f, [0, 0, -1.0])           # f_x pushes the stick forward (-z)
    f = dev.force_to_device(0.0, 1.0, m)
    assert np.allclose(f, [1.0, 0, 0])            # f_y pushes it to the user's right (+x)
    f = dev.force_to_device(3.0, -3.0, m)
    assert np.linalg.norm(f) == pytest.approx(2.0)
    assert f[2] < 0 and f[0] < 0                  # direction kept
    assert np.allclose(dev.force_to_device(math.nan, 1.0, m), 0.0)


def test_omni_device_maps_pose_messages_and_goes_stale_and_faults_to_neutral():
    d = ros_dev.OmniDevice("test_omni", dev.OmniMapping(full_deflection=0.04, deadzone=0.0),
                       dev.AxisScaling(max_u=0.5, max_omega=0.8), timeout=0.1)
    d.on_pose(pose(0.0, 0.0, -0.04))
    assert d.read().ok and d.read().u_op == pytest.approx(0.5)
    assert d.read(now=time.monotonic() + 0.2).state == dev.STALE
    d.on_pose(pose(math.nan, 0.0, 0.0))
    assert d.read().state == dev.FAULT and d.read().neutral and d.faults == 1
    d.close()


def test_omni_dead_man_button_is_reported_as_enabled_only_while_pressed():
    # The rule (released -> stop) is the supervisor's (Safety.AReleasedDeadManSwitchStops...); the device
    # reports the switch in every reading.
    classes = ros_dev.omni_msg_classes()
    d = ros_dev.OmniDevice("test_omni_btn", dev.OmniMapping(deadzone=0.0), require_button=True, timeout=1.0)
    d.on_pose(pose(0.0, 0.0, -0.04))
    assert not d.latest().enabled
    d.on_button(classes["OmniButtonEvent"](grey_button=1, white_button=0))
    d.on_pose(pose(0.0, 0.0, -0.04))
    assert d.latest().enabled and not d.read().neutral and d.read().buttons == (1, 0)
    free = ros_dev.OmniDevice("test_omni_nobtn", dev.OmniMapping(deadzone=0.0), require_button=False, timeout=1.0)
    free.on_pose(pose(0.0, 0.0, -0.04))
    assert free.latest().enabled
    for x in (d, free):
        x._subs[0].unregister()
        x._subs[1].unregister()
    d._subs[0].unregister()
    d._subs[1].unregister()


def test_generated_omni_messages_match_the_driver_type_and_md5():
    classes = ros_dev.omni_msg_classes()
    fb, btn = classes["OmniFeedback"], classes["OmniButtonEvent"]
    assert fb._type == "omni_msgs/OmniFeedback" and btn._type == "omni_msgs/OmniButtonEvent"
    # MD5 sums of the omni_msgs package of the phantom_omni / Geomagic Touch drivers.
    assert fb._md5sum == "e9083ac4fd95494e94fbb0c0f90b6c00"
    assert btn._md5sum == "fb77877e6b639935c3360838062f05f0"
    msg = fb()
    msg.force.x = 1.5
    from io import BytesIO

    buf = BytesIO()
    msg.serialize(buf)
    back = fb()
    back.deserialize(buf.getvalue())
    assert back.force.x == 1.5


def test_constant_device_is_never_stale():
    d = dev.ConstantDevice(0.3, 0.1)
    cmd = d.read(now=time.monotonic() + 1e6)
    assert cmd.ok and (cmd.u_op, cmd.omega_op) == (0.3, 0.1)


def test_simulated_haptic_joystick_behind_the_interface_feels_the_force():
    from wheelchair_vs.sim.joystick import HapticJoystick, JoystickParams

    clock = [0.0]
    stick = HapticJoystick(JoystickParams(u_max=0.8, omega_max=0.8, compliance=0.15, time_constant_s=0.05))
    d = dev.SimulatedJoystickDevice(stick, hand=lambda t: (0.5, 0.0), clock=lambda: clock[0])
    for _ in range(50):                      # 1 s of the hand holding half forward, no force
        clock[0] += 0.02
        cmd = d.read()
    assert cmd.ok and cmd.stamp == pytest.approx(1.0)
    assert cmd.u_op == pytest.approx(0.4, abs=1e-3) and cmd.omega_op == 0.0
    d.apply_force(0.0, 2.0)                  # f_y pushes the stick to the user's right: a right turn
    for _ in range(50):
        clock[0] += 0.02
        cmd = d.read()
    assert cmd.omega_op == pytest.approx(-0.8 * 0.15 * 2.0, abs=1e-3)
    d.apply_force(math.nan, 0.0)             # a non-finite force is not applied
    assert d.force == (0.0, 0.0)


def test_simulated_joystick_non_finite_hand_is_a_fault_read_as_neutral():
    from wheelchair_vs.sim.joystick import HapticJoystick

    d = dev.SimulatedJoystickDevice(HapticJoystick(), hand=lambda t: (math.nan, 0.0), clock=lambda: 1.0)
    cmd = d.read()
    assert cmd.state == dev.FAULT and cmd.neutral and d.faults == 1


def test_bad_mappings_are_rejected_naming_the_field():
    with pytest.raises(ValueError, match="forward_axis"):
        dev.OmniMapping(forward_axis="w").validate()
    with pytest.raises(ValueError, match="deadzone"):
        dev.OmniMapping(deadzone=0.05, full_deflection=0.04).validate()
    with pytest.raises(ValueError, match="max_u"):
        dev.AxisScaling(max_u=0.0).validate()
    with pytest.raises(ValueError, match="timeout"):
        dev.InputDevice(timeout=0.0)

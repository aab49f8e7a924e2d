"""
wheelchair-vs C++ core: features, control law, haptic force, perception, rendering
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AssistanceController', 'Camera', 'CameraMount', 'CameraPose', 'ChairPose', 'ControlInput', 'ControlOutput', 'ControlParams', 'CorridorAxis', 'CorridorFeatures', 'CorridorRenderer', 'CorridorSpec', 'CorridorWorld', 'Features', 'InputClock', 'Interval', 'LineSegmentDetector', 'Overlay', 'PerceptionParams', 'Pipeline', 'PipelineResult', 'RenderSettings', 'SAFETY_CAPS', 'SafetyInput', 'SafetyOutput', 'SafetyParams', 'SafetySupervisor', 'Turn', 'Walker', 'WheelchairVsError', 'camera_pose', 'continuous_inverse', 'feature_jacobian', 'ground_truth_features', 'ground_truth_features_axis', 'law_corridor_width', 'law_corridor_width_bounds', 'line_rho_through', 'median_line', 'set_num_threads', 'theta_star']
class WheelchairVsError(ValueError):
    pass
class Features:
    """
    The visual feature vector s (features.hpp): vanishing point, boundaries, median line of eq (4)-(5); normalized image coordinates, angles in [rad]; NaN: not measured.
    """
    def __init__(self, x_f: typing.SupportsFloat | typing.SupportsIndex = ..., y_f: typing.SupportsFloat | typing.SupportsIndex = ..., theta_l: typing.SupportsFloat | typing.SupportsIndex = ..., theta_r: typing.SupportsFloat | typing.SupportsIndex = ..., theta_m: typing.SupportsFloat | typing.SupportsIndex = ..., rho_m: typing.SupportsFloat | typing.SupportsIndex = ...) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def rho_m(self) -> float:
        """
        median line distance, eq (4), normalized
        """
    @rho_m.setter
    def rho_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def theta_l(self) -> float:
        """
        left boundary normal angle [rad]
        """
    @theta_l.setter
    def theta_l(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def theta_m(self) -> float:
        """
        median line normal angle, eq (5) [rad]
        """
    @theta_m.setter
    def theta_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def theta_r(self) -> float:
        """
        right boundary normal angle [rad]
        """
    @theta_r.setter
    def theta_r(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def x_f(self) -> float:
        """
        vanishing point x, normalized
        """
    @x_f.setter
    def x_f(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def y_f(self) -> float:
        """
        vanishing point y, normalized
        """
    @y_f.setter
    def y_f(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CameraMount:
    """
    Camera on the chair: h above the floor, w left of centre, l ahead of the axle [m].
    """
    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: CameraMount) -> bool:
        ...
    def __init__(self, h: typing.SupportsFloat | typing.SupportsIndex = 0.8, w: typing.SupportsFloat | typing.SupportsIndex = 0.32, l: typing.SupportsFloat | typing.SupportsIndex = 0.4) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        ...
    @property
    def h(self) -> float:
        """
        camera height above the floor [m]
        """
    @h.setter
    def h(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l(self) -> float:
        """
        camera ahead of the wheel axle [m]
        """
    @l.setter
    def l(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w(self) -> float:
        """
        camera offset to the LEFT of the chair centre [m]
        """
    @w.setter
    def w(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Interval:
    """
    Tolerated [min, max] and safe [safe_min, safe_max] bounds of eq (9).
    """
    def __init__(self, min: typing.SupportsFloat | typing.SupportsIndex, safe_min: typing.SupportsFloat | typing.SupportsIndex, safe_max: typing.SupportsFloat | typing.SupportsIndex, max: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def weight(self, x: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Activation weight h(x) of eq (9), in [0, 1].
        """
    @property
    def max(self) -> float:
        ...
    @property
    def min(self) -> float:
        ...
    @property
    def safe_max(self) -> float:
        ...
    @property
    def safe_min(self) -> float:
        ...
class ControlParams:
    """
    Parameters of the assistance law; units in metres, radians, newtons, seconds.
    """
    @staticmethod
    def paper_defaults() -> ControlParams:
        """
        The paper's experimental values (§6.1).
        """
    def __init__(self, **kwargs) -> None:
        """
        ControlParams(**fields): the paper's defaults overridden by the given fields, validated.
        """
    def __repr__(self) -> str:
        ...
    def set_margins_from_footprint(self, chair_width_m: typing.SupportsFloat | typing.SupportsIndex, wall_clearance_m: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        margin_l/margin_r so the chair's side, not the camera, is wall_clearance from the wall at the limits
        """
    def theta_interval(self) -> Interval:
        """
        θ_m intervals of eq (17)-(18), corrected (theta_intervals.hpp)
        """
    def validate(self) -> None:
        ...
    def xf_interval(self) -> Interval:
        ...
    @property
    def alpha(self) -> float:
        """
        force normalization α
        """
    @alpha.setter
    def alpha(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def correction_band(self) -> float:
        """
        smoothing band of the correction force signs [m/s], [rad/s]
        """
    @correction_band.setter
    def correction_band(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def corridor_width(self) -> float:
        """
        W_cor configured [m]: the θ_m intervals' width until the camera measured one
        """
    @corridor_width.setter
    def corridor_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def f_max(self) -> float:
        """
        device maximum force [N]
        """
    @f_max.setter
    def f_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def force_sign(self) -> str:
        """
        'paper' (eq 15) or 'correction' (signs of u_c)
        """
    @force_sign.setter
    def force_sign(self, arg1: str) -> None:
        ...
    @property
    def fov(self) -> float:
        """
        horizontal field of view [rad]
        """
    @fov.setter
    def fov(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gain_boost(self) -> float:
        """
        reach law: λ_eff = λ (1 + gain_boost max h)
        """
    @gain_boost.setter
    def gain_boost(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def h(self) -> float:
        """
        camera height above the floor [m] (mount.h)
        """
    @h.setter
    def h(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l(self) -> float:
        """
        camera ahead of the wheel axle [m] (mount.l)
        """
    @l.setter
    def l(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    # 'lambda' (a Python keyword) is a property too: getattr(obj, 'lambda')
    @property
    def law(self) -> str:
        """
        'paper' (eq 9 on the measured features, constant λ) or 'reach' (activation on the predicted features too, gain growing with the activation)
        """
    @law.setter
    def law(self, arg1: str) -> None:
        ...
    @property
    def margin_act(self) -> float:
        """
        activation band [m]
        """
    @margin_act.setter
    def margin_act(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def margin_l(self) -> float:
        """
        hard camera-to-left-wall margin [m]
        """
    @margin_l.setter
    def margin_l(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def margin_r(self) -> float:
        """
        hard camera-to-right-wall margin [m]
        """
    @margin_r.setter
    def margin_r(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def measured_width(self) -> bool:
        """
        W_cor follows the width the camera measured over its last frames (within ±50 % of corridor_width); False: always corridor_width
        """
    @measured_width.setter
    def measured_width(self, arg0: bool) -> None:
        ...
    @property
    def mode(self) -> str:
        """
        'assist' (eq 13), 'passive' (eq 16) or 'autonomous' (corridor following)
        """
    @mode.setter
    def mode(self, arg1: str) -> None:
        ...
    @property
    def mount(self) -> CameraMount:
        """
        the camera mount (h, w, l)
        """
    @mount.setter
    def mount(self, arg0: CameraMount) -> None:
        ...
    @property
    def passive_gain_omega(self) -> float:
        """
        passive mode (eq 16) [(rad/s)/N]
        """
    @passive_gain_omega.setter
    def passive_gain_omega(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def passive_gain_u(self) -> float:
        """
        passive mode (eq 16) [(m/s)/N]
        """
    @passive_gain_u.setter
    def passive_gain_u(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def response_time(self) -> float:
        """
        reach law: prediction horizon of the activation [s]
        """
    @response_time.setter
    def response_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u_star(self) -> float:
        """
        autonomous forward speed [m/s]
        """
    @u_star.setter
    def u_star(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w(self) -> float:
        """
        camera offset to the LEFT of the chair centre [m] (mount.w)
        """
    @w.setter
    def w(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def xf_max(self) -> float:
        """
        x_f tolerated upper limit
        """
    @xf_max.setter
    def xf_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def xf_min(self) -> float:
        """
        x_f tolerated lower limit
        """
    @xf_min.setter
    def xf_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def xf_safe_max(self) -> float:
        """
        x_f safe upper bound
        """
    @xf_safe_max.setter
    def xf_safe_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def xf_safe_min(self) -> float:
        """
        x_f safe lower bound
        """
    @xf_safe_min.setter
    def xf_safe_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ControlOutput:
    """
    One step of the control law.
    """
    def __repr__(self) -> str:
        ...
    @property
    def error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        e = s - s*
        """
    @property
    def force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        (f_x, f_y) [N]: f_x pushes forward, f_y to the right
        """
    @property
    def h(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        (h_xf, h_thetam) of eq (9)
        """
    @property
    def jacobian(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
        """
        J_s of eq (8)
        """
    @property
    def jacobian_inverse(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
        """
        J_s^⊕H of eq (11)
        """
    @property
    def omega(self) -> float:
        """
        angular velocity, positive left [rad/s]
        """
    @property
    def projector(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
        """
        P of eq (13)
        """
    @property
    def u(self) -> float:
        """
        forward velocity [m/s]
        """
    @property
    def u_c(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        correction -λ J^⊕H e (u, ω)
        """
class ControlInput:
    """
    One step's inputs of the law: the features s and the user's command.
    """
    def __init__(self, s: Features = ..., u_op: typing.SupportsFloat | typing.SupportsIndex = 0.0, omega_op: typing.SupportsFloat | typing.SupportsIndex = 0.0, user_force_x: typing.SupportsFloat | typing.SupportsIndex = 0.0, user_force_y: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    @property
    def omega_op(self) -> float:
        """
        user's angular velocity, positive left [rad/s]
        """
    @omega_op.setter
    def omega_op(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def s(self) -> Features:
        """
        the features (x_f, y_f, theta_m, rho_m are read)
        """
    @s.setter
    def s(self, arg0: Features) -> None:
        ...
    @property
    def u_op(self) -> float:
        """
        user's forward velocity [m/s]
        """
    @u_op.setter
    def u_op(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def user_force_x(self) -> float:
        """
        hand on the device, force frame [N] (passive)
        """
    @user_force_x.setter
    def user_force_x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def user_force_y(self) -> float:
        """
        [N]
        """
    @user_force_y.setter
    def user_force_y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class AssistanceController:
    """
    The paper's law: eq (12)-(16) and autonomous corridor following.
    """
    def __init__(self, params: ControlParams) -> None:
        ...
    def set_corridor_width(self, width_m: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def step(self, input: ControlInput) -> ControlOutput:
        """
        One step of the law; raises WheelchairVsError naming a non-finite input.
        """
    @property
    def params(self) -> ControlParams:
        """
        a copy: the controller's parameters are fixed at construction (validated)
        """
    @property
    def theta_interval(self) -> Interval:
        ...
    @property
    def theta_star(self) -> float:
        ...
    @property
    def xf_interval(self) -> Interval:
        ...
class SafetyParams:
    """
    Limits and timeouts of the safety layer (safety_supervisor.hpp).
    """
    allow_correction_at_standstill: bool
    predict_held_features: bool
    @staticmethod
    def for_frame_rate(fps: typing.SupportsFloat | typing.SupportsIndex) -> SafetyParams:
        ...
    def __init__(self, **kwargs) -> None:
        ...
    def validate(self) -> None:
        ...
    @property
    def absurd_command(self) -> float:
        ...
    @absurd_command.setter
    def absurd_command(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def accel_max(self) -> float:
        ...
    @accel_max.setter
    def accel_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def bad_clock_dt(self) -> float:
        ...
    @bad_clock_dt.setter
    def bad_clock_dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def blind_crawl_time(self) -> float:
        ...
    @blind_crawl_time.setter
    def blind_crawl_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cue_force(self) -> float:
        ...
    @cue_force.setter
    def cue_force(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cue_hz(self) -> float:
        ...
    @cue_hz.setter
    def cue_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def degraded_omega_max(self) -> float:
        ...
    @degraded_omega_max.setter
    def degraded_omega_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def degraded_u_max(self) -> float:
        ...
    @degraded_u_max.setter
    def degraded_u_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feature_confirm_time(self) -> float:
        ...
    @feature_confirm_time.setter
    def feature_confirm_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feature_hold_time(self) -> float:
        ...
    @feature_hold_time.setter
    def feature_hold_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feature_jump(self) -> float:
        ...
    @feature_jump.setter
    def feature_jump(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feature_predict_time(self) -> float:
        ...
    @feature_predict_time.setter
    def feature_predict_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feature_rate(self) -> float:
        ...
    @feature_rate.setter
    def feature_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feature_reanchor_time(self) -> float:
        ...
    @feature_reanchor_time.setter
    def feature_reanchor_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def force_max(self) -> float:
        ...
    @force_max.setter
    def force_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def force_rate_max(self) -> float:
        ...
    @force_rate_max.setter
    def force_rate_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def frame_timeout(self) -> float:
        ...
    @frame_timeout.setter
    def frame_timeout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joystick_timeout(self) -> float:
        ...
    @joystick_timeout.setter
    def joystick_timeout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_abs_theta_m(self) -> float:
        ...
    @max_abs_theta_m.setter
    def max_abs_theta_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_abs_x_f(self) -> float:
        ...
    @max_abs_x_f.setter
    def max_abs_x_f(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_confidence(self) -> float:
        ...
    @min_confidence.setter
    def min_confidence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def neutral_omega(self) -> float:
        ...
    @neutral_omega.setter
    def neutral_omega(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def neutral_u(self) -> float:
        ...
    @neutral_u.setter
    def neutral_u(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def odom_timeout(self) -> float:
        ...
    @odom_timeout.setter
    def odom_timeout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def omega_accel_max(self) -> float:
        ...
    @omega_accel_max.setter
    def omega_accel_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def omega_max(self) -> float:
        ...
    @omega_max.setter
    def omega_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def prediction_rate(self) -> float:
        ...
    @prediction_rate.setter
    def prediction_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reanchor_time(self) -> float:
        ...
    @reanchor_time.setter
    def reanchor_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stop_decel(self) -> float:
        ...
    @stop_decel.setter
    def stop_decel(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u_max(self) -> float:
        ...
    @u_max.setter
    def u_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u_reverse_max(self) -> float:
        ...
    @u_reverse_max.setter
    def u_reverse_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class InputClock:
    """
    Freshness of one input stream on the loop's clock (input_clock.hpp).
    """
    def __init__(self, timeout: typing.SupportsFloat | typing.SupportsIndex, reanchor_time: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def reset(self) -> None:
        ...
    def update(self, now: typing.SupportsFloat | typing.SupportsIndex, received: typing.SupportsFloat | typing.SupportsIndex, stamp: typing.SupportsFloat | typing.SupportsIndex | None = None) -> str:
        """
        One tick; returns the verdict: fresh, no_message, old, bad_stamp, stamp_backwards, stamp_ahead, stamp_behind.
        """
    @property
    def fresh(self) -> bool:
        ...
    @property
    def offset(self) -> float:
        ...
class SafetyInput:
    """
    One tick's inputs of the safety layer (safety_supervisor.hpp); times on the loop's clock [s], stamps on the sources' clocks [s].
    """
    enabled: bool
    features_valid: bool
    s: Features
    def __init__(self, **kwargs) -> None:
        """
        SafetyInput(**fields): the defaults (no frame, no joystick reading, features NaN) with the given fields.
        """
    @property
    def confidence(self) -> float:
        ...
    @confidence.setter
    def confidence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def corridor_width_m(self) -> float:
        ...
    @corridor_width_m.setter
    def corridor_width_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def frame_digest(self) -> int:
        ...
    @frame_digest.setter
    def frame_digest(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def frame_stamp(self) -> float | None:
        ...
    @frame_stamp.setter
    def frame_stamp(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def frame_t(self) -> float:
        ...
    @frame_t.setter
    def frame_t(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joystick_stamp(self) -> float | None:
        ...
    @joystick_stamp.setter
    def joystick_stamp(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def joystick_t(self) -> float:
        ...
    @joystick_t.setter
    def joystick_t(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def odom_omega(self) -> float:
        ...
    @odom_omega.setter
    def odom_omega(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def odom_t(self) -> float:
        ...
    @odom_t.setter
    def odom_t(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def odom_u(self) -> float:
        ...
    @odom_u.setter
    def odom_u(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def omega_op(self) -> float:
        ...
    @omega_op.setter
    def omega_op(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def t(self) -> float:
        ...
    @t.setter
    def t(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u_op(self) -> float:
        ...
    @u_op.setter
    def u_op(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SafetyOutput:
    """
    One tick of the safety layer: what goes to the motors and device.
    """
    @property
    def control(self) -> ControlOutput:
        """
        the paper's law before the safety rules
        """
    @property
    def corridor_width_m(self) -> float:
        """
        W_cor of the law's θ_m intervals this tick (measured or configured) [m]
        """
    @property
    def feature_age(self) -> float:
        """
        [s]
        """
    @property
    def force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        (f_x, f_y) [N]
        """
    @property
    def frame_freshness(self) -> str:
        ...
    @property
    def joystick_freshness(self) -> str:
        ...
    @property
    def law_ran(self) -> bool:
        ...
    @property
    def must_stop(self) -> bool:
        ...
    @property
    def odom_used(self) -> bool:
        ...
    @property
    def omega(self) -> float:
        """
        [rad/s]
        """
    @property
    def reason_names(self) -> str:
        ...
    @property
    def reasons(self) -> int:
        ...
    @property
    def state(self) -> str:
        ...
    @property
    def u(self) -> float:
        """
        [m/s]
        """
class SafetySupervisor:
    """
    Wraps an AssistanceController with the safety rules.
    """
    def __init__(self, controller: AssistanceController, params: SafetyParams = ...) -> None:
        ...
    def reset(self) -> None:
        ...
    def set_control_params(self, control: ControlParams) -> None:
        """
        Live tuning: the law's parameters replaced between ticks, the safety state and limits kept.
        """
    def step(self, input: SafetyInput) -> SafetyOutput:
        """
        One tick from a SafetyInput; never raises for bad values, outputs always finite and within the limits.
        """
    @property
    def armed(self) -> bool:
        ...
    @property
    def configured_corridor_width(self) -> float:
        """
        ControlParams.corridor_width as given [m] (controller.params: the one in use)
        """
    @property
    def controller(self) -> AssistanceController:
        ...
    @property
    def params(self) -> SafetyParams:
        ...
class Camera:
    """
    Calibrated camera: a pinhole with OpenCV's distortion, 5 coefficients (k1, k2, p1, p2, k3) or 8 (k4, k5, k6 too: the rational model), or OpenCV's fisheye model (fisheye=True: k1-k4 on the angle, ROS equidistant).
    """
    @staticmethod
    def from_fov(width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, hfov_rad: typing.SupportsFloat | typing.SupportsIndex) -> Camera:
        ...
    def __init__(self, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, fx: typing.SupportsFloat | typing.SupportsIndex, fy: typing.SupportsFloat | typing.SupportsIndex, cx: typing.SupportsFloat | typing.SupportsIndex, cy: typing.SupportsFloat | typing.SupportsIndex, dist: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex] = [], fisheye: bool = False) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def resized(self, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex) -> Camera:
        """
        the same camera seen through the image resized to width x height (cv::resize's pixel centres; the distortion unchanged)
        """
    @property
    def cx(self) -> float:
        """
        in [px]
        """
    @property
    def cy(self) -> float:
        """
        in [px]
        """
    @property
    def dist(self) -> list[float]:
        """
        k1, k2, p1, p2, k3 (and k4, k5, k6 for the rational model)
        """
    @property
    def distortion_model(self) -> str:
        """
        the ROS name of the distortion model: plumb_bob (5 coefficients), rational_polynomial (8) or equidistant (OpenCV's fisheye, 4)
        """
    @property
    def fisheye(self) -> bool:
        """
        OpenCV's fisheye (equidistant) model
        """
    @property
    def fx(self) -> float:
        """
        in [px]
        """
    @property
    def fy(self) -> float:
        """
        in [px]
        """
    @property
    def has_distortion(self) -> bool:
        ...
    @property
    def height(self) -> int:
        """
        in [px]
        """
    @property
    def horizontal_fov(self) -> float:
        """
        in [rad]
        """
    @property
    def width(self) -> int:
        """
        in [px]
        """
class PerceptionParams:
    """
    Knobs of the feature extraction (§4); units in the names.
    """
    lsd_refine: bool
    def __init__(self, **kwargs) -> None:
        """
        PerceptionParams(**fields): defaults overridden by the given fields, validated.
        """
    def validate(self) -> None:
        ...
    @property
    def agree_rad(self) -> float:
        """
        azimuth gap allowed between the vanishing direction and the scene's forward axis, in [rad]
        """
    @agree_rad.setter
    def agree_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def alpha_f(self) -> float:
        """
        temporal filter α_f of §4.1
        """
    @alpha_f.setter
    def alpha_f(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def boundary_hold_gain(self) -> float:
        """
        boundary hysteresis: a candidate near the last frame's boundary scores up to 1 + this times more (0: off; default 3, BoundaryParams::hold_gain)
        """
    @boundary_hold_gain.setter
    def boundary_hold_gain(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def boundary_hold_sigma_rad(self) -> float:
        """
        angular width of the boundary hysteresis, in [rad]
        """
    @boundary_hold_sigma_rad.setter
    def boundary_hold_sigma_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ed_anchor_threshold(self) -> int:
        """
        EDLines: anchor's |grad I| above its neighbours'
        """
    @ed_anchor_threshold.setter
    def ed_anchor_threshold(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def ed_fit_error_px(self) -> float:
        """
        EDLines: largest RMS line-fit error, in [px] at the processing scale
        """
    @ed_fit_error_px.setter
    def ed_fit_error_px(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ed_gradient_threshold(self) -> int:
        """
        EDLines: |grad I| of an edge pixel (8-bit Prewitt)
        """
    @ed_gradient_threshold.setter
    def ed_gradient_threshold(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_distance_px(self) -> float:
        ...
    @foot_distance_px.setter
    def foot_distance_px(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def forward_margin(self) -> float:
        """
        the scene's forward axis may project this fraction of the image width outside it
        """
    @forward_margin.setter
    def forward_margin(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gate_rad(self) -> float:
        ...
    @gate_rad.setter
    def gate_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def horizon_sigma_rad(self) -> float:
        """
        Manhattan prior; 0 disables it
        """
    @horizon_sigma_rad.setter
    def horizon_sigma_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def inlier_rad(self) -> float:
        ...
    @inlier_rad.setter
    def inlier_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def integrity_checks(self) -> bool:
        """
        corridor integrity checks (not_a_corridor, inconsistent_width); False: every frame passes
        """
    @integrity_checks.setter
    def integrity_checks(self, arg1: bool) -> None:
        ...
    @property
    def level_camera_prior(self) -> bool:
        """
        the Manhattan prior uses a level camera's vertical (0, 1, 0) unless one is measured near it
        """
    @level_camera_prior.setter
    def level_camera_prior(self, arg1: bool) -> None:
        ...
    @property
    def line_detector(self) -> str:
        """
        detector of a full detection: 'lsd' (OpenCV's LSD) or 'edlines' (ximgproc EdgeDrawing lines)
        """
    @line_detector.setter
    def line_detector(self, arg1: str) -> None:
        ...
    @property
    def max_held_frames(self) -> int:
        ...
    @max_held_frames.setter
    def max_held_frames(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_rival_ratio(self) -> float:
        """
        a rival Manhattan frame with more than this share of the frame's horizon vote: not a corridor (ambiguous); 1: never
        """
    @max_rival_ratio.setter
    def max_rival_ratio(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_tilt_rad(self) -> float:
        """
        in [rad]
        """
    @max_tilt_rad.setter
    def max_tilt_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_confidence(self) -> float:
        ...
    @min_confidence.setter
    def min_confidence(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_confirmed_frames(self) -> int:
        ...
    @min_confirmed_frames.setter
    def min_confirmed_frames(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_distinct_directions(self) -> int:
        ...
    @min_distinct_directions.setter
    def min_distinct_directions(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_length_px(self) -> float:
        ...
    @min_length_px.setter
    def min_length_px(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outside_gate_weight(self) -> float:
        ...
    @outside_gate_weight.setter
    def outside_gate_weight(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outside_image_weight(self) -> float:
        ...
    @outside_image_weight.setter
    def outside_image_weight(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def processing_scale(self) -> float:
        """
        scale LSD runs at, in (0, 1]
        """
    @processing_scale.setter
    def processing_scale(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking(self) -> bool:
        """
        line tracking between full detections (LSD on strips along the predicted lines)
        """
    @tracking.setter
    def tracking(self, arg1: bool) -> None:
        ...
    @property
    def tracking_band_px(self) -> float:
        """
        band half-width at the VP, in [px]
        """
    @tracking_band_px.setter
    def tracking_band_px(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_confirm_detection(self) -> bool:
        """
        track from a full detection only when it continues a valid frame (VP within max_vp_jump_rad)
        """
    @tracking_confirm_detection.setter
    def tracking_confirm_detection(self, arg1: bool) -> None:
        ...
    @property
    def tracking_extra_lines(self) -> int:
        """
        vanishing-point lines tracked besides the two boundaries
        """
    @tracking_extra_lines.setter
    def tracking_extra_lines(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_max_vp_jump_rad(self) -> float:
        """
        VP farther than this from its prediction: tracking lost, in [rad]
        """
    @tracking_max_vp_jump_rad.setter
    def tracking_max_vp_jump_rad(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_min_support_px(self) -> float:
        """
        a tracked boundary's line pieces must sum to this, in [px]
        """
    @tracking_min_support_px.setter
    def tracking_min_support_px(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_piece_fit_px(self) -> float:
        """
        a boundary piece's ends lie this close to a ray through the VP, in [px]
        """
    @tracking_piece_fit_px.setter
    def tracking_piece_fit_px(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_revalidate_frames(self) -> int:
        """
        tracked frames in a row before a full detection re-validates
        """
    @tracking_revalidate_frames.setter
    def tracking_revalidate_frames(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_strip_scale_across(self) -> float:
        """
        strip resolution across the tracked line, in LSD-image pixels per pixel
        """
    @tracking_strip_scale_across.setter
    def tracking_strip_scale_across(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_strip_scale_along(self) -> float:
        """
        strip resolution along the tracked line, in LSD-image pixels per pixel
        """
    @tracking_strip_scale_along.setter
    def tracking_strip_scale_along(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_velocity_gain(self) -> float:
        """
        share of the last frame's motion the prediction extrapolates (1: constant velocity, 0: none)
        """
    @tracking_velocity_gain.setter
    def tracking_velocity_gain(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_vp_window_px(self) -> float:
        """
        half-size of the window around the predicted VP, in [px] (0: none)
        """
    @tracking_vp_window_px.setter
    def tracking_vp_window_px(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vertical_tolerance_rad(self) -> float:
        ...
    @vertical_tolerance_rad.setter
    def vertical_tolerance_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vp_distance_px(self) -> float:
        ...
    @vp_distance_px.setter
    def vp_distance_px(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def width_memory_min_frames(self) -> int:
        """
        two-boundary frames within width_memory_s needed to use their width
        """
    @width_memory_min_frames.setter
    def width_memory_min_frames(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def width_memory_s(self) -> float:
        """
        a hidden boundary is inferred from the median width the two-boundary frames of the last this many seconds measured (corridor_width_memory.hpp), in [s]; 0: always from the configured corridor width
        """
    @width_memory_s.setter
    def width_memory_s(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def width_tolerance(self) -> float:
        """
        implied corridor width vs W_cor, relative; 0: no width check (unknown h and W_cor)
        """
    @width_tolerance.setter
    def width_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def working_width(self) -> int:
        """
        frames wider are resized to this width before perception (the pixel thresholds were tuned at 640 px), in [px]; 0: every frame at its own size
        """
    @working_width.setter
    def working_width(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class CorridorFeatures(Features):
    """
    The visual features of one frame (§4) as measured; pixels of the input image.
    """
    def __repr__(self) -> str:
        ...
    @property
    def check(self) -> str:
        """
        integrity: 'passed', 'not_a_corridor' or 'inconsistent_width'
        """
    @property
    def check_reason(self) -> str:
        """
        why the check failed, in words
        """
    @property
    def confidence(self) -> float:
        """
        in [0, 1], calibrated: higher = lower error; 0 when not valid
        """
    @property
    def floor_end_v(self) -> typing.Any:
        """
        input-image row where the floor ends (far wall or obstacle) [px], or None
        """
    @property
    def forward_agreement_rad(self) -> typing.Any:
        """
        azimuth gap between the vanishing direction and the scene's forward axis [rad], or None
        """
    @property
    def forward_support(self) -> typing.Any:
        """
        share of the whole-horizon vote on the scene's forward axis, or None
        """
    @property
    def forward_u(self) -> typing.Any:
        """
        column where the scene's forward axis projects, rectified [px], or None (behind the camera)
        """
    @property
    def frame_rival(self) -> typing.Any:
        """
        the best other Manhattan frame's horizon vote over the frame's (1: a tie), or None
        """
    @property
    def inferred_width_m(self) -> typing.Any:
        """
        the width W a hidden boundary was inferred from, in [m]; None with both boundaries (or none)
        """
    @property
    def inferred_width_measured(self) -> bool:
        """
        that W is the one the last frames measured (the width memory), not the configured W_cor
        """
    @property
    def inlier_share(self) -> float:
        """
        inlier length / non-vertical length of the vanishing-point vote, in [0, 1]
        """
    @property
    def lateral_support(self) -> typing.Any:
        """
        share of the whole-horizon vote on the scene's lateral axis, or None
        """
    @property
    def left_boundary(self) -> typing.Any:
        """
        [[u1, v1], [u2, v2]] in input pixels (vanishing point -> image border), or None
        """
    @property
    def measured_support(self) -> typing.Any:
        """
        share of the whole-horizon vote at the vanishing direction's azimuth, or None
        """
    @property
    def measured_vp_px(self) -> typing.Any:
        """
        (u, v) in input pixels of the measured point, also when the integrity check rejected it, or None
        """
    @property
    def recent_width_m(self) -> typing.Any:
        """
        median width of the valid two-boundary frames of the last width_memory_s, this one included, in [m] (the law's W_cor with ControlParams.measured_width); None: too few
        """
    @property
    def right_boundary(self) -> typing.Any:
        ...
    @property
    def second_vote(self) -> bool:
        """
        the vanishing point came from the vote gated around the scene's forward axis
        """
    @property
    def theta_m_from_width(self) -> bool:
        """
        one boundary only: θ_m used the corridor width inferred_width_m
        """
    @property
    def valid(self) -> bool:
        """
        x_f and θ_m both usable
        """
    @property
    def valid_left(self) -> bool:
        ...
    @property
    def valid_right(self) -> bool:
        ...
    @property
    def valid_vp(self) -> bool:
        ...
    @property
    def vp_directions(self) -> int:
        """
        distinct lines among the inliers
        """
    @property
    def vp_inliers(self) -> int:
        """
        of which through the vanishing point
        """
    @property
    def vp_lines(self) -> int:
        """
        non-vertical segments that voted
        """
    @property
    def vp_px(self) -> typing.Any:
        """
        (u, v) in input pixels, or None
        """
    @property
    def vp_u(self) -> float:
        """
        vanishing point column, input pixels [px] (NaN: none)
        """
    @property
    def vp_v(self) -> float:
        """
        vanishing point row, input pixels [px] (NaN: none)
        """
    @property
    def width_m(self) -> typing.Any:
        """
        corridor width h |tan θ_l - tan θ_r| [m] (both boundaries), or None
        """
class PipelineResult:
    """
    One frame: features, command, force, timings.
    """
    def __repr__(self) -> str:
        ...
    @property
    def control(self) -> ControlOutput:
        ...
    @property
    def features(self) -> CorridorFeatures:
        ...
    @property
    def force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        (f_x, f_y) [N]
        """
    @property
    def h(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        (h_xf, h_thetam)
        """
    @property
    def message(self) -> str:
        ...
    @property
    def omega(self) -> float:
        """
        [rad/s]
        """
    @property
    def status(self) -> str:
        """
        'ok', 'no_vanishing_point', 'no_boundary', 'not_a_corridor' or 'inconsistent_width' (all but 'ok': stopped)
        """
    @property
    def t(self) -> float:
        """
        [s]
        """
    @property
    def timings_ms(self) -> dict:
        """
        stage -> [ms], in pipeline order, plus 'total'
        """
    @property
    def track_loss(self) -> str:
        """
        why the frame was not tracked: 'none' (tracked), 'not_ready', 'revalidate', 'vp_support', 'vp_jump', 'boundary_lost', 'boundary_jump', 'boundary_support', 'inconsistent_width'
        """
    @property
    def tracked(self) -> bool:
        """
        features tracked from the last frame (timing stage 'track'), not fully detected ('lsd')
        """
    @property
    def u(self) -> float:
        """
        [m/s]
        """
class Pipeline:
    """
    rectify -> features (§4) -> AssistanceController (§5), one call per frame.
    """
    def __init__(self, camera: Camera, params: ControlParams, perception: typing.Any = None) -> None:
        ...
    def overlay(self, image: typing.Any, result: PipelineResult, h_xf: typing.SupportsFloat | typing.SupportsIndex = ..., h_theta: typing.SupportsFloat | typing.SupportsIndex = ..., lines: collections.abc.Sequence[str] = [], truth: typing.Any = None, corridor_width_m: typing.SupportsFloat | typing.SupportsIndex = ...) -> numpy.typing.NDArray[numpy.uint8]:
        """
        BGR HxWx3 copy of the image with the features drawn (Figs. 10, 15, 16), the numbers and a legend; h_xf/h_theta: the weights the supervisor's law used (perceive reports none), lines: text for the panel, truth: the simulator's ground truth (Features or its dict), drawn in orange; corridor_width_m: the W_cor the supervisor's law used [m] (its θ_m limits are drawn; NaN: the pipeline's own).
        """
    def perceive(self, image: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> PipelineResult:
        """
        Features only (control zero): what the chair's loop runs; the SafetySupervisor runs the law.
        """
    def reset(self) -> None:
        """
        Forget the temporal filter (a new sequence).
        """
    def set_corridor_width(self, width_m: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        W_cor [m] (e.g. features.width_m measured at start): θ_m intervals + hidden boundary.
        """
    def step(self, image: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex = 0.0, u_op: typing.SupportsFloat | typing.SupportsIndex = 0.0, omega_op: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> PipelineResult:
        """
        One frame through the paper's law (unbounded: offline use only, never sent to a chair): image HxW uint8 or HxWx3 BGR, t [s], u_op [m/s], omega_op [rad/s].
        """
    @property
    def camera(self) -> Camera:
        ...
    @property
    def corridor_width(self) -> float:
        """
        [m]
        """
    @property
    def theta_interval(self) -> Interval:
        ...
    @property
    def theta_star(self) -> float:
        ...
    @property
    def working_camera(self) -> Camera:
        """
        the camera the features are computed through: camera resized to the perception's working_width when the frames are wider, else camera
        """
    @property
    def xf_interval(self) -> Interval:
        ...
class LineSegmentDetector:
    """
    OpenCV LSD, optionally on a downscaled image.
    """
    def __init__(self, processing_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0, refine: bool = True, lsd_scale: typing.SupportsFloat | typing.SupportsIndex = 0.8, min_length_px: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def detect(self, image: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Segments (N x 4: u1, v1, u2, v2) in full-resolution pixels.
        """
class Overlay:
    """
    The pipeline's overlay for a camera, without a pipeline: features from a log record or the simulator's ground truth (no interval limits: those are the pipeline's).
    """
    def __init__(self, camera: Camera) -> None:
        ...
    def draw(self, image: typing.Any, features: typing.Any = None, truth: typing.Any = None, h_xf: typing.SupportsFloat | typing.SupportsIndex = ..., h_theta: typing.SupportsFloat | typing.SupportsIndex = ..., lines: collections.abc.Sequence[str] = [], status: str = '', corridor_width_m: typing.SupportsFloat | typing.SupportsIndex = ...) -> numpy.typing.NDArray[numpy.uint8]:
        """
        BGR HxWx3 copy of the image with `features` (Features or a dict: a log record) and `truth` (the simulator's ground truth, orange) drawn, the panel (weights h, lines) and the legend; corridor_width_m is accepted as Pipeline.overlay's and unused (no limits are drawn here).
        """
class Turn:
    """
    Optional L-turn at the end of the corridor's first leg.
    
    Members:
    
      none
    
      left
    
      right
    """
    __members__: typing.ClassVar[dict[str, Turn]]
    left: typing.ClassVar[Turn]
    none: typing.ClassVar[Turn]
    right: typing.ClassVar[Turn]
    @typing.overload
    def __eq__(self, other: Turn) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Turn) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ChairPose:
    """
    Mid-axle pose on the floor: x, y [m], yaw [rad] (left positive).
    """
    def __init__(self, x: typing.SupportsFloat | typing.SupportsIndex = 0.0, y: typing.SupportsFloat | typing.SupportsIndex = 0.0, yaw: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def x(self) -> float:
        ...
    @x.setter
    def x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def y(self) -> float:
        ...
    @y.setter
    def y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw(self) -> float:
        ...
    @yaw.setter
    def yaw(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CameraPose:
    """
    Camera optical centre [m] and world_R_cam (columns: camera axes in the world).
    """
    @staticmethod
    def level(position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], yaw: typing.SupportsFloat | typing.SupportsIndex) -> CameraPose:
        """
        A level camera at `position` [m] looking along `yaw` [rad].
        """
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def world_R_cam(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @property
    def yaw(self) -> float:
        ...
class Walker:
    """
    A person walking (billboard occluder); bounces inside the first leg.
    """
    def __init__(self, x: typing.SupportsFloat | typing.SupportsIndex = 5.0, y: typing.SupportsFloat | typing.SupportsIndex = 0.0, vx: typing.SupportsFloat | typing.SupportsIndex = 1.2, vy: typing.SupportsFloat | typing.SupportsIndex = 0.0, width: typing.SupportsFloat | typing.SupportsIndex = 0.5, height: typing.SupportsFloat | typing.SupportsIndex = 1.75, albedo: typing.SupportsFloat | typing.SupportsIndex = 0.25) -> None:
        ...
    @property
    def vx(self) -> float:
        ...
    @vx.setter
    def vx(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vy(self) -> float:
        ...
    @vy.setter
    def vy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def x(self) -> float:
        ...
    @x.setter
    def x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def y(self) -> float:
        ...
    @y.setter
    def y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CorridorSpec:
    """
    Corridor geometry, decoration and lighting (see corridor_world.hpp).
    """
    def __init__(self, **kwargs) -> None:
        """
        CorridorSpec(**fields): defaults overridden by the given fields, validated.
        """
    def validate(self) -> None:
        ...
    @property
    def door_spacing(self) -> float:
        """
        mean door spacing [m], 0 = none
        """
    @door_spacing.setter
    def door_spacing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def height(self) -> float:
        """
        floor to ceiling [m]
        """
    @height.setter
    def height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def length(self) -> float:
        """
        first leg, x = 0 to the end wall or the turn [m]
        """
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def light_spacing(self) -> float:
        """
        ceiling light spacing [m]
        """
    @light_spacing.setter
    def light_spacing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lighting(self) -> float:
        """
        overall light level, 1 = nominal
        """
    @lighting.setter
    def lighting(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lights_off(self) -> float:
        """
        share of lights off [0, 1]
        """
    @lights_off.setter
    def lights_off(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def poster_spacing(self) -> float:
        """
        mean poster spacing [m], 0 = none
        """
    @poster_spacing.setter
    def poster_spacing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        placement and texture seed
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def skirting_height(self) -> float:
        """
        skirting board height [m]
        """
    @skirting_height.setter
    def skirting_height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def start(self) -> float:
        """
        back wall x [m]
        """
    @start.setter
    def start(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def turn(self) -> Turn:
        """
        Turn.none / left / right
        """
    @turn.setter
    def turn(self, arg0: Turn) -> None:
        ...
    @property
    def turn_length(self) -> float:
        """
        second leg [m]
        """
    @turn_length.setter
    def turn_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def walkers(self) -> list[Walker]:
        """
        list of Walker
        """
    @walkers.setter
    def walkers(self, arg0: collections.abc.Sequence[Walker]) -> None:
        ...
    @property
    def width(self) -> float:
        """
        wall to wall [m]
        """
    @width.setter
    def width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CorridorAxis:
    """
    Centre line of a leg: point (x, y) [m], heading [rad], width [m], end [m].
    """
    @property
    def end(self) -> float:
        ...
    @property
    def heading(self) -> float:
        ...
    @property
    def width(self) -> float:
        ...
    @property
    def x(self) -> float:
        ...
    @property
    def y(self) -> float:
        ...
class CorridorWorld:
    """
    The simulated corridor built from a CorridorSpec.
    """
    def __init__(self, spec: CorridorSpec) -> None:
        ...
    def axis_at(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex) -> CorridorAxis:
        ...
    def first_leg(self) -> CorridorAxis:
        ...
    def illumination(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex) -> float:
        ...
    def people_at(self, t: typing.SupportsFloat | typing.SupportsIndex) -> list[typing.Annotated[list[float], "FixedSize(3)"]]:
        """
        People at time t [s] as (x, y, width) [m].
        """
    def second_leg(self) -> CorridorAxis:
        ...
    def wall_distance(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Signed distance [m] from a floor point to the nearest wall (> 0 inside).
        """
    def wall_distances(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        wall_distance of each row of an (N, 2) array.
        """
    def wall_segments(self) -> list[typing.Annotated[list[float], "FixedSize(4)"]]:
        """
        Walls as floor-plan segments (x0, y0, x1, y1) [m].
        """
    @property
    def spec(self) -> CorridorSpec:
        ...
class RenderSettings:
    """
    Exposure gain, gamma, vignetting, noise sigma [DN], noise seed.
    """
    def __init__(self, exposure: typing.SupportsFloat | typing.SupportsIndex = 1.0, gamma: typing.SupportsFloat | typing.SupportsIndex = 0.8, vignetting: typing.SupportsFloat | typing.SupportsIndex = 0.25, noise_sigma: typing.SupportsFloat | typing.SupportsIndex = 2.0, noise_seed: typing.SupportsInt | typing.SupportsIndex = 0, shading_step: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        ...
    @property
    def exposure(self) -> float:
        ...
    @exposure.setter
    def exposure(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gamma(self) -> float:
        ...
    @gamma.setter
    def gamma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def noise_seed(self) -> int:
        ...
    @noise_seed.setter
    def noise_seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def noise_sigma(self) -> float:
        ...
    @noise_sigma.setter
    def noise_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shading_step(self) -> int:
        ...
    @shading_step.setter
    def shading_step(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def vignetting(self) -> float:
        ...
    @vignetting.setter
    def vignetting(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CorridorRenderer:
    """
    Ray-cast renderer of the chair camera's view (distorted by the camera's model).
    """
    def __init__(self, camera: Camera) -> None:
        ...
    def render(self, world: CorridorWorld, poses: collections.abc.Sequence[CameraPose], t: typing.SupportsFloat | typing.SupportsIndex = 0.0, settings: RenderSettings = ...) -> numpy.typing.NDArray[numpy.uint8]:
        """
        8-bit grey frame (H, W) at time t [s]; several poses are averaged (motion blur).
        """
def camera_pose(chair: ChairPose, mount: CameraMount) -> CameraPose:
    """
    Camera pose of a chair pose.
    """
def continuous_inverse(J: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], h: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    J^⊕H of eq (10), any k.
    """
def feature_jacobian(s: Features, mount: CameraMount) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
    """
    J_s = L_s cWr rJr (eq 7) through ViSP, of the features s (x_f, y_f, theta_m, rho_m).
    """
def ground_truth_features(camera: Camera, pose: CameraPose, world: CorridorWorld) -> CorridorFeatures:
    """
    Exact features (x_f, y_f, θ_l, θ_r, θ_m, ρ_m of eq 4-5, pixels, validity) of a camera pose in the leg it stands in, as CorridorFeatures.
    """
def ground_truth_features_axis(camera: Camera, pose: CameraPose, axis: CorridorAxis) -> CorridorFeatures:
    """
    ground_truth_features for a given leg axis.
    """
def law_corridor_width(params: ControlParams, measured_m: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    The W_cor of the law's θ_m intervals for a measured width [m] (NaN: none): the measured one within [max(0.5 corridor_width, margin_l + margin_r + 0.02), 1.5 corridor_width] with params.measured_width, else corridor_width (measured_corridor_width.hpp).
    """
def law_corridor_width_bounds(params: ControlParams) -> tuple[float, float]:
    """
    (lo, hi) [m] the measured width is clamped to with params.measured_width (measured_corridor_width.hpp).
    """
def line_rho_through(x_f: typing.SupportsFloat | typing.SupportsIndex, y_f: typing.SupportsFloat | typing.SupportsIndex, theta: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    eq (4): rho = x_f cos(theta) + y_f sin(theta) of the line of normal angle theta [rad] through (x_f, y_f).
    """
def median_line(x_f: typing.SupportsFloat | typing.SupportsIndex, y_f: typing.SupportsFloat | typing.SupportsIndex, theta_l: typing.SupportsFloat | typing.SupportsIndex, theta_r: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float]:
    """
    (theta_m, rho_m) of eq (5) and (4) from the boundaries [rad] and the vanishing point (normalized).
    """
def set_num_threads(n: typing.SupportsInt | typing.SupportsIndex) -> None:
    """
    OpenCV's worker threads (1: everything on the calling thread).
    """
def theta_star(w: typing.SupportsFloat | typing.SupportsIndex, h: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    θ_m* = atan(-w/h) (paper-notes item 4).
    """
SAFETY_CAPS: dict = {'frame_timeout': 0.3, 'joystick_timeout': 0.2, 'u_max': 0.8, 'u_reverse_max': 0.3, 'omega_max': 1.0, 'accel_max': 1.0, 'stop_decel_min': 2.0, 'omega_accel_max': 4.0, 'force_max': 2.31, 'force_rate_max': 30.0, 'degraded_u_max': 0.15, 'degraded_omega_max': 0.5, 'blind_crawl_time': 3.0, 'absurd_command': 10.0, 'feature_confirm_time_min': 0.5}
__version__: str = '0.1.0'

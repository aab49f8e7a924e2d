"""The closed loop: rendered frame → perception + control → chair, joystick and user.

Per camera frame (``fps``):
    1. render the chair camera's view (``CorridorRenderer``; motion blur while turning, exposure drift, noise);
    2. ground-truth features of the pose (``ground_truth_features``), logged beside the measured ones;
    3. the stick → (u_op, ω_op); the real ``Pipeline.step(image, t, u_op, ω_op)`` (or, with
       ``perception="oracle"``, ``AssistanceController.step`` on the ground-truth features);
    4. the mode picks the chair command: ``manual`` → (u_op, ω_op); ``assist`` → eq (13) (no force on the
       stick); ``assist_haptic`` → eq (13) plus the eq (14) force on the stick. With ``safety`` (default) the
       assisted modes run the law inside the ``SafetySupervisor`` on the measured features, as the chair does
       (neutral stick → stop, feature hold, limits, force rate); without it the law's output is sent as is;
Between frames (``physics_hz``): the user's hand (delayed view of the true state), the stick under the
force, the chair (latency, limits), and the footprint against the walls.

A run ends at the goal line (``goal_margin_m`` before the end wall), at the first contact of the footprint
with a wall (the chair stops there), or after ``max_time_s``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, asdict
from typing import Callable, Optional

import numpy as np

from .. import _core
from .chair import Chair, ChairParams
from .joystick import HapticJoystick, JoystickParams
from ..frame_freshness import FrameFreshness
from .faults import Fault
from .users import Observation, make_user

__all__ = ["MODES", "Scenario", "RunLog", "run", "make_camera", "make_world"]

MODES = ("manual", "assist", "assist_haptic")


@dataclass
class Scenario:
    """Everything a run depends on. Same scenario + same seed → same run."""
    width_m: float = 1.5
    length_m: float = 20.0
    user: str = "jerky"
    seed: int = 7
    fps: float = 15.0
    physics_hz: float = 60.0
    max_time_s: float = 90.0
    goal_margin_m: float = 2.0          # the goal line is this far before the end wall, in [m]
    start_y_m: float = 0.0              # chair centre from the centre line at start, left positive, in [m]
    start_yaw_rad: float = 0.0
    image_width: int = 640
    image_height: int = 480
    hfov_deg: float = 85.0
    distortion: tuple = (-0.25, 0.07, 0.0, 0.0, 0.0)  # k1, k2, p1, p2, k3 of the simulated lens
    noise_sigma: float = 2.0            # sensor noise, in [DN]
    exposure_drift: float = 0.15        # auto-exposure oscillation amplitude (relative)
    exposure_period_s: float = 9.0
    lighting: float = 1.0
    lights_off: float = 0.25
    walkers: int = 1                    # people walking ahead, away from the chair
    motion_blur_turn_rad_s: float = 0.3  # render 2 poses over the exposure when turning faster than this
    exposure_s: float = 0.02            # exposure time for motion blur, in [s]
    perception: str = "pipeline"        # "pipeline" (real perception on the frames) or "oracle" (ground truth)
    render: Optional[bool] = None       # render frames (default: with the pipeline, or when video is wanted)
    safety: bool = True                 # assisted modes go through the SafetySupervisor, as on the chair
    fault: Optional[Fault] = None       # an injected fault (faults.py), None for a clean run
    # θ_m margins: "footprint" sets them from the simulated chair (its side wall_clearance_m from the wall at the
    # tolerated limits, ControlParams.set_margins_from_footprint); "paper" keeps the paper's 0.15/0.60 m, which
    # on this 0.65 m chair put its right side at the wall at θ_m⁺ (SAFETY.md).
    margins: str = "footprint"
    wall_clearance_m: float = 0.05
    chair: ChairParams = field(default_factory=ChairParams)
    joystick: JoystickParams = field(default_factory=JoystickParams)
    control_overrides: dict = field(default_factory=dict)  # ControlParams fields to change

    def to_dict(self) -> dict:
        d = asdict(self)
        d["distortion"] = list(self.distortion)
        return d


def make_camera(sc: Scenario):
    """The simulated camera (distorted lens): what the perception is given as calibration too."""
    f = sc.image_width / (2.0 * math.tan(math.radians(sc.hfov_deg) / 2.0))
    return _core.Camera(sc.image_width, sc.image_height, f, f, sc.image_width / 2.0, sc.image_height / 2.0,
                        list(sc.distortion))


def make_world(sc: Scenario):
    rng = np.random.default_rng(sc.seed + 1000)
    walkers = []
    for i in range(sc.walkers):
        walkers.append(_core.Walker(x=float(4.0 + 3.0 * i + rng.uniform(0, 2)),
                                    y=float(rng.uniform(-0.3, 0.3) * sc.width_m / 1.5),
                                    vx=float(rng.uniform(1.2, 1.5)), vy=0.0,
                                    albedo=float(rng.uniform(0.15, 0.6))))
    spec = _core.CorridorSpec(width=sc.width_m, length=sc.length_m, lighting=sc.lighting, lights_off=sc.lights_off,
                              seed=sc.seed, walkers=walkers)
    return _core.CorridorWorld(spec)


def make_perception_params():
    """The perception of the simulated chair: its camera is mounted level (camera_pose has no pitch), so the
    vanishing-point search may use the level camera's vertical when blur skews the measured one."""
    perception = _core.PerceptionParams()
    perception.level_camera_prior = True
    return perception


def make_control_params(sc: Scenario):
    params = _core.ControlParams.paper_defaults()
    params.corridor_width = sc.width_m  # W_cor "estimated once at start": the simulator knows it exactly
    if sc.margins == "footprint":
        params.set_margins_from_footprint(sc.chair.width_m, sc.wall_clearance_m)
    elif sc.margins != "paper":
        raise ValueError(f"margins {sc.margins!r} must be 'footprint' or 'paper'")
    for k, v in sc.control_overrides.items():
        setattr(params, k, v)
    params.validate()
    return params


class RunLog:
    """Per-frame columns (numpy arrays after ``finish``) plus the run's outcome."""

    COLUMNS = ("t", "x", "y", "yaw", "u_chair", "omega_chair", "stick_x", "stick_y", "hand_x", "hand_y",
               "u_op", "omega_op", "u", "omega", "f_x", "f_y", "h_xf", "h_theta", "u_c", "omega_c",
               "x_f", "theta_m", "valid", "confidence", "x_f_gt", "theta_m_gt", "clearance", "ms_render", "ms_perception",
               "must_stop", "fault_active", "frame_age")

    def __init__(self, mode: str, scenario: Scenario):
        self.mode = mode
        self.scenario = scenario
        self.rows = {k: [] for k in self.COLUMNS}
        self.status: list[str] = []
        self.safety_state: list[str] = []
        self.collision = False
        self.collision_point = None
        self.min_clearance = math.inf
        self.time_to_end = math.nan
        self.end_reason = ""
        self.trajectory = []  # (t, x, y, yaw) at the physics rate
        self.theta_interval = None
        self.xf_interval = None
        self.theta_star = math.nan

    def add(self, **kw) -> None:
        for k in self.COLUMNS:
            self.rows[k].append(kw.get(k, math.nan))

    def finish(self) -> "RunLog":
        self.cols = {k: np.asarray(v, float) for k, v in self.rows.items()}
        self.trajectory = np.asarray(self.trajectory, float).reshape(-1, 4)
        return self

    def __getitem__(self, k):
        return self.cols[k]


class _SupervisedControl:
    """The supervisor's command and force with the law's activations and correction (when it ran)."""

    def __init__(self, out):
        self.u, self.omega, self.force = out.u, out.omega, out.force
        if out.law_ran:
            self.h, self.u_c = out.control.h, out.control.u_c
        else:
            self.h, self.u_c = (math.nan, math.nan), (0.0, 0.0)


def _oracle_step(controller, gt: dict, u_op: float, omega_op: float):
    return controller.step(x_f=gt["x_f"], y_f=gt["y_f"], theta_m=gt["theta_m"], rho_m=gt["rho_m"], u_op=u_op,
                           omega_op=omega_op)


def _observation(world, chair: Chair, t: float) -> Observation:
    ax = world.axis_at(chair.x, chair.y)
    dx, dy = chair.x - ax.x, chair.y - ax.y
    lateral = -dx * math.sin(ax.heading) + dy * math.cos(ax.heading)
    heading = math.remainder(chair.yaw - ax.heading, 2 * math.pi)
    return Observation(t=t, lateral_m=lateral, heading_rad=heading)


def run(sc: Scenario, mode: str, frame_callback: Optional[Callable] = None, progress: Optional[Callable] = None,
        world=None) -> RunLog:
    """One run of `mode` in scenario `sc`. ``frame_callback(log, k, image, result, pipeline, chair)`` sees every
    frame (for the video; `result` is the PipelineResult, or the ground-truth dict with the oracle);
    ``progress(t)`` is called once per frame with the sim time [s]."""
    if mode not in MODES:
        raise ValueError(f"mode {mode!r} must be one of {', '.join(MODES)}")
    if sc.perception not in ("pipeline", "oracle"):
        raise ValueError(f"perception {sc.perception!r} must be 'pipeline' or 'oracle'")
    world = world or make_world(sc)
    cam = make_camera(sc)
    mount = _core.CameraMount()
    params = make_control_params(sc)
    controller = _core.AssistanceController(params)
    use_pipeline = sc.perception == "pipeline"
    pipeline = _core.Pipeline(cam, params, make_perception_params()) if use_pipeline else None
    supervisor = (_core.SafetySupervisor(controller, _core.SafetyParams.for_frame_rate(sc.fps))
                  if sc.safety and mode != "manual" else None)
    do_render = use_pipeline or (sc.render if sc.render is not None else frame_callback is not None)
    renderer = _core.CorridorRenderer(cam) if do_render else None
    user = make_user(sc.user, sc.seed, omega_max=sc.joystick.omega_max)
    stick = HapticJoystick(sc.joystick)
    chair = Chair(sc.chair, x=0.0, y=sc.start_y_m, yaw=sc.start_yaw_rad)
    log = RunLog(mode, sc)
    log.theta_interval = controller.theta_interval
    log.xf_interval = controller.xf_interval
    log.theta_star = controller.theta_star

    axis = world.first_leg()
    goal_x = axis.end - sc.goal_margin_m
    dt_frame = 1.0 / sc.fps
    n_sub = max(1, int(round(sc.physics_hz / sc.fps)))
    dt = dt_frame / n_sub
    force = np.zeros(2)
    n_frames = int(math.ceil(sc.max_time_s * sc.fps))
    t = 0.0

    def clearance_now() -> float:
        return float(np.min(world.wall_distances(chair.footprint())))

    fault = sc.fault
    freshness = FrameFreshness()
    frame_t = -math.inf      # capture time of the newest fresh frame, in [s]
    log.min_clearance = clearance_now()
    for k in range(n_frames):
        t = k * dt_frame
        pose = _core.camera_pose(_core.ChairPose(chair.x, chair.y, chair.yaw), mount)
        gt = _core.ground_truth_features(cam, pose, world)
        image = None
        ms_render = math.nan
        if renderer is not None:
            t0 = time.perf_counter()
            poses = [pose]
            if abs(chair.omega) > sc.motion_blur_turn_rad_s:
                # the pose at the start of the exposure, from the current velocities
                x0 = chair.x - chair.u * sc.exposure_s * math.cos(chair.yaw)
                y0 = chair.y - chair.u * sc.exposure_s * math.sin(chair.yaw)
                poses = [_core.camera_pose(_core.ChairPose(x0, y0, chair.yaw - chair.omega * sc.exposure_s), mount), pose]
            exposure = 1.0 + sc.exposure_drift * math.sin(2 * math.pi * t / sc.exposure_period_s)
            settings = _core.RenderSettings(exposure=exposure, noise_sigma=sc.noise_sigma, noise_seed=sc.seed * 7919 + k)
            image = renderer.render(world, poses, t, settings)
            ms_render = (time.perf_counter() - t0) * 1e3

        capture_t = t
        if fault is not None and image is not None:
            image, capture_t = fault.on_frame(k, t, image)
        if image is not None and freshness.is_new(image):
            frame_t = max(frame_t, capture_t)  # a frozen (repeated) frame does not refresh the watchdog
        elif image is None and renderer is None:
            frame_t = capture_t  # oracle runs without frames: the ground truth is always fresh

        u_op, omega_op = stick.command()
        joystick_t = t
        if fault is not None:
            u_op, omega_op, joystick_t = fault.on_joystick(t, u_op, omega_op, joystick_t)
        # the pipeline's own law needs finite commands; the supervisor sees the raw ones
        u_pipe = u_op if math.isfinite(u_op) else 0.0
        omega_pipe = omega_op if math.isfinite(omega_op) else 0.0
        t0 = time.perf_counter()
        if use_pipeline and image is None:
            result = None  # dropped frame: no features this tick
            ctl, status = None, "dropped_frame"
            x_f = theta_m = y_f = rho_m = math.nan
            valid, confidence = False, 0.0
        elif use_pipeline:
            result = pipeline.step(image, capture_t, u_pipe, omega_pipe)
            feats = result.features
            ctl = result.control
            status = result.status
            x_f, theta_m, valid = feats.x_f, feats.theta_m, bool(feats.valid)
            y_f, rho_m, confidence = feats.y_f, feats.rho_m, feats.confidence
        else:
            ctl = _oracle_step(controller, gt, u_pipe, omega_pipe) if gt["valid_vp"] else None
            result = ctl
            status = "ok" if ctl is not None else "no_vanishing_point"
            x_f, theta_m, valid = gt["x_f"], gt["theta_m"], bool(gt["valid_vp"])
            y_f, rho_m, confidence = gt["y_f"], gt["rho_m"], 1.0
        safety_state = ""
        if supervisor is not None:
            finite = all(math.isfinite(v) for v in (x_f, y_f, theta_m, rho_m))
            out = supervisor.step(t=t, frame_t=frame_t, joystick_t=joystick_t, u_op=u_op, omega_op=omega_op,
                                  features_valid=valid and finite, confidence=confidence,
                                  x_f=x_f if finite else 0.0, y_f=y_f if finite else 0.0,
                                  theta_m=theta_m if finite else 0.0, rho_m=rho_m if finite else 0.0)
            ctl = _SupervisedControl(out)
            safety_state = out.state
            must_stop = bool(out.must_stop)
        else:
            must_stop = False
        ms_perception = (time.perf_counter() - t0) * 1e3

        if ctl is not None:
            u_a, omega_a = float(ctl.u), float(ctl.omega)
            f_a = np.asarray(ctl.force, float)
            h = np.asarray(ctl.h, float)
            u_c = np.asarray(ctl.u_c, float)
        else:
            u_a = omega_a = 0.0
            f_a = np.zeros(2)
            h = np.array([math.nan, math.nan])
            u_c = np.zeros(2)
        if mode == "manual":
            u_cmd, omega_cmd = u_pipe, omega_pipe
            force = np.zeros(2)
            applied_uc = np.zeros(2)
        else:
            u_cmd, omega_cmd = u_a, omega_a
            force = f_a if mode == "assist_haptic" else np.zeros(2)
            applied_uc = u_c
        if not (math.isfinite(u_cmd) and math.isfinite(omega_cmd)):
            u_cmd = omega_cmd = 0.0
        if not np.all(np.isfinite(force)):
            force = np.zeros(2)
        chair.command(u_cmd, omega_cmd, t)
        clearance = clearance_now()
        log.add(t=t, x=chair.x, y=chair.y, yaw=chair.yaw, u_chair=chair.u, omega_chair=chair.omega,
                stick_x=stick.position[0], stick_y=stick.position[1], u_op=u_op, omega_op=omega_op, u=u_cmd,
                omega=omega_cmd, f_x=force[0], f_y=force[1], h_xf=h[0], h_theta=h[1], u_c=applied_uc[0],
                omega_c=applied_uc[1], x_f=x_f, theta_m=theta_m, valid=float(valid), confidence=confidence,
                x_f_gt=gt["x_f"],
                theta_m_gt=gt["theta_m"], clearance=clearance, ms_render=ms_render, ms_perception=ms_perception,
                hand_x=math.nan, hand_y=math.nan, must_stop=float(must_stop),
                fault_active=float(fault is not None and fault.active(t)), frame_age=t - frame_t)
        log.status.append(status)
        log.safety_state.append(safety_state)
        if frame_callback is not None:
            frame_callback(log, k, image, result if use_pipeline else gt, pipeline, chair)
        if progress is not None:
            progress(t)

        # Physics between frames.
        done = False
        for j in range(n_sub):
            ts = t + j * dt
            hand = user.hand(_observation(world, chair, ts))
            if fault is not None:
                hand = fault.on_hand(ts, hand, supervisor.armed if supervisor is not None else True)
            if j == 0:
                log.rows["hand_x"][-1], log.rows["hand_y"][-1] = float(hand[0]), float(hand[1])
            stick.update(hand, force, dt)
            chair.step(ts, dt)
            log.trajectory.append((ts + dt, chair.x, chair.y, chair.yaw))
            c = clearance_now()
            log.min_clearance = min(log.min_clearance, c)
            if c <= 0.0:
                log.collision = True
                log.collision_point = (chair.x, chair.y)
                log.end_reason = f"collision at t = {ts + dt:.2f} s"
                chair.stop()
                done = True
                break
            if chair.x >= goal_x:
                log.time_to_end = ts + dt
                log.end_reason = f"goal reached at t = {ts + dt:.2f} s"
                done = True
                break
        if done:
            break
    else:
        log.end_reason = f"time limit {sc.max_time_s:.0f} s"
    log.final_pose = (chair.x, chair.y, chair.yaw)
    log.final_corners = chair.corners()
    return log.finish()

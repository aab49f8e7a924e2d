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
from types import SimpleNamespace
from typing import Callable, Optional

import numpy as np

from .. import AssistanceController, Camera, ControlParams, PerceptionParams, Pipeline
from .core import CorridorSpec, CorridorWorld, Walker
from ..devices import SimulatedJoystickDevice
from ..loop import ChairLoop, make_supervisor
from .camera_source import SimCameraSource
from .chair import Chair, ChairParams
from .joystick import HapticJoystick, JoystickParams
from ..config import default_control_params
from .faults import Fault
from .perception_error import RealErrorPerception, load_error_model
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
    distortion: tuple = (-0.25, 0.07, 0.0, 0.0, 0.0)  # k1, k2, p1, p2, k3 (k4, k5, k6: rational) of the lens
    # OpenCV's fisheye model instead (ROS equidistant): `distortion` is then its k1-k4, and hfov_deg the angle the
    # image width spans, f = (W / 2) / (hfov / 2) (equidistant), not the pinhole's (W / 2) / tan(hfov / 2)
    fisheye: bool = False
    noise_sigma: float = 2.0            # sensor noise, in [DN]
    exposure_drift: float = 0.15        # auto-exposure oscillation amplitude (relative)
    exposure_period_s: float = 9.0
    lighting: float = 1.0
    lights_off: float = 0.25
    walkers: int = 1                    # people walking ahead, away from the chair
    motion_blur_turn_rad_s: float = 0.3  # render 2 poses over the exposure when turning faster than this
    exposure_s: float = 0.02            # exposure time for motion blur, in [s]
    # 1: one ray per pixel; 2: one per 2x2 block, radiance interpolated, noise per pixel (RenderSettings.shading_step:
    # 2.4x cheaper frames for long batches, the perception errors measured on both in docs/simulator.md)
    render_step: int = 1
    perception: str = "pipeline"        # "pipeline" (real perception on the frames) or "oracle" (ground truth)
    # The perception's errors on top of the above: "none", "real" (the error model fitted on the real photographs,
    # sim/perception_error.yaml: bias, AR(1) jitter, dropouts, bursts of wrong readings), "stress" (the first fit,
    # on an older pipeline, sim/perception_error_stress.yaml) or a YAML model's path.
    perception_error: str = "none"
    # line tracking between full detections (camera.tracking of a chair YAML); the core's default
    tracking: bool = PerceptionParams().tracking
    # boundary hysteresis of a full detection (camera.boundary_hold), 0 = off; the core's default
    boundary_hold: float = PerceptionParams().boundary_hold_gain
    odometry: bool = True               # the chair's measured velocity reaches the loop (as ROS odom would)
    render: Optional[bool] = None       # render frames (default: with the pipeline, or when video is wanted)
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
    half = math.radians(sc.hfov_deg) / 2.0
    f = sc.image_width / (2.0 * (half if sc.fisheye else math.tan(half)))
    return Camera(sc.image_width, sc.image_height, f, f, sc.image_width / 2.0, sc.image_height / 2.0,
                  list(sc.distortion), bool(sc.fisheye))


def make_world(sc: Scenario):
    rng = np.random.default_rng(sc.seed + 1000)
    walkers = []
    for i in range(sc.walkers):
        walkers.append(Walker(x=float(4.0 + 3.0 * i + rng.uniform(0, 2)),
                                    y=float(rng.uniform(-0.3, 0.3) * sc.width_m / 1.5),
                                    vx=float(rng.uniform(1.2, 1.5)), vy=0.0,
                                    albedo=float(rng.uniform(0.15, 0.6))))
    spec = CorridorSpec(width=sc.width_m, length=sc.length_m, lighting=sc.lighting, lights_off=sc.lights_off,
                              seed=sc.seed, walkers=walkers)
    return CorridorWorld(spec)


def make_perception_params(tracking: Optional[bool] = None, boundary_hold: Optional[float] = None):
    """The perception of the simulated chair: its camera is mounted level (camera_pose has no pitch), so the
    vanishing-point search may use the level camera's vertical when blur skews the measured one; tracking and
    the boundary hysteresis as a chair YAML's camera.tracking and camera.boundary_hold."""
    perception = PerceptionParams()
    perception.level_camera_prior = True
    if tracking is not None:  # None: the core's default
        perception.tracking = bool(tracking)
    if boundary_hold is not None:  # None: the core's default
        perception.boundary_hold_gain = float(boundary_hold)
    return perception


def make_control_params(sc: Scenario):
    # The product's defaults (a chair YAML with nothing in it: config.default_control_params, the reach law,
    # alpha 0.9), then the scenario's corridor and margins; Scenario.control_overrides may change any field.
    params = default_control_params()
    params.corridor_width = sc.width_m  # W_cor "estimated once at start": the simulator knows it exactly
    if sc.margins == "footprint":
        params.set_margins_from_footprint(sc.chair.width_m, sc.wall_clearance_m)
    elif sc.margins == "paper":
        paper = ControlParams.paper_defaults()
        params.margin_l, params.margin_r = paper.margin_l, paper.margin_r
    else:
        raise ValueError(f"margins {sc.margins!r} must be 'footprint' or 'paper'")
    for k, v in sc.control_overrides.items():
        setattr(params, k, v)
    params.validate()
    return params


class RunLog:
    """Per-frame columns (numpy arrays after ``finish``) plus the run's outcome."""

    COLUMNS = ("t", "x", "y", "yaw", "u_chair", "omega_chair", "stick_x", "stick_y", "hand_x", "hand_y",
               "u_op", "omega_op", "u", "omega", "f_x", "f_y", "h_xf", "h_thetam", "u_c", "omega_c",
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
        self.perceived = True  # False: a manual batch run that rendered no frames and ran no perception
        self.chair_records: list[dict] = []  # ChairLoop's frame-log row of every frame (frame_log.COLUMNS)

    def add(self, **kw) -> None:
        unknown = set(kw) - set(self.COLUMNS)
        if unknown:  # a misspelt column would otherwise be a silent column of nan
            raise KeyError(f"RunLog.add: unknown column(s) {sorted(unknown)}")
        for k in self.COLUMNS:
            self.rows[k].append(kw.get(k, math.nan))

    def finish(self) -> "RunLog":
        self.cols = {k: np.asarray(v, float) for k, v in self.rows.items()}
        self.trajectory = np.asarray(self.trajectory, float).reshape(-1, 4)
        return self

    def __getitem__(self, k):
        return self.cols[k]


class SimClock:
    """The simulated time, in [s]: the loop's clock in the simulator (time.monotonic on the chair)."""

    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


class _OracleResult:
    """Ground-truth features in the shape of a perception result (the oracle perception)."""

    def __init__(self, gt) -> None:
        self.features = SimpleNamespace(
            x_f=gt.x_f, y_f=gt.y_f, theta_m=gt.theta_m, rho_m=gt.rho_m, confidence=1.0,
            valid=bool(gt.valid_vp), valid_vp=bool(gt.valid_vp), valid_left=bool(gt.valid_vp),
            valid_right=bool(gt.valid_vp))
        self.status = "ok" if gt.valid_vp else "no_vanishing_point"
        self.timings_ms = {}


def _observation(world, chair: Chair, t: float) -> Observation:
    ax = world.axis_at(chair.x, chair.y)
    dx, dy = chair.x - ax.x, chair.y - ax.y
    lateral = -dx * math.sin(ax.heading) + dy * math.cos(ax.heading)
    heading = math.remainder(chair.yaw - ax.heading, 2 * math.pi)
    return Observation(t=t, lateral_m=lateral, heading_rad=heading)


@dataclass
class SimRig:
    """What a closed-loop run is made of, in-process or over ROS: the world, the simulated camera source and
    stick device on the simulated clock, the chair, the user, the log, and the frame and physics steps."""
    world: object
    cam: object
    params: object
    user: object
    stick: HapticJoystick
    chair: Chair
    log: RunLog
    clock: SimClock
    camera: SimCameraSource
    device: SimulatedJoystickDevice
    goal_x: float               # the goal line, in [m] along the first leg
    dt_frame: float             # camera frame period, in [s]
    n_sub: int                  # physics steps per frame
    dt: float                   # physics step, in [s]
    n_frames: int               # frames until max_time_s

    def clearance(self) -> float:
        """The footprint's distance to the nearest wall, in [m] (<= 0: contact)."""
        return float(np.min(self.world.wall_distances(self.chair.footprint())))


def make_rig(sc: Scenario, mode: str, world=None, render: bool = True) -> SimRig:
    world = world or make_world(sc)
    cam = make_camera(sc)
    params = make_control_params(sc)
    controller = AssistanceController(params)
    chair = Chair(sc.chair, x=0.0, y=sc.start_y_m, yaw=sc.start_yaw_rad)
    stick = HapticJoystick(sc.joystick)
    log = RunLog(mode, sc)
    log.theta_interval = controller.theta_interval
    log.xf_interval = controller.xf_interval
    log.theta_star = controller.theta_star
    clock = SimClock()
    dt_frame = 1.0 / sc.fps
    n_sub = max(1, int(round(sc.physics_hz / sc.fps)))
    return SimRig(world=world, cam=cam, params=params,
                  user=make_user(sc.user, sc.seed, omega_max=sc.joystick.omega_max), stick=stick, chair=chair,
                  log=log, clock=clock, camera=SimCameraSource(world, cam, sc, chair, clock, render=render),
                  device=SimulatedJoystickDevice(stick, clock=clock),
                  goal_x=world.first_leg().end - sc.goal_margin_m, dt_frame=dt_frame, n_sub=n_sub,
                  dt=dt_frame / n_sub, n_frames=int(math.ceil(sc.max_time_s * sc.fps)))


def advance_physics(rig: SimRig, t: float, force, fault: Optional[Fault] = None, disarmed: bool = False) -> bool:
    """The physics between two frames, at ``rig.n_sub`` steps of ``rig.dt``: the user's hand (a user whose chair the
    safety layer stopped lets the stick return to neutral, which is what the start-up interlock asks of a real
    user; ``fault.on_hand`` decides while a fault is injected), the stick under ``force``, the chair, and the
    footprint against the walls. Returns True when the run ends (collision or goal), with ``rig.log`` updated."""
    world, chair, stick, user, log, dt = rig.world, rig.chair, rig.stick, rig.user, rig.log, rig.dt
    for j in range(rig.n_sub):
        ts = t + j * dt
        hand = user.hand(_observation(world, chair, ts))
        if fault is not None:
            hand = fault.on_hand(ts, hand, not disarmed)
        elif disarmed:
            hand = np.zeros(2)
        if j == 0:
            log.rows["hand_x"][-1], log.rows["hand_y"][-1] = float(hand[0]), float(hand[1])
        stick.update(hand, force, dt)
        chair.step(ts, dt)
        log.trajectory.append((ts + dt, chair.x, chair.y, chair.yaw))
        c = rig.clearance()
        log.min_clearance = min(log.min_clearance, c)
        if c <= 0.0:
            log.collision = True
            log.collision_point = (chair.x, chair.y)
            log.end_reason = f"collision at t = {ts + dt:.2f} s"
            chair.stop()
            return True
        if chair.x >= rig.goal_x:
            log.time_to_end = ts + dt
            log.end_reason = f"goal reached at t = {ts + dt:.2f} s"
            return True
    return False


def run(sc: Scenario, mode: str, frame_callback: Optional[Callable] = None, progress: Optional[Callable] = None,
        world=None) -> RunLog:
    """One run of `mode` in scenario `sc`. ``frame_callback(log, k, image, result, pipeline, chair)`` sees every
    frame (for the video; `result` is the PipelineResult, or the ground-truth dict with the oracle);
    ``progress(t)`` is called once per frame with the sim time [s]."""
    if mode not in MODES:
        raise ValueError(f"mode {mode!r} must be one of {', '.join(MODES)}")
    if sc.perception not in ("pipeline", "oracle"):
        raise ValueError(f"perception {sc.perception!r} must be 'pipeline' or 'oracle'")
    # Manual mode: the stick drives the chair and nothing reads the features, so a batch run (no video) renders
    # no frames and runs no perception for it: the same trajectory, a third less work (its x_f/θ_m columns are
    # NaN, its perception errors "-"). With a frame callback (the demo's video) it perceives as the others do.
    perceives = not (mode == "manual" and frame_callback is None)
    use_pipeline = sc.perception == "pipeline" and perceives
    do_render = use_pipeline or (sc.render if sc.render is not None else frame_callback is not None)
    rig = make_rig(sc, mode, world, render=do_render)
    rig.log.perceived = perceives
    params, stick, chair, log = rig.params, rig.stick, rig.chair, rig.log
    clock, camera, device, dt_frame = rig.clock, rig.camera, rig.device, rig.dt_frame
    pipeline = Pipeline(rig.cam, params, make_perception_params(sc.tracking, sc.boundary_hold)) if use_pipeline else None
    gt_now: list = [None]  # the current pose's ground truth (CorridorFeatures), for the oracle perception
    perceive = pipeline.perceive if use_pipeline else (lambda image, t: _OracleResult(gt_now[0]))
    if perceives and sc.perception_error != "none":
        # seeded by the draw: the same errors, frame by frame, in both assisted modes
        perceive = RealErrorPerception(perceive, load_error_model(sc.perception_error), seed=sc.seed * 7 + 3,
                                       fps=sc.fps)
    supervisor = make_supervisor(params, fps=sc.fps)
    loop = ChairLoop(perceive, supervisor, clock=clock)
    force = np.zeros(2)
    t = 0.0
    clearance_now = rig.clearance

    fault = sc.fault
    seen_armed = False
    log.min_clearance = clearance_now()
    for k in range(rig.n_frames):
        t = k * dt_frame
        clock.t = t
        gt = camera.ground_truth()
        gt_now[0] = gt
        frame = camera.read()
        ms_render = camera.last_render_ms
        if fault is not None:
            frame = fault.on_frame(frame)
        t0 = time.perf_counter()
        image = frame.image if frame is not None else None
        if frame is not None and not (fault is not None and fault.stalls_perception(t)):
            loop.on_frame(frame.image, frame.stamp, frame.received)
        cmd = device.latest()
        if fault is not None:
            cmd = fault.on_reading(cmd)
        loop.on_user(cmd)
        if sc.odometry:
            loop.on_odom(chair.u, chair.omega, received=t)
        out = loop.tick(t)
        ms_perception = (time.perf_counter() - t0) * 1e3
        reading = out.reading
        result = reading.result if reading is not None else None
        feats = getattr(result, "features", None)
        rec = out.record
        log.chair_records.append(rec)
        u_op, omega_op = float(cmd.u_op), float(cmd.omega_op)
        if mode == "manual":
            # No assistance: the stick drives the chair (the chair's own controller, not ours).
            u_cmd = u_op if math.isfinite(u_op) else 0.0
            omega_cmd = omega_op if math.isfinite(omega_op) else 0.0
            force = np.zeros(2)
            applied_uc = np.zeros(2)
        else:
            u_cmd, omega_cmd = out.u, out.omega
            force = np.array([out.f_x, out.f_y]) if mode == "assist_haptic" else np.zeros(2)
            applied_uc = np.array([rec["u_c"], rec["omega_c"]])
            applied_uc = np.where(np.isfinite(applied_uc), applied_uc, 0.0)
        device.apply_force(*force)
        chair.command(u_cmd, omega_cmd, t)
        clearance = clearance_now()
        valid = bool(getattr(feats, "valid", False)) if feats is not None and perceives else False
        frame_age = t - reading.received if reading is not None else math.inf
        log.add(t=t, x=chair.x, y=chair.y, yaw=chair.yaw, u_chair=chair.u, omega_chair=chair.omega,
                stick_x=stick.position[0], stick_y=stick.position[1], u_op=u_op, omega_op=omega_op, u=u_cmd,
                omega=omega_cmd, f_x=force[0], f_y=force[1], h_xf=rec["h_xf"], h_thetam=rec["h_thetam"],
                u_c=applied_uc[0], omega_c=applied_uc[1], x_f=rec["x_f"] if perceives else math.nan,
                theta_m=rec["theta_m"] if perceives else math.nan, valid=float(valid),
                confidence=rec["confidence"], x_f_gt=gt.x_f,
                theta_m_gt=gt.theta_m, clearance=clearance, ms_render=ms_render, ms_perception=ms_perception,
                hand_x=math.nan, hand_y=math.nan, must_stop=float(out.must_stop and mode != "manual"),
                fault_active=float(fault is not None and fault.active(t)), frame_age=frame_age)
        log.status.append(rec["status"] if out.new_frame or reading is None else "no_new_frame")
        log.safety_state.append(out.state if mode != "manual" else "")
        if frame_callback is not None:
            frame_callback(log, k, image, result if use_pipeline else gt, pipeline, chair)
        if progress is not None:
            progress(t)

        # Physics between frames.
        armed = supervisor.armed or mode == "manual"
        seen_armed = seen_armed or armed
        if advance_physics(rig, t, force, fault, disarmed=seen_armed and not armed):
            break
    else:
        log.end_reason = f"time limit {sc.max_time_s:.0f} s"
    log.final_pose = (chair.x, chair.y, chair.yaw)
    log.final_corners = chair.corners()
    return log.finish()

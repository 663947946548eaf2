"""One regrasp of the controller on the 1-D hybrid plant, with a model of the camera: `run_regrasp`.

The loop is the graph's in miniature: every control period the controller gets the gripper's height
and velocity (exact, like joint encoders) and the newest object state; the camera samples the true y
at its own rate, adds Gaussian noise, delivers the sample `latency` later, and y_dot comes from
regrasp_perception.velocity.VelocityEstimator (second-order backward difference on the samples' own
stamps, optional mean filter), as in the tracker node. The plant's bar may differ from the
controller's model (mass, mu, nu) and the arm may realise a scaled acceleration (accel_gain).
"""

from __future__ import annotations

import dataclasses
import math
import random
from dataclasses import dataclass, field

from regrasp_common.goal import regrasp_succeeded
from regrasp_common.imperfections import (
    CameraFrames,
    CameraSpec,
    JawResponse,
    World,
    arm_response,
    bar_surface,
    camera_spec,
    draw_world,
    jaw_spec,
)
from regrasp_common.variants import ControllerOptions, controller_options
from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.energy import energy
from regrasp_control.core.messages import Measurement, Phase
from regrasp_control.core.state_machine import RegraspController
from regrasp_sim.hybrid_plant import HybridPlant, PlantParams

# `--inject frame_freeze`: how long the camera repeats its frame (regrasp_common.inject), s.
FRAME_FREEZE_S = 0.1
# Time the run goes on after the controller ended (done/abort), to see that the bar stays put, s.
POST_TERMINAL_TIME = 0.2
# A bar slower than this relative to the jaws counts as at rest at the end of a run (the paper's
# cLQR approaches y_d from above with the friction exactly balanced and may creep without sticking),
# m/s.
MODEL_REST_SPEED = 1e-4
PLANT_OVERRIDE_KEYS = ("mass", "mu", "nu", "accel_gain", "toss_scale")


@dataclass(frozen=True)
class SensorModel:
    """The camera of the 1-D model: rate (Hz), latency (s), Gaussian noise on y (m), mean filter
    window of the y_dot estimate, and the imperfections of regrasp_common.imperfections.CameraSpec
    (jitter, exposure, drop_rate, false_rate, false_spread, tracker_time; 0: off)."""

    rate: float = 1000.0
    latency: float = 0.0
    noise: float = 0.0
    window: int = 1
    jitter: float = 0.0
    exposure: float = 0.0
    drop_rate: float = 0.0
    false_rate: float = 0.0
    false_spread: float = 0.0
    tracker_time: float = 0.0

    def __post_init__(self):
        if not (isinstance(self.window, int) and self.window >= 1):
            raise ValueError(f"sensor window = {self.window!r} must be an integer >= 1")
        self.camera()  # refuses bad figures, naming them

    def camera(self) -> CameraSpec:
        return CameraSpec(
            rate=self.rate,
            latency=self.latency,
            noise=self.noise,
            jitter=self.jitter,
            exposure=self.exposure,
            drop_rate=self.drop_rate,
            false_rate=self.false_rate,
            false_spread=self.false_spread,
            tracker_time=self.tracker_time,
        )

    @classmethod
    def from_config(
        cls,
        cfg,
        rate: float | None = None,
        latency: float | None = None,
        noise: float | None = None,
        window: int | None = None,
    ) -> "SensorModel":
        """The config's camera (camera.rate and camera.latency, the plant's noise on y; or the
        given rate, latency, noise) under realism's switches."""
        p, cam = cfg.plant, cfg.camera
        spec = camera_spec(
            getattr(cfg, "realism", None),
            cam.rate if rate is None else rate,
            cam.latency if latency is None else latency,
            p.camera_noise if noise is None else noise,
        )
        return cls(
            rate=spec.rate,
            latency=spec.latency,
            noise=spec.noise,
            window=p.velocity_window if window is None else window,
            jitter=spec.jitter,
            exposure=spec.exposure,
            drop_rate=spec.drop_rate,
            false_rate=spec.false_rate,
            false_spread=spec.false_spread,
            tracker_time=spec.tracker_time,
        )


@dataclass
class RunResult:
    """Time series at the control rate and the outcome of one run."""

    controller: str
    y0: float
    y_goal: float
    t: list[float] = field(default_factory=list)
    y: list[float] = field(default_factory=list)
    y_dot: list[float] = field(default_factory=list)
    y_w: list[float] = field(default_factory=list)
    y_w_dot: list[float] = field(default_factory=list)
    y_meas: list[float] = field(default_factory=list)
    y_dot_meas: list[float] = field(default_factory=list)
    a: list[float] = field(default_factory=list)
    f_n: list[float] = field(default_factory=list)
    f: list[float] = field(default_factory=list)
    energy: list[float] = field(default_factory=list)
    goal_energy: list[float] = field(default_factory=list)
    phase: list[int] = field(default_factory=list)
    clipped: list[bool] = field(default_factory=list)
    # outcome
    y_final: float = math.nan
    error: float = math.nan
    success: bool = False
    dropped: bool = False
    at_rest: bool = False
    regrasp_time: float = math.nan
    time_limit: float = math.nan  # the lower bound for this distance and direction, s
    outcome_phase: str = ""
    reason: str = ""
    phases: list[dict] = field(default_factory=list)
    transitions: list[dict] = field(default_factory=list)
    # transitions the controller's table refused (core/transitions.py): a bug, each an ABORT
    undeclared: list[dict] = field(default_factory=list)
    min_normal_force: float = math.inf
    friction_max_positive_work: float = 0.0
    friction_work: float = 0.0
    max_gripper_rise: float = 0.0
    world: World = field(default_factory=World)  # what the run drew (arm gain, bar tilt, ...)
    # recovery and estimation (the controller's view; the truth beside it, for judging only)
    tosses: list[dict] = field(default_factory=list)
    toss_efficiency: float = 1.0
    estimate: dict = field(default_factory=dict)
    max_gripper_speed: float = 0.0

    def phase_time(self, name: str, edge: str = "start") -> float:
        """Start (or end) time of the first phase of that name, NaN if it never happened."""
        for ph in self.phases:
            if ph["phase"] == name:
                return ph[edge]
        return math.nan

    def summary(self) -> dict:
        return {
            "controller": self.controller,
            "y0": self.y0,
            "y_goal": self.y_goal,
            "y_final": self.y_final,
            "error_m": self.error,
            "success": self.success,
            "dropped": self.dropped,
            "at_rest": self.at_rest,
            "regrasp_time_s": self.regrasp_time,
            "time_limit_s": self.time_limit,
            "time_ratio": self.regrasp_time / self.time_limit
            if self.time_limit > 0.0
            else math.nan,
            "outcome": self.outcome_phase,
            "reason": self.reason,
            "phases": self.phases,
            "transitions": self.transitions,
            "min_normal_force_n": self.min_normal_force,
            "friction_max_positive_work_j": self.friction_max_positive_work,
            "max_gripper_rise_m": self.max_gripper_rise,
            "world": self.world.as_row(),
            "max_gripper_speed_m_s": self.max_gripper_speed,
            "tosses": self.tosses,
            "toss_count": len(self.tosses),
            "toss_efficiency": self.toss_efficiency,
            "estimate": self.estimate,
        }


def plant_params(cfg, overrides: dict | None = None) -> PlantParams:
    o = dict(overrides or {})
    bad = [k for k in o if k not in PLANT_OVERRIDE_KEYS]
    if bad:
        raise ValueError(
            f"unknown plant override {bad[0]!r}; known: {', '.join(PLANT_OVERRIDE_KEYS)}"
        )
    return PlantParams(
        mass=o.get("mass", cfg.bar.mass),
        length=cfg.bar.length,
        mu=o.get("mu", cfg.friction.mu),
        nu=o.get("nu", cfg.friction.nu),
        epsilon=cfg.friction.epsilon,
        max_accel=cfg.gripper.max_accel,
        accel_gain=o.get("accel_gain", 1.0),
        release_scale=o.get("toss_scale", 1.0),
    )


def run_regrasp(
    cfg,
    y0: float | None = None,
    yd: float | None = None,
    controller: str | ControllerOptions = "regrasp",
    plant_overrides: dict | None = None,
    sensor: SensorModel | None = None,
    seed: int = 0,
    record: bool = True,
    duration: float | None = None,
    frame_freeze: str = "",
) -> RunResult:
    """Run one regrasp from y0 to yd (defaults: the config's task) and return its series and
    outcome. `frame_freeze`: a phase name (lower case); from its start the camera sees the bar
    where it was then for FRAME_FREEZE_S (`--inject frame_freeze`; frame_drop is the sensor's
    drop_rate, toss_scale a plant override)."""
    y0 = cfg.task.y0 if y0 is None else float(y0)
    yd = cfg.task.yd if yd is None else float(yd)
    L = cfg.bar.length
    for name, v in (("y0", y0), ("yd", yd)):
        if not (math.isfinite(v) and 0.0 <= v <= L):
            raise ValueError(f"{name} = {v!r} m is outside the bar [0, {L}] m")
    options = controller_options(controller) if isinstance(controller, str) else controller
    params = ControllerParams.from_config(cfg)
    ctl = RegraspController(params, options)
    realism = getattr(cfg, "realism", None)
    # The run's own draws of the world (arm gain, tilt, friction phase): a stream apart from the
    # camera's, so switching one imperfection does not reshuffle the others.
    world = draw_world(realism, random.Random(f"world-{seed}"))
    arm = arm_response(realism, world, cfg.gripper.max_accel)
    pp = plant_params(cfg, plant_overrides)
    if arm is not None:  # the arm model realises the acceleration; the plant takes it as it is
        pp = dataclasses.replace(pp, accel_gain=1.0, max_accel=1e9)
    plant = HybridPlant(pp, y0=y0, surface=bar_surface(realism, world))
    jaws_spec = jaw_spec(realism, world)
    jaws = None if jaws_spec.ideal else JawResponse(jaws_spec)
    sensor = sensor or SensorModel.from_config(cfg)
    from regrasp_perception.velocity import VelocityEstimator

    estimator = VelocityEstimator(window=sensor.window)
    rng = random.Random(seed)

    period = params.control_period
    dt = cfg.plant.dt
    n_sub = max(1, int(round(period / dt)))
    dt = period / n_sub
    t_end = cfg.plant.duration if duration is None else duration
    n_steps = int(round(t_end / period))
    cam_period = 1.0 / sensor.rate
    noise = sensor.noise

    def sample(y):
        return y + rng.gauss(0.0, noise) if noise > 0.0 else y

    # The camera ran before the start: the estimator is warm when the regrasp begins.
    est = None
    for k in range(estimator.min_samples + sensor.window, 0, -1):
        est = estimator.update(-k * cam_period, sample(y0))
    if est is None:
        raise ValueError("the object-state estimator needs at least one sample before the start")
    camera = CameraFrames(sensor.camera(), rng)
    obj = (est.y, est.y_dot, est.t, est.valid)

    res = RunResult(controller=options.name, y0=y0, y_goal=yd, world=world)
    res.time_limit = params.time_limit(y0, yd).seconds
    ctl.start(yd)
    s = plant.s
    m_true = plant.p.mass
    y_w0 = s.y_w
    t_terminal = math.nan
    settled_since = math.nan  # the bar near the goal and at rest (true state) since then
    tol = params.goal_tolerance
    eps = cfg.friction.epsilon
    rec = record
    freeze_from, freeze_y = math.nan, math.nan
    for i in range(n_steps + 1):
        t = i * period
        if frame_freeze and math.isnan(freeze_from) and ctl.phase.name.lower() == frame_freeze:
            freeze_from, freeze_y = t, s.y
        frozen = t < freeze_from + FRAME_FREEZE_S - 1e-9  # False while freeze_from is nan
        # the camera sees the bar now; frames whose time has come reach the tracker's estimator
        camera.observe(t, freeze_y if frozen else s.y)
        for stamp, ym in camera.delivered(t):
            e = estimator.update(stamp, ym)
            obj = (e.y, e.y_dot, stamp, e.valid)
        m = Measurement(
            t=t,
            gripper_height=s.y_w,
            gripper_velocity=s.v_w,
            y=obj[0],
            y_dot=obj[1],
            object_stamp=obj[2],
            object_valid=obj[3],
        )
        cmd = ctl.step(m)
        if cmd.normal_force < res.min_normal_force:
            res.min_normal_force = cmd.normal_force
        if rec:
            res.t.append(t)
            res.y.append(s.y)
            res.y_dot.append(s.y_dot)
            res.y_w.append(s.y_w)
            res.y_w_dot.append(s.v_w)
            res.y_meas.append(obj[0])
            res.y_dot_meas.append(obj[1])
            res.energy.append(energy(m_true, s.y, s.v_w + s.y_dot))
            res.goal_energy.append(cmd.goal_energy)
            res.phase.append(int(cmd.phase))
            res.clipped.append(cmd.clipped)
            res.f_n.append(cmd.normal_force)
        if s.y_w - y_w0 > res.max_gripper_rise:
            res.max_gripper_rise = s.y_w - y_w0
        accel = cmd.accel if arm is None else arm.step(t, cmd.accel, s.v_w, period)
        if jaws is None:
            f_n = cmd.normal_force
        else:
            if i == 0:  # the jaws held the bar with this force before the start
                jaws = JawResponse(jaws_spec, f0=cmd.normal_force)
            f_n = jaws.step(t, cmd.normal_force, period)
        if abs(s.v_w) > res.max_gripper_speed:
            res.max_gripper_speed = abs(s.v_w)
        for _ in range(n_sub):
            plant.step(accel, f_n, dt)
        if rec:
            res.a.append(plant.last_accel)
            res.f.append(plant.last_friction)
        if abs(s.y - yd) <= tol and abs(s.y_dot) <= eps:
            if math.isnan(settled_since):
                settled_since = s.t
        else:
            settled_since = math.nan
        if s.dropped:
            break
        if ctl.outcome is not None:
            if math.isnan(t_terminal):
                t_terminal = t
            elif t - t_terminal >= POST_TERMINAL_TIME:
                break

    # outcome
    res.y_final = s.y
    res.error = s.y - yd
    res.dropped = s.dropped
    res.at_rest = (s.stuck or abs(s.y_dot) <= MODEL_REST_SPEED) and not s.dropped
    res.friction_work = plant.friction_work
    res.friction_max_positive_work = plant.max_positive_work
    out = ctl.outcome
    res.outcome_phase = out.phase.name if out is not None else ctl.phase.name
    res.reason = out.reason if out is not None else ctl.reason
    if s.dropped:
        res.reason = (
            f"bar left the jaws at t = {s.t:.3f} s (y = {s.y:.4f} m); controller: {res.reason}"
        )
    res.success = regrasp_succeeded(
        res.error,
        params.goal_tolerance,
        dropped=s.dropped,
        at_rest=res.at_rest,
        controller_success=None if out is None else out.success,
    )
    if out is not None and out.success:
        res.regrasp_time = out.t
    elif res.success and out is None:  # no controller verdict: the physical judgement alone
        res.regrasp_time = settled_since
    res.tosses = ctl.tosses
    res.toss_efficiency = ctl.toss_efficiency
    res.estimate = estimate_report(ctl, plant)
    t_last = s.t
    trs = ctl.transitions
    res.transitions = [
        {"t": tr.t, "from": tr.source.name, "to": tr.target.name, "reason": tr.reason} for tr in trs
    ]
    res.undeclared = [
        {"t": tr.t, "from": tr.source.name, "to": tr.target.name, "reason": tr.reason}
        for tr in ctl.undeclared
    ]
    phases = [("IDLE", 0.0)] + [(tr.target.name, tr.t) for tr in trs]
    res.phases = [
        {"phase": name, "start": t0, "end": (phases[k + 1][1] if k + 1 < len(phases) else t_last)}
        for k, (name, t0) in enumerate(phases)
    ]
    return res


def estimate_report(ctl: RegraspController, plant: HybridPlant) -> dict:
    """The controller's nu/m and mu/m estimates with their errors against the plant's truth (the
    truth is for this report only: the controller never sees it). The truth holds the friction
    profile along the bar: nu/m is the nu the bar slid under (HybridPlant.slid_nu) over its mass,
    mu/m the mu where it came to rest (where the slip onsets that estimate it are measured)."""
    out = {}
    mass = plant.p.mass
    true_nu_m, true_mu_m = plant.slid_nu / mass, plant.mu_at(plant.s.y) / mass
    for key, est, true in (
        ("nu_over_m", ctl.nu_over_m, true_nu_m),
        ("nu_over_m_first_slide", ctl.first_slide_nu_over_m, true_nu_m),
        ("mu_over_m", ctl.mu_over_m, true_mu_m),
    ):
        known = est.known
        out[key] = {
            "value": est.value if known else None,
            "sigma": est.sigma if known else None,
            "samples": est.samples,
            "truth": true,
            "nominal": (ctl.p.mu if key == "mu_over_m" else ctl.p.nu) / ctl.p.mass,
            "relative_error": (est.value - true) / true if known else None,
        }
    return out


__all__ = [
    "estimate_report",
    "SensorModel",
    "RunResult",
    "run_regrasp",
    "plant_params",
    "Phase",
    "PLANT_OVERRIDE_KEYS",
]

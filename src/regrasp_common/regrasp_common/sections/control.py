"""Sections of the controller (energy toss, catch, clipped LQR, supervision) and the 1-D plant.

Keys the paper gives are named after its symbols (delta, gamma, Q, R, f_min, lambda); keys the paper
leaves open (impulse duration, release tolerance, braking limit, safety factors, settle rules) are
documented in docs/control.md with the values the reference files use and why.
"""

from __future__ import annotations

from dataclasses import dataclass

from regrasp_common.errors import ConfigError
from regrasp_common.physics import G
from regrasp_common.spec import spec
from regrasp_common.variants import VARIANTS

CONTROLLER_MODES = ("paper", "fast")


@dataclass(frozen=True)
class Energy:
    offset: float = spec(
        "Catch offset lambda below the goal: y'_d = y_d + lambda", unit="m", lo=0.0, hi=1.0
    )
    delta: float = spec(
        "Impulse acceleration delta of eq. (18); must exceed g",
        unit="m/s^2",
        lo=0.0,
        lo_open=True,
        hi=500.0,
    )
    gamma: float = spec(
        "Energy controller gain Gamma of eq. (14)", unit="1/(J s)", lo=0.0, lo_open=True, hi=1e5
    )
    impulse_duration: float = spec(
        "Time the impulse delta of eq. (18) is applied before the energy law (14) starts",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=1.0,
        default=0.001,
    )
    release_tolerance: float = spec(
        "Release when the energy gap E'_d - E is below this fraction of the initial gap "
        "E'_d - E_o (the law (14) converges only asymptotically)",
        lo=0.0,
        lo_open=True,
        hi=0.5,
        default=1e-4,
    )
    stall_band: float = spec(
        "Release also when the gripper's rise stalls (the arm cannot speed it up any more, "
        "e.g. its joint limits bind near the end of its reach) with the energy gap below "
        "this fraction of the initial gap; the catch offset lambda takes the shortfall",
        lo=0.0,
        hi=0.5,
        default=0.02,
    )
    max_duration: float = spec(
        "Longest impulse + energy pumping before the toss is aborted",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=30.0,
        default=3.0,
    )
    min_pump_rate: float = spec(
        "regrasp variant: the law (14)'s initial rate Gamma (E'_d - E_o) is raised to at least "
        "this (a small toss, goal just above the start, would otherwise pump for seconds)",
        unit="1/s",
        lo=0.0,
        hi=1e4,
        default=15.0,
    )

    def check(self, cfg) -> None:
        if self.delta <= G:
            raise ConfigError(
                f"energy.delta = {self.delta} m/s^2 must exceed g = "
                f"{G} m/s^2 (eq. (18): the impulse "
                "must overcome gravity)"
            )


@dataclass(frozen=True)
class Catch:
    normal_force: float = spec(
        "Normal force of the catch clamp", unit="N", lo=0.0, lo_open=True, hi=500.0
    )
    clamp_duration: float = spec(
        "Time the catch clamp is held before the cLQR slide starts", unit="s", lo=0.0, hi=5.0
    )
    arm_velocity: float = spec(
        "Relative speed y_dot the bar must exceed after the release before a catch is armed "
        "(right after the release y_dot is still ~0)",
        unit="m/s",
        lo=0.0,
        lo_open=True,
        hi=10.0,
        default=0.05,
    )
    max_flight_time: float = spec(
        "Longest free flight before the jaws clamp anyway",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=5.0,
        default=0.6,
    )

    def check(self, cfg) -> None:
        g = cfg.gripper
        if g is not None and self.normal_force > g.max_normal_force:
            raise ConfigError(
                f"catch.normal_force = {self.normal_force} N exceeds gripper.max_normal_force = "
                f"{g.max_normal_force} N"
            )
        need = cfg.bar.mass * G / cfg.friction.mu
        if self.normal_force < need:
            raise ConfigError(
                f"catch.normal_force = {self.normal_force} N cannot "
                "hold the bar: it needs at least "
                f"m g / mu = {need:.3f} N"
            )


@dataclass(frozen=True)
class Clqr:
    q: list[float] = spec(
        "LQR state weights Q = diag(q) of eq. (22), on (y - y_d, y_dot)", lo=0.0, length=2
    )
    r: float = spec("LQR input weight R of eq. (22)", lo=0.0, lo_open=True)
    f_min: float = spec(
        "Minimal friction force f_min of the clipped law (28), also used in free flight",
        unit="N",
        lo=0.0,
        hi=100.0,
    )
    integral_gain: float = spec(
        "regrasp variant: integral action on y - y_d while the bar sticks above the goal in "
        "the slide (removes the rest offset (g/k1) dm of a mass or friction error; 0: off)",
        unit="N/(m s)",
        lo=0.0,
        hi=1e5,
        default=100.0,
    )

    def check(self, cfg) -> None:
        if self.q[0] <= 0.0:
            raise ConfigError(
                f"clqr.q[0] = {self.q[0]} must be > 0: a zero position weight gives a zero gain k1"
            )
        if cfg.bar.mass * G <= self.f_min:
            raise ConfigError(
                f"clqr.f_min = {self.f_min} N is not below the bar's weight m g = "
                f"{cfg.bar.mass * G:.3f} N: the bar could not slide"
            )


@dataclass(frozen=True)
class Gripper:
    max_normal_force: float = spec(
        "Largest normal force the jaws can apply", unit="N", lo=0.0, lo_open=True, hi=1000.0
    )
    max_accel: float = spec(
        "Largest vertical acceleration of the gripper the arm can give",
        unit="m/s^2",
        lo=0.0,
        lo_open=True,
        hi=1000.0,
    )
    brake_accel: float = spec(
        "Braking limit: deceleration of the gripper after the release and in a safe hold",
        unit="m/s^2",
        lo=0.0,
        lo_open=True,
        hi=1000.0,
        default=100.0,
    )
    hold_safety_factor: float = spec(
        "Safety factor on the no-slip normal force (9) while the bar is held",
        lo=1.0,
        hi=20.0,
        default=2.0,
    )
    jaw_delay: float = spec(
        "Nominal time from a force command to that force at the pads (bus, current loop): the "
        "state filter lets a released bar go this much after the jaws were told to open, the "
        "fast mode's catch and brake lead by it",
        unit="s",
        lo=0.0,
        hi=0.2,
        default=0.0,
    )
    arm_delay: float = spec(
        "Nominal time the arm takes to realise a commanded acceleration (command cycle, bus, "
        "drives): the gripper's brake settles no faster, and the safe hold's clamp covers what "
        "was commanded that long ago (a toss's own fit of the delay may raise it)",
        unit="s",
        lo=0.0,
        hi=0.5,
        default=0.0,
    )
    max_speed: float = spec(
        "Largest vertical speed of the gripper the arm can give (nominal): the toss plan "
        "keeps every release below recovery.speed_margin of it and splits longer rises "
        "into several tosses",
        unit="m/s",
        lo=0.0,
        lo_open=True,
        hi=100.0,
        default=100.0,
    )
    max_jerk: float = spec(
        "Largest rate of change of the gripper's vertical acceleration the arm accepts "
        "(nominal): the fast mode's commands ramp no faster; 0: none",
        unit="m/s^3",
        lo=0.0,
        hi=1.0e6,
        default=0.0,
    )

    def check(self, cfg) -> None:
        if self.brake_accel > self.max_accel:
            raise ConfigError(
                f"gripper.brake_accel = {self.brake_accel} m/s^2 exceeds gripper.max_accel = "
                f"{self.max_accel} m/s^2"
            )
        e = cfg.energy
        if e is not None and e.delta > self.max_accel:
            raise ConfigError(
                f"energy.delta = {e.delta} m/s^2 exceeds gripper.max_accel = {self.max_accel} m/s^2"
            )
        need = self.hold_safety_factor * cfg.bar.mass * G / cfg.friction.mu
        if need > self.max_normal_force:
            raise ConfigError(
                f"gripper.max_normal_force = {self.max_normal_force} N is below the holding force "
                f"{need:.3f} N (hold_safety_factor m g / mu)"
            )


@dataclass(frozen=True)
class Loop:
    control_rate: float = spec(
        "Rate of the supervisor's control loop", unit="Hz", lo=1.0, hi=10000.0
    )
    object_state_noise: float = spec(
        "regrasp variant: standard deviation of the camera's y "
        "the controller's state filter assumes",
        unit="m",
        lo=0.0,
        lo_open=True,
        hi=0.05,
        default=0.0005,
    )
    filter_accel_noise: float = spec(
        "regrasp variant: the state filter's white acceleration noise (motion its "
        "friction model does not explain)",
        unit="m/s^2/sqrt(Hz)",
        lo=0.0,
        lo_open=True,
        hi=1e3,
        default=0.1,
    )
    filter_bias_noise: float = spec(
        "regrasp variant: random walk of the state filter's acceleration bias (how fast "
        "the nominal model's error, e.g. of the mass, may change)",
        unit="m/s^3/sqrt(Hz)",
        lo=0.0,
        lo_open=True,
        hi=1e4,
        default=3.0,
    )


@dataclass(frozen=True)
class Supervision:
    tracking_timeout: float = spec(
        "Longest time without a valid object state before a safe hold; 0: derived from the "
        "camera (camera.latency + (1 + missed_frames) / camera.rate + one control period)",
        unit="s",
        lo=0.0,
        hi=10.0,
        default=0.0,
    )
    missed_frames: int = spec(
        "Camera frames in a row that may be late, lost or invalid before the derived "
        "tracking_timeout ends the regrasp in a safe hold",
        lo=0,
        hi=1000,
        default=5,
    )
    goal_tolerance: float = spec(
        "A regrasp succeeds when the bar rests within this distance of y_d",
        unit="m",
        lo=0.0,
        lo_open=True,
        hi=0.1,
        default=0.002,
    )
    hold_tolerance: float = spec(
        "The slide ends in the firm static hold as soon as the bar is at rest "
        "(rest_speed) this close to y_d",
        unit="m",
        lo=0.0,
        hi=0.1,
        default=0.0002,
    )
    rest_speed: float = spec(
        "The slide's terminal rules count the bar at rest while the measured |y_dot| is "
        "below this (epsilon for a clean camera; raise it above the noise of y_dot)",
        unit="m/s",
        lo=0.0,
        lo_open=True,
        hi=1.0,
        default=0.005,
    )
    settle_time: float = spec(
        "Otherwise the slide ends when the bar has been at rest this long (then: "
        "within goal_tolerance: hold; below the goal: abort)",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=5.0,
        default=0.3,
    )
    hold_time: float = spec(
        "Time of the firm static hold that confirms the result before done",
        unit="s",
        lo=0.0,
        hi=5.0,
        default=0.1,
    )
    slide_timeout: float = spec(
        "Longest cLQR slide before a safe hold",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=60.0,
        default=3.0,
    )
    end_margin: float = spec(
        "Safe hold when y comes this close to either end of the bar (0 or L)",
        unit="m",
        lo=0.0,
        hi=0.1,
        default=0.005,
    )

    def check(self, cfg) -> None:
        if getattr(cfg, "loop", None) is not None:
            check_tracking_limit(cfg.loop, _camera_of(cfg), self)


def _camera_of(cfg):
    """The config's camera section (its defaults where the file has none)."""
    camera = getattr(cfg, "camera", None)
    if camera is None:
        from regrasp_common.sections.sim import Camera

        camera = Camera()
    return camera


def expected_object_age(loop: Loop, camera) -> float:
    """Oldest the newest object state is at a control step when no frame is late or lost: the
    camera's latency, one camera period and one control period (s)."""
    return camera.latency + 1.0 / camera.rate + 1.0 / loop.control_rate


def tracking_limit(loop: Loop, camera, supervision: Supervision) -> float:
    """The staleness limit of the object state (s): supervision.tracking_timeout, or when it is 0
    the camera's latency plus (1 + missed_frames) periods plus one control period."""
    if supervision.tracking_timeout > 0.0:
        return supervision.tracking_timeout
    return camera.latency + (1 + supervision.missed_frames) / camera.rate + 1.0 / loop.control_rate


def check_tracking_limit(loop: Loop, camera, supervision: Supervision) -> None:
    """Refuse a staleness limit that the camera's schedule cannot meet, naming the values."""
    need = expected_object_age(loop, camera)
    limit = tracking_limit(loop, camera, supervision)
    if limit < need:
        raise ConfigError(
            f"supervision.tracking_timeout = {supervision.tracking_timeout} s cannot be met: the "
            f"newest object state is up to {need:.4f} s old even with no frame lost "
            f"(camera.latency = {camera.latency} s + "
            f"1/camera.rate = {1.0 / camera.rate:.4f} s + "
            f"1/loop.control_rate = {1.0 / loop.control_rate:.4f} s)"
        )


@dataclass(frozen=True)
class Plant:
    dt: float = spec("Integration step of the 1-D hybrid plant", unit="s", lo=1e-6, hi=0.01)
    duration: float = spec(
        "Longest simulated time of a run", unit="s", lo=0.0, lo_open=True, hi=120.0
    )
    camera_noise: float = spec(
        "Standard deviation of the Gaussian noise on the sampled y",
        unit="m",
        lo=0.0,
        hi=0.05,
        default=0.0,
    )
    velocity_window: int = spec(
        "Samples of the mean filter on the y_dot estimate (1: no filter)", lo=1, hi=100, default=1
    )

    def check(self, cfg) -> None:
        loop = cfg.loop
        if loop is not None:
            period = 1.0 / loop.control_rate
            n = period / self.dt
            if abs(n - round(n)) > 1e-6 or round(n) < 1:
                raise ConfigError(
                    f"plant.dt = {self.dt} s must divide the control period 1/loop.control_rate = "
                    f"{period} s into whole steps"
                )


@dataclass(frozen=True)
class Controller:
    variant: str = spec(
        "Controller variant: regrasp (the project's, with compensations), paper (as printed), "
        "paper_fixed (eq. (9) fixed, a catch for camera rates), paper_fixed_dlqr (paper_fixed with "
        "the discrete-time LQR), open_loop (fixed release velocity, no energy feedback)",
        default="regrasp",
        choices=VARIANTS,
    )
    mode: str = spec(
        "paper: the paper's phases (energy toss, catch held, cLQR slide); fast: the regrasp near "
        "the time limit (section fast, docs/control.md)",
        default="paper",
        choices=CONTROLLER_MODES,
    )
    open_loop_accel: float = spec(
        "Constant gripper acceleration of the open-loop toss",
        unit="m/s^2",
        lo=0.0,
        lo_open=True,
        hi=1000.0,
        default=20.0,
    )

    def check(self, cfg) -> None:
        if self.mode == "fast" and self.variant not in ("regrasp", "open_loop"):
            raise ConfigError(
                f"controller.mode = fast runs the regrasp or open_loop variant, not "
                f"controller.variant = {self.variant!r}"
            )
        g = cfg.gripper
        if g is not None and self.open_loop_accel > g.max_accel:
            raise ConfigError(
                f"controller.open_loop_accel = {self.open_loop_accel} m/s^2 exceeds "
                "gripper.max_accel "
                f"= {g.max_accel} m/s^2"
            )


@dataclass(frozen=True)
class Fast:
    """controller.mode: fast (regrasp_control/core/fast_plan.py; docs/control.md "Fast mode")."""

    accel_limit: float = spec(
        "Gripper acceleration the fast mode may use and the time limit is computed with; 0: "
        "gripper.brake_accel",
        unit="m/s^2",
        lo=0.0,
        hi=1000.0,
        default=0.0,
    )
    velocity_limit: float = spec(
        "The arm's gripper speed limit the time limit checks against; 0: none",
        unit="m/s",
        lo=0.0,
        hi=100.0,
        default=0.0,
    )
    arm_lag: float = spec(
        "Nominal delay plus lag of the arm's response to an acceleration command: the fast "
        "mode leads its switches by it (0: gripper.arm_delay)",
        unit="s",
        lo=0.0,
        hi=0.2,
        default=0.0,
    )
    flight_force: float = spec(
        "Normal force while the bar is free in the jaws; 0: clqr.f_min / nu",
        unit="N",
        lo=0.0,
        hi=100.0,
        default=0.0,
    )
    brake_force: float = spec(
        "Normal force of the catch and of the friction brake at the end of the fast slide; "
        "0: gripper.max_normal_force",
        unit="N",
        lo=0.0,
        hi=1000.0,
        default=0.0,
    )
    guidance_margin: float = spec(
        "Fraction of the relative deceleration authority (A + g) the toss plans to use; the "
        "rest corrects the arm's error",
        lo=0.05,
        hi=0.99,
        default=0.85,
    )
    mass_uncertainty: float = spec(
        "Relative bound on the bar's mass the fast mode plans for (lambda, the brake)",
        lo=0.0,
        hi=0.9,
        default=0.3,
    )
    friction_uncertainty: float = spec(
        "Relative bound on mu and nu the fast mode plans for (lambda, the brake)",
        lo=0.0,
        hi=0.9,
        default=0.2,
    )
    spread_sigmas: float = spec(
        "lambda = this many standard deviations of the catch point's predicted spread",
        lo=0.0,
        hi=10.0,
        default=3.0,
    )
    min_offset: float = spec("lambda is never below this", unit="m", lo=0.0, hi=0.1, default=0.001)
    accept_tolerance: float = spec(
        "A fast stop at most this far above y_d ends the regrasp; further up, the cLQR slide "
        "makes the final approach",
        unit="m",
        lo=0.0,
        hi=0.05,
        default=0.001,
    )
    brake_speed: float = spec(
        "The fast slide slows the bar with the arm to this relative speed before the friction "
        "brake (whose deceleration is known only within the mass and friction bounds)",
        unit="m/s",
        lo=0.0,
        lo_open=True,
        hi=10.0,
        default=0.4,
    )
    settle_frames: int = spec(
        "Camera frames a clamped bar is watched (its y from them, not from the model's stop) "
        "before the slide after a catch and before done",
        lo=0,
        hi=100,
        default=2,
    )
    hold_time: float = spec(
        "The firm hold that confirms a fast regrasp before done",
        unit="s",
        lo=0.0,
        hi=5.0,
        default=0.01,
    )
    confirm_sigmas: float = spec(
        "A clamped bar's result (done, below the goal, the final approach) is decided once the "
        "estimate of y is this many standard deviations clear of each bound (or after "
        "max_settle_frames); 0: on settle_frames alone",
        lo=0.0,
        hi=10.0,
        default=2.0,
    )
    max_settle_frames: int = spec(
        "Most camera frames a clamped bar is watched for that confidence", lo=0, hi=1000, default=20
    )

    def check(self, cfg) -> None:
        g = cfg.gripper
        if g is not None:
            a = self.accel_limit or g.brake_accel
            if a > g.max_accel:
                raise ConfigError(
                    f"fast.accel_limit = {a} m/s^2 exceeds gripper.max_accel = {g.max_accel} m/s^2"
                )
            if a <= G:
                raise ConfigError(
                    f"fast.accel_limit = {a} m/s^2 (0: gripper.brake_accel) must exceed g"
                )
            if self.brake_force > g.max_normal_force:
                raise ConfigError(
                    f"fast.brake_force = {self.brake_force} N exceeds gripper.max_normal_force "
                    f"= {g.max_normal_force} N"
                )

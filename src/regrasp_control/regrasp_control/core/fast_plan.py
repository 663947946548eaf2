"""Fast mode (`controller.mode: fast`): the plan of a regrasp near the time limit (ROS-free).

The time-optimal profiles of core/time_limit.py, made into feedback laws on the measured state:

Toss (y_d > y_o), to the catch point y_c = y_d + lambda:
  1. clamped, the gripper at +A until its MEASURED speed reaches the release speed u of the plan
     (the arm's gain error changes when, not at what speed, the bar is let go);
  2. jaws open (flight force), the gripper at -A: the bar rises relative to the jaws at A - g - phi;
  3. from the moment the bar's predicted stop at the planned deceleration reaches y_c, the gripper
     follows the deceleration d = y_dot^2 / (2 (y_c - y)) of the filtered relative state (guidance;
     the plan leaves 1 - guidance_margin of the authority for the arm's error);
  4. the catch when the predicted y_dot reaches zero within the jaws' closing time and one control
     period: the relative apex. The plan's release speed u is the one that brings the gripper to
     rest at that apex, so the catch holds the bar only as long as stopping its residual speed
     needs.
Slide (down by s, from rest: the downward regrasp, and the last lambda of a toss):
  jaws open, the gripper at +A until its measured speed is A t_a, then at -A; the jaws clamp at the
  friction limit when the predicted stop (the LOWER bound of nu F / m, so the bar stops at or above
  the goal) reaches y_d. A bar that stops above y_d by more than accept_tolerance gets the cLQR for
  the final approach.

Open-loop toss (`NominalToss`, the comparison for the energy feedback's worth): the same laws
1-3 on the relative state the nominal model predicts from the toss's own commands, never on a
measurement; the same catch (4, on the filtered state) and slide.

lambda per run (`catch_offset`): n sigma of the catch point's predicted spread from the bounds of
the mass and friction (the flight friction's deceleration), the camera's noise (the filtered y at
the catch) and its latency, and the jaws' closing time; never below min_offset.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from regrasp_control.core.friction import G
from regrasp_control.core.time_limit import slide_factor


@dataclass(frozen=True)
class FastSettings:
    """The fast mode's settings (config section `fast`, resolved against the other sections)."""

    accel_limit: float  # A, the gripper acceleration the fast mode may use, m/s^2
    velocity_limit: float  # the gripper's speed limit, m/s (inf: none)
    arm_lag: float  # nominal delay + lag of the arm's response to a command, s
    flight_force: float  # f_N while the bar is free, N
    brake_force: float  # f_N of the friction brake and the catch, N
    guidance_margin: float  # fraction of the relative deceleration authority the plan uses
    jaw_delay: float  # s from a force command to the force at the pads
    mass_uncertainty: float  # relative bound on the bar's mass the controller plans for
    friction_uncertainty: float  # relative bound on mu and nu
    spread_sigmas: float  # lambda = this many sigma of the catch point's spread
    min_offset: float  # lambda never below this, m
    accept_tolerance: float  # a fast stop this close to y_d (above it) ends the regrasp, m
    hold_time: float  # the firm hold that confirms the result, s
    brake_speed: float = 0.4  # relative speed the slide slows to with the arm before the brake, m/s
    settle_frames: int = 2  # camera frames a clamped bar is watched before the next decision
    confirm_sigmas: float = 2.0  # ... and until y is this many sigma clear of the bounds
    max_settle_frames: int = 20  # ... for at most this many frames
    jerk_limit: float = math.inf  # the arm's nominal jerk limit its commands keep to, m/s^3
    speed_cap: float = math.inf  # the gripper speed its commands keep to, m/s

    def ramp_time(self, da: float) -> float:
        """s the commanded acceleration takes to change by da at the jerk limit."""
        return abs(da) / self.jerk_limit

    def __post_init__(self) -> None:
        if not self.accel_limit > G:
            raise ValueError(
                f"fast.accel_limit = {self.accel_limit} m/s^2 must exceed g: the fast toss moves "
                "the jaws down the bar at A - g"
            )
        if not 0.0 < self.guidance_margin < 1.0:
            raise ValueError(f"fast.guidance_margin = {self.guidance_margin} must be in (0, 1)")


@dataclass(frozen=True)
class TossPlan:
    """The nominal fast toss from y_start to y_catch."""

    y_start: float
    y_catch: float
    offset: float  # lambda, m
    release_speed: float  # u: the gripper's measured speed at the release, m/s
    accel: float  # rise of the bar relative to the jaws while the gripper is at -A, m/s^2
    decel: float  # planned relative deceleration of the guidance, m/s^2
    peak_speed: float  # relative speed at the switch, m/s
    t_push: float  # clamped push at +A, s
    t_rise: float  # jaws open, gripper at -A, s
    t_brake: float  # guidance to the apex, s

    @property
    def duration(self) -> float:
        return self.t_push + self.t_rise + self.t_brake

    def switch_point(self) -> float:
        """y at which the nominal profile changes from -A to the guidance."""
        return self.y_start + 0.5 * self.peak_speed**2 / self.accel


@dataclass(frozen=True)
class SlidePlan:
    """The nominal fast slide down by `distance` from rest."""

    distance: float
    push_speed: float  # the gripper's measured speed at which it changes from +A to -A, m/s
    t_accel: float  # s at +A (and about as long at -A)


def flight_friction_accel(flight_force: float, mass: float, nu: float) -> float:
    """phi: the deceleration the flight force's friction gives the sliding bar (nominal), m/s^2."""
    return nu * flight_force / mass


def plan_toss(s: FastSettings, y_start: float, y_catch: float, phi: float) -> TossPlan:
    """The fast toss's release speed and phase lengths for a rise of y_catch - y_start."""
    rise = y_catch - y_start
    if not rise > 0.0:
        raise ValueError(
            f"fast toss: the catch point {y_catch} m is not above the start {y_start} m"
        )
    A = s.accel_limit
    a1 = A - G - phi
    if not a1 > 0.0:
        raise ValueError(
            f"fast toss: A - g - phi = {a1:.3f} m/s^2: the bar cannot rise in the jaws"
        )
    a2 = s.guidance_margin * (A + G + phi)
    v = math.sqrt(2.0 * rise / (1.0 / a1 + 1.0 / a2))
    t1, t2 = v / a1, v / a2
    # the gripper's speed: u at the release, -A for t1, then a = a2 - g - phi for t2: 0 at the apex
    u = A * t1 - (a2 - G - phi) * t2
    return TossPlan(
        y_start=y_start,
        y_catch=y_catch,
        offset=0.0,
        release_speed=u,
        accel=a1,
        decel=a2,
        peak_speed=v,
        t_push=u / A,
        t_rise=t1,
        t_brake=t2,
    )


def plan_slide(s: FastSettings, distance: float, friction_accel: float) -> SlidePlan:
    """The fast slide's switch speed: a = +A for t_a, then -A; the friction brake at the end."""
    if not distance > 0.0:
        raise ValueError(f"fast slide: distance {distance} m must be > 0")
    A = s.accel_limit
    phi = max(friction_accel, 2.0 * G)
    t_a = math.sqrt(distance / slide_factor(A, phi))
    return SlidePlan(distance=distance, push_speed=A * t_a, t_accel=t_a)


def brake_distance(y_dot: float, decel: float, lead: float) -> float:
    """How far a bar sliding down at -y_dot goes after the brake is asked for, m."""
    v = max(-y_dot, 0.0)
    if not decel > 0.0:
        return math.inf
    return v * lead + 0.5 * v * v / decel


def stop_distance(v: float, stages: Iterable[tuple[float, float]]) -> float:
    """How far a relative speed v >= 0 carries under piecewise constant decelerations
    [(duration, deceleration), ...] (a negative one accelerates), m; inf if it never stops."""
    x = 0.0
    for duration, d in stages:
        if d > 0.0 and v <= d * duration:
            return x + v * v / (2.0 * d)
        if math.isinf(duration):
            return math.inf
        x += v * duration - 0.5 * d * duration * duration
        v -= d * duration
        if v <= 0.0:
            return x
    return math.inf


@dataclass
class NominalToss:
    """The open-loop toss's own state: what the nominal model predicts its commands do.

    The arm realises a command through a first-order lag of time constant `arm_lag` (the command
    held over each control period, the lag's state updated at its start, as a drive's current loop
    does); the jaws let the bar go `jaw_delay` after they are told to open; the free bar moves
    relative to them at y'' = -(g + a) - phi sign(y_dot). It knows only nominal figures (no gain
    error, nothing measured): run on the nominal plant it is exact, on another arm it is wrong by
    as much as that arm is.
    """

    settings: FastSettings
    phi: float  # nominal flight friction deceleration, m/s^2
    period: float  # control period, s
    y: float
    gripper_velocity: float = 0.0
    y_dot: float = 0.0
    accel: float = 0.0  # the arm's realised acceleration over the last period, m/s^2
    t: float = 0.0  # time since the start, s
    open_since: float = math.inf  # when the jaws were told to open, s

    def step(self, accel_cmd: float, jaws_open: bool) -> None:
        """Advance one control period under `accel_cmd` (the jaws told open or closed)."""
        s, dt = self.settings, self.period
        if jaws_open and not math.isfinite(self.open_since):
            self.open_since = self.t
        elif not jaws_open:
            self.open_since = math.inf
        cmd = max(-s.accel_limit, min(s.accel_limit, accel_cmd))
        if s.arm_lag > 0.0:
            self.accel += (cmd - self.accel) * (1.0 - math.exp(-dt / s.arm_lag))
        else:
            self.accel = cmd
        a = self.accel
        free_from = self.open_since + s.jaw_delay  # before it the bar moves with the jaws
        h = min(max(self.t + dt - free_from, 0.0), dt)
        if h > 0.0:
            self.y, self.y_dot = _free_bar(self.y, self.y_dot, -(G + a), self.phi, h)
        self.gripper_velocity += a * dt
        self.t += dt


def _free_bar(y: float, y_dot: float, drive: float, phi: float, h: float) -> tuple[float, float]:
    """The bar free in the jaws for h s under the relative drive -(g + a), kinetic friction phi
    against its motion (it stays at rest where |drive| <= phi)."""
    for _ in range(2):  # at most one stop (the apex) within h
        if h <= 0.0:
            break
        if y_dot == 0.0:
            if abs(drive) <= phi:
                break
            acc = drive - math.copysign(phi, drive)
        else:
            acc = drive - math.copysign(phi, y_dot)
        t_stop = -y_dot / acc if acc * y_dot < 0.0 else math.inf
        step = min(h, t_stop)
        y += y_dot * step + 0.5 * acc * step * step
        y_dot = 0.0 if step == t_stop else y_dot + acc * step
        h -= step
    return y, y_dot


@dataclass(frozen=True)
class Spread:
    """The catch point's predicted spread, per source (1 sigma, m), and lambda."""

    friction: float
    camera: float
    latency: float
    timing: float
    offset: float  # lambda

    @property
    def sigma(self) -> float:
        return math.sqrt(self.friction**2 + self.camera**2 + self.latency**2 + self.timing**2)


def catch_offset(
    s: FastSettings,
    plan: TossPlan,
    phi: float,
    camera_noise: float,
    camera_period: float,
    latency: float,
    control_period: float,
) -> Spread:
    """lambda for this run from the spread of the catch point.

    friction: the flight friction's deceleration phi is known within the mass and friction bounds;
      the filter's bias learns it only over the flight: half its effect over the flight counts.
    camera: the filtered y at the catch, from the frames of the flight (sigma / sqrt(n), at least
      a third of sigma: the frames' errors are not independent of the model's).
    latency: the newest frame is `latency` old; the prediction over it has the friction's error.
    timing: the catch comes up to a control period and half the jaws' closing time off the apex.
    """
    t_flight = plan.t_rise + plan.t_brake
    em, ef = s.mass_uncertainty, s.friction_uncertainty
    phi_hi = phi * (1.0 + ef) / (1.0 - em)
    phi_lo = phi * (1.0 - ef) / (1.0 + em)
    dphi = 0.5 * (phi_hi - phi_lo)
    friction = 0.25 * dphi * t_flight**2
    n = max(1.0, t_flight / camera_period)
    camera = camera_noise * max(1.0 / math.sqrt(n), 1.0 / 3.0)
    lat = dphi * t_flight * latency + 0.5 * dphi * latency**2
    dt = control_period + 0.5 * s.jaw_delay
    timing = 0.5 * plan.decel * dt * dt
    sp = Spread(friction, camera, lat, timing, 0.0)
    offset = max(s.min_offset, s.spread_sigmas * sp.sigma)
    return Spread(friction, camera, lat, timing, offset)


__all__ = [
    "FastSettings",
    "NominalToss",
    "TossPlan",
    "SlidePlan",
    "Spread",
    "brake_distance",
    "catch_offset",
    "flight_friction_accel",
    "plan_slide",
    "plan_toss",
    "stop_distance",
]

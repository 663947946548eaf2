"""A 1-D hybrid plant of the gripper and the bar: the reference world for tests and `regrasp model`.

State: the gripper's height y_w and velocity (eq. (3), y_w'' = a, with the arm's acceleration limit)
and the bar's relative position y and velocity y_dot on the semi-active joint,
    m y'' = f - m (g + a)
with f the friction of eq. (7). Inputs (a, f_N) are held over a step, so between mode switches every
acceleration is constant and the motion is integrated exactly; the switches (entering or leaving the
Karnopp band |y_dot| <= epsilon, sticking, breaking away) are located inside the step. On entering
the band with a normal force that can hold the bar, the bar sticks and y_dot is set to 0: a stuck
bar does not drift at up to epsilon as the literal Karnopp model would (the kinetic energy dropped
is at most m epsilon^2 / 2, 2 uJ for the paper's bar).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from regrasp_common.physics import G

# Sub-intervals a step may be split into (band entry, stick, exit): more means a bug, not physics.
_MAX_EVENTS = 8
_TINY = 1e-12
# A bar that breaks away from jaws moving up faster than this is being released (a toss), m/s.
RELEASE_SPEED = 0.05


@dataclass(frozen=True)
class PlantParams:
    """The true bar and jaws (may differ from the controller's model) and the arm's limits."""

    mass: float
    length: float
    mu: float
    nu: float
    epsilon: float
    max_accel: float
    accel_gain: float = 1.0  # the arm realises accel_gain * a (tracking error of the arm)
    # The bar leaves the jaws at a release with release_scale times the gripper's speed (a toss
    # that falls short or goes long: `--inject toss_scale=X`; the controller is not told).
    release_scale: float = 1.0

    def __post_init__(self):
        for name in (
            "mass",
            "length",
            "mu",
            "nu",
            "epsilon",
            "max_accel",
            "accel_gain",
            "release_scale",
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"plant {name} = {v!r} must be a finite number > 0")
        if self.mu < self.nu:
            raise ValueError(f"plant mu = {self.mu} is below nu = {self.nu}")


@dataclass
class PlantState:
    t: float
    y_w: float  # gripper height, m
    v_w: float  # gripper velocity, m/s
    y: float  # the paper's y, m
    y_dot: float  # relative velocity, m/s
    stuck: bool  # the bar sticks in the jaws (y_dot = 0 exactly)
    dropped: bool = False


class HybridPlant:
    """Integrates the gripper and the bar at a fixed step; `step(a, f_N, dt)` advances one step."""

    def __init__(self, params: PlantParams, y0: float, y_w0: float = 0.0, surface=None):
        """`surface`: a regrasp_common.imperfections.BarSurface (friction along the bar, axis
        tilt); None: uniform friction, vertical axis."""
        if not 0.0 <= y0 <= params.length:
            raise ValueError(f"initial y0 = {y0} m is outside the bar [0, {params.length}] m")
        self.p = params
        self.surface = surface
        self.s = PlantState(t=0.0, y_w=y_w0, v_w=0.0, y=y0, y_dot=0.0, stuck=True)
        # Work of the friction while the bar slides (sum of f dy over sliding intervals), and the
        # largest positive work of one interval: the dissipative constraint (8) says it is never >
        # 0.
        self.friction_work = 0.0
        self.max_positive_work = 0.0
        self.last_friction = 0.0
        self.last_accel = 0.0
        # For judging an estimate of nu/m (never the controller's): the kinetic friction's impulse
        # and the normal force's over the sliding intervals, both times the friction profile.
        self.kinetic_impulse = 0.0
        self.normal_impulse = 0.0

    @property
    def slid_nu(self) -> float:
        """The nu the bar slid under: sum of nu(y) f_N dt over sum of f_N dt while it slid (the
        friction profile along the bar weighed by the force that acted), nu where it never slid
        under a force. What an estimate of nu/m from the slide should find, times the mass."""
        if self.normal_impulse <= 0.0:
            return self.p.nu
        return self.kinetic_impulse / self.normal_impulse

    def mu_at(self, y: float) -> float:
        """mu where the jaws touch the bar at y (the profile along the bar included)."""
        return self.p.mu * (self.surface.friction_factor(y) if self.surface is not None else 1.0)

    @property
    def bar_height(self) -> float:
        """Height of the bar's top end in the world frame: y_w + y (the paper's dashed curve in Fig.
        4)."""
        return self.s.y_w + self.s.y

    def step(self, accel_cmd: float, normal_force: float, dt: float) -> PlantState:
        p, s = self.p, self.s
        if s.dropped:
            s.t += dt
            return s
        if normal_force < 0.0 or not math.isfinite(normal_force):
            raise ValueError(f"normal force {normal_force!r} N: the jaws can only press (f_N >= 0)")
        a = max(-p.max_accel, min(p.max_accel, p.accel_gain * accel_cmd))
        self.last_accel = a
        m, eps = p.mass, p.epsilon
        fac, along = 1.0, 1.0
        if self.surface is not None:
            # friction where the jaws touch the bar now; gravity and the gripper's vertical
            # acceleration act along a tilted axis with cos(tilt) of their size
            fac, along = self.surface.friction_factor(s.y), self.surface.axis_cos
        f_t = -m * (G + a) * along  # net force on the joint without friction
        static = p.mu * fac * normal_force
        kinetic = p.nu * fac * normal_force
        remaining = dt
        y, yd = s.y, s.y_dot
        f_last = 0.0
        if s.stuck and p.release_scale != 1.0 and s.v_w > RELEASE_SPEED and abs(f_t) > static:
            # the release: the bar leaves with release_scale x the gripper's speed
            yd = (p.release_scale - 1.0) * s.v_w
            s.stuck = False
        for _ in range(_MAX_EVENTS):
            if remaining <= _TINY:
                break
            if s.stuck:
                if abs(f_t) <= static:  # static friction holds: nothing moves relative to the jaws
                    f_last = -f_t
                    remaining = 0.0
                    break
                s.stuck = False  # break away, inside the band first
            in_band = abs(yd) <= eps
            if (
                in_band and abs(f_t) <= static
            ):  # eq. (7) in the band: friction balances f_t, the bar sticks
                yd = 0.0
                s.stuck = True
                continue
            if in_band:
                f = -static * math.copysign(1.0, f_t)
                acc = (f_t + f) / m
                # leaves the band on the side the acceleration points to
                t_ev = (math.copysign(eps, acc) - yd) / acc
            else:
                f = -kinetic * math.copysign(1.0, yd)
                acc = (f_t + f) / m
                # decelerating: enters the band at |y_dot| = eps
                t_ev = (abs(yd) - eps) / abs(acc) if acc * yd < 0.0 else math.inf
            event = t_ev <= remaining
            h = max(t_ev, 0.0) if event else remaining
            dy = yd * h + 0.5 * acc * h * h
            if not in_band:
                self.kinetic_impulse += kinetic * h
                self.normal_impulse += normal_force * h
                work = f * dy
                self.friction_work += work
                if work > self.max_positive_work:
                    self.max_positive_work = work
            y += dy
            yd += acc * h
            remaining -= h
            f_last = f
            if event:
                if in_band:  # just outside the band, in the direction of motion
                    yd = math.copysign(eps * (1.0 + 1e-9), acc)
                else:  # on the band's edge: stick if the jaws can hold it
                    yd = math.copysign(eps, yd)
                    if abs(f_t) <= static:
                        yd = 0.0
                        s.stuck = True
        s.y, s.y_dot = y, yd
        # the gripper: constant acceleration over the step
        s.y_w += s.v_w * dt + 0.5 * a * dt * dt
        s.v_w += a * dt
        s.t += dt
        self.last_friction = f_last
        if not 0.0 <= s.y <= p.length:
            s.dropped = True
        return s

"""Arm profiles: how a real arm's gripper follows a commanded vertical acceleration (ROS-free).

A profile holds the gripper's Cartesian limits (speed, acceleration, jerk), the rate at which the
arm takes commands, its tracking dynamics (a transport delay and a first-order lag between the
commanded and the realised acceleration) and the size of its acceleration gain error. `ArmResponse`
applies one profile to a stream of commands; the plant (the 1-D model's gripper, the simulator's
arm command path) runs it, the controller never does: it is told the nominal limits only
(`gripper.max_accel`, `gripper.brake_accel`).

    from regrasp_common.arm_profiles import PROFILES, ArmResponse, profile
    arm = ArmResponse(profile("franka"), gain=1.02)
    a = arm.step(t, a_cmd, v_w, dt)      # realised acceleration over [t, t + dt)

Figures and their sources: docs/hardware_models.md.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

INF = math.inf


@dataclass(frozen=True)
class ArmProfile:
    """One arm's gripper, vertical axis. `inf`/0 where the arm imposes nothing."""

    name: str
    description: str
    max_speed: float = INF  # m/s
    max_accel: float = INF  # m/s^2
    max_jerk: float = INF  # m/s^3
    command_rate: float = INF  # Hz: commands are sampled and held at this rate (inf: at once)
    delay: float = 0.0  # s: transport delay from command to the start of the response
    lag: float = 0.0  # s: time constant of the first-order lag on the acceleration
    gain_error: float = 0.0  # largest relative acceleration gain error (drawn per run)

    def __post_init__(self):
        for key in ("max_speed", "max_accel", "max_jerk", "command_rate"):
            v = getattr(self, key)
            if not (v > 0.0):
                raise ValueError(f"arm profile {self.name}: {key} = {v!r} must be > 0")
        for key in ("delay", "lag"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"arm profile {self.name}: {key} = {v!r} must be >= 0")
        if not (math.isfinite(self.gain_error) and 0.0 <= self.gain_error < 1.0):
            raise ValueError(f"arm profile {self.name}: gain_error = {self.gain_error!r}")

    @property
    def ideal(self) -> bool:
        return (
            self.max_speed == INF
            and self.max_jerk == INF
            and self.command_rate == INF
            and self.delay == 0.0
            and self.lag == 0.0
            and self.gain_error == 0.0
        )

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


# The profiles. One place for these figures; docs/hardware_models.md gives their sources.
PROFILES: dict[str, ArmProfile] = {
    p.name: p
    for p in (
        ArmProfile(
            name="ideal",
            description="the paper's simulated arm: any acceleration within gripper.max_accel, "
            "realised at once and exactly",
        ),
        ArmProfile(
            name="franka",
            description="Franka-like: libfranka's Cartesian limits, 1 kHz command loop",
            max_speed=1.7,
            max_accel=13.0,
            max_jerk=6500.0,
            command_rate=1000.0,
            delay=0.002,
            lag=0.005,
            gain_error=0.03,
        ),
        ArmProfile(
            name="fast_lab",
            description="the paper's simulated arm (100 m/s^2, its braking limit) with a real "
            "drive's tracking: 5 ms lag, +-10 % acceleration gain, 1 kHz (the fast mode's test)",
            max_accel=100.0,
            command_rate=1000.0,
            lag=0.005,
            gain_error=0.1,
        ),
        ArmProfile(
            name="manipulator_h",
            description="ROBOTIS Manipulator-H-like: Dynamixel-Pro joints behind the ROBOTIS "
            "framework's 8 ms control cycle",
            max_speed=2.5,
            max_accel=30.0,
            max_jerk=2000.0,
            command_rate=125.0,
            delay=0.016,
            lag=0.015,
            gain_error=0.1,
        ),
    )
}


def profile(name: str) -> ArmProfile:
    try:
        return PROFILES[name]
    except KeyError:
        raise ValueError(f"arm profile {name!r} is not one of {', '.join(PROFILES)}") from None


def draw_gain(p: ArmProfile, rng) -> float:
    """One run's acceleration gain: 1 + U(-gain_error, gain_error) (`rng`: random.Random)."""
    return 1.0 + rng.uniform(-p.gain_error, p.gain_error) if p.gain_error > 0.0 else 1.0


def limit_accel(
    p: ArmProfile, a: float, a_prev: float, v_w: float, dt: float, a_max: float
) -> float:
    """The acceleration a the profile's limits let through over [t, t + dt) after a_prev, at speed
    v_w: near max_speed it ramps down along the jerk limit, then the jerk limit, a_max, and a cut
    that keeps the speed within max_speed (`a_max`: the profile's limit or a lower one)."""
    if p.max_speed < INF and p.max_jerk < INF:
        # approach the speed limit along the jerk limit (the acceleration ramps to 0 there)
        # (in whole steps: a^2 / 2J + a dt / 2 <= the speed margin)
        h = 0.5 * p.max_jerk * dt
        a = min(a, -h + math.sqrt(h * h + 2.0 * p.max_jerk * max(p.max_speed - v_w, 0.0)))
        a = max(a, h - math.sqrt(h * h + 2.0 * p.max_jerk * max(p.max_speed + v_w, 0.0)))
    if p.max_jerk < INF:
        da = p.max_jerk * dt
        a = min(a_prev + da, max(a_prev - da, a))
    a = max(-a_max, min(a_max, a))
    if p.max_speed < INF and dt > 0.0:
        a = min(a, (p.max_speed - v_w) / dt)
        a = max(a, (-p.max_speed - v_w) / dt)
    return a


class ArmResponse:
    """The gripper's realised vertical acceleration for a stream of commanded ones.

    Per step: the command is sampled at the profile's command rate (held in between), delayed by
    `delay`, scaled by `gain`, passed through the first-order `lag`, then limited in jerk and
    acceleration (near `max_speed` the acceleration ramps down along the jerk limit), and finally
    cut so the speed stays within `max_speed`. `extra_accel_limit`
    (the config's gripper.max_accel, when the profile has none) bounds the acceleration too.
    """

    def __init__(self, p: ArmProfile, gain: float = 1.0, extra_accel_limit: float = INF):
        if not (math.isfinite(gain) and gain > 0.0):
            raise ValueError(f"arm gain = {gain!r} must be > 0")
        self.p = p
        self.gain = gain
        self.a_max = min(p.max_accel, extra_accel_limit)
        self._queue: deque[tuple[float, float]] = deque()  # (time it acts, sampled command)
        self._next_sample = -INF
        self._target = 0.0  # delayed, scaled command
        self._lagged = 0.0
        self.accel = 0.0  # realised acceleration of the last step

    def step(self, t: float, a_cmd: float, v_w: float, dt: float) -> float:
        """Realised acceleration over [t, t + dt), for the command a_cmd given at t and speed
        v_w."""
        p = self.p
        if t >= self._next_sample - 1e-12:
            self._queue.append((t + p.delay, a_cmd))
            period = 1.0 / p.command_rate if p.command_rate < INF else 0.0
            self._next_sample = t + period if period > 0.0 else -INF
        while self._queue and self._queue[0][0] <= t + 1e-12:
            self._target = self.gain * self._queue.popleft()[1]
        if p.lag > 0.0:
            self._lagged += (self._target - self._lagged) * (1.0 - math.exp(-dt / p.lag))
        else:
            self._lagged = self._target
        a = limit_accel(p, self._lagged, self.accel, v_w, dt, self.a_max)
        self.accel = a
        return a


__all__ = ["ArmProfile", "PROFILES", "profile", "draw_gain", "limit_accel", "ArmResponse"]

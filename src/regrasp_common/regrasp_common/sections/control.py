"""Sections of the controller (energy toss, catch, clipped LQR, supervision) and the 1-D plant."""
from __future__ import annotations

from dataclasses import dataclass

from regrasp_common.config import spec


@dataclass(frozen=True)
class Energy:
    offset: float = spec("Catch offset lambda below the goal: y'_d = y_d + lambda", unit="m", lo=0.0, hi=1.0)
    delta: float = spec("Impulse acceleration delta of eq. (18); must exceed g", unit="m/s^2", lo=0.0, lo_open=True, hi=500.0)
    gamma: float = spec("Energy controller gain Gamma of eq. (14)", unit="1/(J s)", lo=0.0, lo_open=True, hi=1e5)


@dataclass(frozen=True)
class Catch:
    normal_force: float = spec("Normal force of the catch clamp", unit="N", lo=0.0, lo_open=True, hi=500.0)
    clamp_duration: float = spec("Time the catch clamp is held before the cLQR slide starts", unit="s", lo=0.0, hi=5.0)


@dataclass(frozen=True)
class Clqr:
    q: list[float] = spec("LQR state weights Q = diag(q) of eq. (22), on (y - y_d, y_dot)", lo=0.0, length=2)
    r: float = spec("LQR input weight R of eq. (22)", lo=0.0, lo_open=True)
    f_min: float = spec("Minimal friction force f_min of the clipped law (28)", unit="N", lo=0.0, hi=100.0)


@dataclass(frozen=True)
class Gripper:
    max_normal_force: float = spec("Largest normal force the jaws can apply", unit="N", lo=0.0, lo_open=True, hi=1000.0)
    max_accel: float = spec("Largest vertical acceleration of the gripper the arm can give", unit="m/s^2", lo=0.0, lo_open=True, hi=1000.0)


@dataclass(frozen=True)
class Loop:
    control_rate: float = spec("Rate of the supervisor's control loop", unit="Hz", lo=1.0, hi=10000.0)


@dataclass(frozen=True)
class Supervision:
    tracking_timeout: float = spec("Longest time without a valid object state before a safe hold", unit="s", lo=0.0, lo_open=True, hi=10.0)


@dataclass(frozen=True)
class Plant:
    dt: float = spec("Integration step of the 1-D hybrid plant", unit="s", lo=1e-6, hi=0.01)
    duration: float = spec("Longest simulated time of a run", unit="s", lo=0.0, lo_open=True, hi=120.0)

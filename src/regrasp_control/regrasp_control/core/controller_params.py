"""The controller's model of the world and its settings (ControllerParams), read from the config's
sections in one place (`from_config`): the state machine and its phases see only this.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

from regrasp_common.jaws import normal_force_of
from regrasp_common.sections.control import Fast, tracking_limit
from regrasp_common.sections.jaws import Jaws
from regrasp_common.sections.recovery import Recovery
from regrasp_control.core.fast_plan import FastSettings
from regrasp_control.core.time_limit import TimeLimit, regrasp_time_limit

if TYPE_CHECKING:
    from regrasp_common.config import RegraspConfig
    from regrasp_common.sections.control import Catch, Clqr, Energy, Gripper, Loop, Supervision
    from regrasp_common.sections.sim import Camera


@dataclass(frozen=True)
class ControllerParams:
    """The controller's model of the world and its settings: from a RegraspConfig
    (`from_config`)."""

    mass: float
    length: float
    mu: float
    nu: float
    epsilon: float
    offset: float
    delta: float
    gamma: float
    impulse_duration: float
    release_tolerance: float
    stall_band: float
    max_toss_time: float
    catch_force: float
    clamp_duration: float
    catch_arm_velocity: float
    max_flight_time: float
    q: tuple[float, float]
    r: float
    f_min: float
    max_normal_force: float
    max_accel: float
    brake_accel: float
    hold_safety_factor: float
    jaw_delay: float
    arm_delay: float
    control_period: float
    object_period: float
    tracking_timeout: float
    goal_tolerance: float
    hold_tolerance: float
    rest_speed: float
    settle_time: float
    hold_time: float
    slide_timeout: float
    end_margin: float
    open_loop_accel: float
    integral_gain: float = 0.0
    object_state_noise: float = 0.0005
    filter_accel_noise: float = 0.1
    filter_bias_noise: float = 3.0
    min_pump_rate: float = 0.0
    max_speed: float = math.inf  # gripper.max_speed, m/s
    max_tosses: int = 1  # recovery.max_tosses
    speed_margin: float = 0.9
    use_estimates: bool = False
    min_slide_speed: float = 0.02
    trust_sigma: float = 0.05
    mode: str = "paper"  # controller.mode: paper or fast (core/fast_plan.py)
    fast: FastSettings | None = None  # the fast mode's settings (resolved; also the time limit's A)
    jaw_force_limit: float = 0.0  # the jaws' real largest f_N (actuators), N; 0: max_normal_force

    @classmethod
    def from_config(cls, cfg: RegraspConfig) -> "ControllerParams":
        _require(cfg, "energy", "catch", "clqr", "gripper", "loop", "supervision", "camera")
        ctl = cfg.controller
        return cls(
            mass=cfg.bar.mass,
            length=cfg.bar.length,
            mu=cfg.friction.mu,
            nu=cfg.friction.nu,
            epsilon=cfg.friction.epsilon,
            **_toss_keys(cfg),
            **_slide_keys(cfg),
            **_loop_keys(cfg),
            open_loop_accel=ctl.open_loop_accel if ctl is not None else 20.0,
            mode=ctl.mode if ctl is not None else "paper",
            fast=fast_settings(cfg),
            jaw_force_limit=jaw_force_limit(cfg),
        )

    def time_limit(self, y_start: float, y_goal: float) -> TimeLimit:
        """The lower bound on this regrasp's duration (core/time_limit.py) for the fast mode's A."""
        fast = self.fast
        return regrasp_time_limit(
            y_start,
            y_goal,
            self.mass,
            fast.accel_limit if fast is not None else self.brake_accel,
            self.mu,
            self.nu,
            self.jaw_force_limit or self.max_normal_force,
            fast.velocity_limit if fast is not None else math.inf,
        )


def _require(cfg: RegraspConfig, *sections: str) -> None:
    """ValueError naming the first of `sections` the config lacks."""
    for name in sections:
        if getattr(cfg, name, None) is None:
            raise ValueError(f"the controller needs the config section '{name}'")


def jaw_force_limit(cfg: RegraspConfig) -> float:
    """The largest f_N the jaws' actuators give: 2 tau_max / lever arm of the `jaws` section (its
    defaults where the file has none) when the config has real jaws (a simulator's or a hardware
    gripper's), else gripper.max_normal_force."""
    if getattr(cfg, "sim", None) is None and getattr(cfg, "hardware", None) is None:
        _require(cfg, "gripper")
        return cast("Gripper", cfg.gripper).max_normal_force
    jaws = getattr(cfg, "jaws", None) or Jaws()
    return normal_force_of(jaws.torque_limit, jaws.lever_arm)


def fast_settings(cfg: RegraspConfig) -> FastSettings:
    """Section `fast` resolved against the others (0 means: the value of the section named)."""
    f = getattr(cfg, "fast", None) or Fast()
    _require(cfg, "gripper", "clqr")
    g, q, fr = cast("Gripper", cfg.gripper), cast("Clqr", cfg.clqr), cfg.friction
    return FastSettings(
        accel_limit=f.accel_limit or g.brake_accel,
        velocity_limit=f.velocity_limit or math.inf,
        arm_lag=f.arm_lag or g.arm_delay,
        flight_force=f.flight_force or q.f_min / fr.nu,
        brake_force=f.brake_force or g.max_normal_force,
        guidance_margin=f.guidance_margin,
        jaw_delay=g.jaw_delay,
        mass_uncertainty=f.mass_uncertainty,
        friction_uncertainty=f.friction_uncertainty,
        spread_sigmas=f.spread_sigmas,
        min_offset=f.min_offset,
        accept_tolerance=f.accept_tolerance,
        hold_time=f.hold_time,
        brake_speed=f.brake_speed,
        settle_frames=f.settle_frames,
        confirm_sigmas=f.confirm_sigmas,
        max_settle_frames=f.max_settle_frames,
        jerk_limit=g.max_jerk or math.inf,
        speed_cap=min(f.velocity_limit or math.inf, g.max_speed),
    )


__all__ = ["ControllerParams", "fast_settings", "jaw_force_limit"]


# The sections' keys by what they set (from_config checked the sections are there: the casts drop
# their None, which mypy cannot follow through _require).
def _toss_keys(cfg: RegraspConfig) -> dict[str, Any]:
    """The toss and the catch: energy.*, catch.*, recovery.*."""
    e, c = cast("Energy", cfg.energy), cast("Catch", cfg.catch)
    rec = getattr(cfg, "recovery", None) or Recovery()
    return {
        "offset": e.offset,
        "delta": e.delta,
        "gamma": e.gamma,
        "impulse_duration": e.impulse_duration,
        "release_tolerance": e.release_tolerance,
        "stall_band": e.stall_band,
        "max_toss_time": e.max_duration,
        "min_pump_rate": e.min_pump_rate,
        "catch_force": c.normal_force,
        "clamp_duration": c.clamp_duration,
        "catch_arm_velocity": c.arm_velocity,
        "max_flight_time": c.max_flight_time,
        "max_tosses": rec.max_tosses,
        "speed_margin": rec.speed_margin,
        "use_estimates": rec.use_estimates,
        "min_slide_speed": rec.min_slide_speed,
        "trust_sigma": rec.trust_sigma,
    }


def _slide_keys(cfg: RegraspConfig) -> dict[str, Any]:
    """The slide and the hold: clqr.*, gripper.*, supervision's tolerances."""
    q, g = cast("Clqr", cfg.clqr), cast("Gripper", cfg.gripper)
    s = cast("Supervision", cfg.supervision)
    return {
        "q": (q.q[0], q.q[1]),
        "r": q.r,
        "f_min": q.f_min,
        "integral_gain": q.integral_gain,
        "max_normal_force": g.max_normal_force,
        "max_accel": g.max_accel,
        "brake_accel": g.brake_accel,
        "hold_safety_factor": g.hold_safety_factor,
        "jaw_delay": g.jaw_delay,
        "arm_delay": g.arm_delay,
        "max_speed": g.max_speed,
        "goal_tolerance": s.goal_tolerance,
        "hold_tolerance": s.hold_tolerance,
        "rest_speed": s.rest_speed,
        "settle_time": s.settle_time,
        "hold_time": s.hold_time,
        "slide_timeout": s.slide_timeout,
        "end_margin": s.end_margin,
    }


def _loop_keys(cfg: RegraspConfig) -> dict[str, Any]:
    """The loop's periods, the camera's, the staleness limit and the state filter: loop.*."""
    lp, s = cast("Loop", cfg.loop), cast("Supervision", cfg.supervision)
    return {
        "control_period": 1.0 / lp.control_rate,
        "object_period": 1.0 / cast("Camera", cfg.camera).rate,
        "tracking_timeout": tracking_limit(lp, cfg.camera, s),
        "object_state_noise": lp.object_state_noise,
        "filter_accel_noise": lp.filter_accel_noise,
        "filter_bias_noise": lp.filter_bias_noise,
    }

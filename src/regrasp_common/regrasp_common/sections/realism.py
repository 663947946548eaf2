"""The `realism` section: how the plant's parts differ from ideal ones (docs/hardware_models.md).

Every imperfection has its own switch (false by default, except camera latency and noise whose
figures live in the plant and camera sections: a file without this section is the world it was
before the section existed) and its figures beside it. They act on the plant and the sensors
only (the 1-D plant's gripper, jaws, bar and camera; the simulator's arm command path, jaws and
camera); the controller is told nothing of them beyond the nominal limits of its own sections.
The camera's rate and latency are `camera.rate` and `camera.latency` (one fact for the plants and
the controller), its noise `plant.camera_noise` (1-D) and `camera.pixel_noise` (simulator); the
switches here turn latency and noise off or on. `tolerances` draws, per run, the arm's and the
jaws' figures around the nominal ones the controller is told (`regrasp_common.imperfections.World`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from regrasp_common.arm_profiles import PROFILES
from regrasp_common.errors import ConfigError
from regrasp_common.spec import spec

# Switch names, in the order of the docs' one-at-a-time table.
SWITCHES = (
    "arm",
    "camera_latency",
    "camera_jitter",
    "camera_noise",
    "camera_blur",
    "camera_drops",
    "camera_false_detections",
    "tracker_time",
    "jaw_quantization",
    "jaw_friction",
    "jaw_lag",
    "jaw_bus",
    "bar_friction_profile",
    "bar_tilt",
    "tolerances",
)


def _switch(what: str):
    return spec(f"Imperfection switch: {what}", default=False)


def _tolerance(what: str, default: float = 0.3):
    return spec(
        f"Largest relative difference of {what} from the nominal figure, drawn per run "
        "(uniform) when tolerances is on",
        lo=0.0,
        hi=0.9,
        default=default,
    )


@dataclass(frozen=True)
class Realism:
    arm: bool = _switch("the arm follows arm_profile (limits, lag, delay, gain error)")
    camera_latency: bool = spec(
        "Imperfection switch: camera latency (camera.latency) on the plant's camera; on by "
        "default, so a file's latency acts as it says",
        default=True,
    )
    camera_jitter: bool = _switch("random extra latency per frame (camera_jitter)")
    camera_noise: bool = spec(
        "Imperfection switch: noise on y (plant.camera_noise / camera.pixel_noise); on by "
        "default, so a file's noise acts as it says",
        default=True,
    )
    camera_blur: bool = _switch("motion blur over camera_exposure")
    camera_drops: bool = _switch("frames lost with probability camera_drop_rate")
    camera_false_detections: bool = _switch("wrong y with probability camera_false_rate")
    tracker_time: bool = _switch(
        "the tracker's processing time (tracker_time) delays each frame (tracker_time_mean)"
    )
    jaw_quantization: bool = _switch("the servo's current resolution (jaw_force_step)")
    jaw_friction: bool = _switch("gearbox friction: deadband and hysteresis on the force")
    jaw_lag: bool = _switch("the current loop's lag (jaw_lag_time)")
    jaw_bus: bool = _switch("the bus's rate and latency (jaw_bus_rate, jaw_bus_latency)")
    bar_friction_profile: bool = _switch("mu and nu vary along the bar")
    bar_tilt: bool = _switch("the bar's axis tilted from vertical (up to bar_tilt_max)")
    tolerances: bool = _switch(
        "the arm's delay, lag and acceleration limit and the jaws' delay and torque constant are "
        "drawn per run within the *_tolerance fractions of the nominal figures (the controller "
        "is told the nominal ones)"
    )

    arm_profile: str = spec(
        "Arm profile (regrasp_common.arm_profiles.PROFILES): ideal, franka, manipulator_h",
        default="ideal",
        choices=tuple(PROFILES),
    )
    camera_jitter_std: float = spec(
        "Standard deviation of the extra latency per frame (half-normal)",
        unit="s",
        lo=0.0,
        hi=0.2,
        default=0.005,
    )
    camera_exposure: float = spec(
        "Exposure time: the measured y is the mean of y over it (stamp: exposure start)",
        unit="s",
        lo=0.0,
        hi=0.1,
        default=0.008,
    )
    camera_drop_rate: float = spec("Probability that a frame is lost", lo=0.0, hi=0.9, default=0.02)
    camera_false_rate: float = spec(
        "Probability that a frame's y is a false detection", lo=0.0, hi=0.5, default=0.005
    )
    camera_false_spread: float = spec(
        "A false detection is off the true y by up to this (uniform, either sign)",
        unit="m",
        lo=0.0,
        hi=0.5,
        default=0.02,
    )
    tracker_time_mean: float = spec(
        "Mean processing time of the tracker per frame (uniform in 0.5..1.5 of it; "
        "frames queue behind each other)",
        unit="s",
        lo=0.0,
        hi=0.1,
        default=0.003,
    )
    jaw_force_step: float = spec(
        "Normal force step of one jaw for one step of goal current (MX-106: 3.36 mA x "
        "1.6 N m/A / 0.05 m lever)",
        unit="N",
        lo=0.0,
        hi=5.0,
        default=0.108,
    )
    jaw_deadband: float = spec(
        "Gearbox friction: a commanded jaw force below this gives no force at the pads",
        unit="N",
        lo=0.0,
        hi=5.0,
        default=0.1,
    )
    jaw_hysteresis: float = spec(
        "Gearbox friction: half-width of the hysteresis (play) between commanded and "
        "realised jaw force",
        unit="N",
        lo=0.0,
        hi=5.0,
        default=0.05,
    )
    jaw_lag_time: float = spec(
        "Time constant of the jaw force's first-order response (current loop and compliance)",
        unit="s",
        lo=0.0,
        hi=0.5,
        default=0.003,
    )
    jaw_bus_rate: float = spec(
        "Rate of the servo bus's goal-current writes", unit="Hz", lo=1.0, hi=10000.0, default=250.0
    )
    jaw_bus_latency: float = spec(
        "Latency of a goal-current write on the bus", unit="s", lo=0.0, hi=0.2, default=0.004
    )
    bar_friction_variation: float = spec(
        "Relative amplitude of mu and nu's variation along the "
        "bar (sinusoid of random phase per run)",
        lo=0.0,
        hi=0.5,
        default=0.1,
    )
    bar_friction_wavelength: float = spec(
        "Wavelength of that variation along the bar", unit="m", lo=1e-3, hi=10.0, default=0.08
    )
    bar_tilt_max: float = spec(
        "Largest tilt of the bar's axis from vertical (drawn per run, uniform)",
        unit="deg",
        lo=0.0,
        hi=15.0,
        default=3.0,
    )

    arm_delay_tolerance: float = _tolerance("the arm's delay (its profile's)")
    arm_lag_tolerance: float = _tolerance("the arm's lag time constant (its profile's)")
    arm_accel_tolerance: float = _tolerance(
        "the arm's acceleration limit (its profile's, and gripper.max_accel)", default=0.1
    )
    jaw_delay_tolerance: float = _tolerance("the jaws' delay (jaw_lag_time and jaw_bus_latency)")
    jaw_torque_tolerance: float = _tolerance(
        "the jaws' torque constant (force realised per force commanded)", default=0.1
    )

    def check(self, cfg) -> None:
        g = cfg.gripper
        p = PROFILES[self.arm_profile]
        if self.arm and g is not None and g.max_accel > p.max_accel * (1.0 + 1e-9):
            raise ConfigError(
                f"gripper.max_accel = {g.max_accel} m/s^2 exceeds the nominal limit of arm profile "
                f"{p.name} ({p.max_accel} m/s^2): tell the controller the arm's nominal limits"
            )

    def enabled(self) -> tuple[str, ...]:
        return tuple(s for s in SWITCHES if getattr(self, s))

    def only(self, *names: str) -> "Realism":
        """A copy with exactly these switches on (the figures kept)."""
        bad = [n for n in names if n not in SWITCHES]
        if bad:
            raise ConfigError(f"unknown imperfection {bad[0]!r}; known: {', '.join(SWITCHES)}")
        switches: dict[str, Any] = {s: s in names for s in SWITCHES}
        return dataclasses.replace(self, **switches)


__all__ = ["Realism", "SWITCHES"]

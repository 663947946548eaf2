"""The control loop's rate: one choice for the whole graph, checked before anything starts.

A robot's ROS graph carries setpoints at the rates of its drivers (100-500 Hz: docs/real_time.md),
while the servo loops run inside the drives. Real time therefore runs the loop at
`REAL_TIME_CONTROL_RATE_HZ`; the simulator keeps integrating at `sim.physics_dt` and holds each
command for the whole control period, as a servo holds its setpoint. Lockstep keeps the config's
rate unless one is asked for.

One rate sets two keys that must agree: `loop.control_rate` (what the controller is told: its
brake, its catch checks and its staleness limits all follow the period) and `sim.control_period`
(what the simulator steps per period).
"""

from __future__ import annotations

import math
from typing import Any

from regrasp_common.config import ConfigError, with_overrides

# The control rate of real time (`--real-time`): within the 100-500 Hz that drivers of this class
# stream at, the lowest the paper's 200 Hz camera allows, and what a 2-core host's budget holds
# (at 250 Hz the loop's process takes a whole core over a regrasp and falls behind:
# docs/real_time.md).
REAL_TIME_CONTROL_RATE_HZ = 200.0
# The supervisor judges an arm controller silent after this many control periods at least, so its
# gripper_state_timeout must leave room for them.
MIN_TIMEOUT_PERIODS = 3.0


def rate_overrides(rate_hz: float) -> dict[str, Any]:
    """The config keys one control rate sets: {section.key: value}."""
    return {"loop.control_rate": float(rate_hz), "sim.control_period": 1.0 / float(rate_hz)}


def check_control_rate(cfg, rate_hz: float, gripper_state_timeout: float = 0.05) -> Any:
    """The config with the loop at `rate_hz`, validated like a file: ConfigError naming the values
    for a rate below the camera's (a period with no new image is fine, an image with no period to
    use it is not), a period that is no whole number of physics steps, a period too long for the
    supervisor's silence watchdog, or one for which the controller's gains cannot be built.
    Returns the config as the nodes will read it."""
    if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and rate_hz > 0.0):
        raise ConfigError(f"--control-rate = {rate_hz!r} Hz must be a positive number")
    if rate_hz < cfg.camera.rate - 1e-9:
        raise ConfigError(
            f"--control-rate = {rate_hz:g} Hz is below camera.rate = {cfg.camera.rate:g} Hz: the "
            "control loop must run at least at the camera's rate"
        )
    period = 1.0 / rate_hz
    if period * MIN_TIMEOUT_PERIODS > gripper_state_timeout:
        raise ConfigError(
            f"--control-rate = {rate_hz:g} Hz: a period of {period * 1e3:.1f} ms leaves the "
            f"supervisor's gripper_state_timeout = {gripper_state_timeout} s fewer than "
            f"{MIN_TIMEOUT_PERIODS:g} periods"
        )
    sim = getattr(cfg, "sim", None)
    keys = rate_overrides(rate_hz)
    if sim is None:
        keys.pop("sim.control_period")
    try:
        out = with_overrides(cfg, keys)
    except ConfigError as exc:
        raise ConfigError(f"--control-rate = {rate_hz:g} Hz: {exc}") from exc
    if sim is not None:
        out.sim.check(out)
    _check_gains(out, rate_hz)
    return out


# The sections a rate is checked against (those of the loop's nodes).
RATE_SECTIONS = (
    "bar",
    "friction",
    "task",
    "energy",
    "catch",
    "clqr",
    "gripper",
    "loop",
    "supervision",
    "controller",
    "fast",
    "sim",
    "camera",
)


def run_rate(config_path, requested: float | None, real_time: bool) -> float | None:
    """The control rate a run sets on the graph (None: the config's own, lockstep's default):
    `requested` if given, else REAL_TIME_CONTROL_RATE_HZ in real time. Checked against the config
    (check_control_rate) before anything starts; ConfigError naming the values."""
    from regrasp_common.config import load_config

    rate = (
        requested if requested is not None else (REAL_TIME_CONTROL_RATE_HZ if real_time else None)
    )
    if rate is None:
        return None
    check_control_rate(load_config(config_path, sections=RATE_SECTIONS), rate)
    return float(rate)


def add_rate_overrides(overrides: dict, rate_hz: float | None) -> dict:
    """`overrides` ({node or "*": {key: value}}) with the rate's keys for every node."""
    if rate_hz is not None:
        overrides.setdefault("*", {}).update(rate_overrides(rate_hz))
    return overrides


def _check_gains(cfg, rate_hz: float) -> None:
    from regrasp_control.core import ControllerParams, RegraspController, controller_options

    try:
        variant = cfg.controller.variant if cfg.controller is not None else "regrasp"
        RegraspController(ControllerParams.from_config(cfg), controller_options(variant))
    except ValueError as exc:
        raise ConfigError(
            f"--control-rate = {rate_hz:g} Hz: no controller for this period: {exc}"
        ) from exc


__all__ = [
    "REAL_TIME_CONTROL_RATE_HZ",
    "add_rate_overrides",
    "check_control_rate",
    "rate_overrides",
    "run_rate",
]

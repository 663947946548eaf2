"""The paper's normal force f_N to the two jaws' efforts (pad forces) and actuator torques.

f_N is the total normal force (docs/architecture.md): friction can give mu * f_N, and each of the
two jaws presses with F = f_N / 2. That pad force, along the prismatic jaw joint's axis (N,
positive closes), is the jaw's effort: what goes on gripper_controller/commands. A jaw is a finger
on an actuator's shaft; the pad touches the bar at `lever_arm` from the shaft's axis, so the torque
that presses the pad with F is tau = F * lever_arm (regrasp_common.jaws). The actuator gives at
most `torque_limit`, a pad force of at most torque_limit / lever_arm (`force_limit`); above that the
command is clamped and reported as saturated. A force that is not a number or negative cannot be
meant: it is refused (ValueError naming it), never turned into an opening force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from regrasp_common.jaws import jaw_force, normal_force_of_pad, pad_force, pad_torque


@dataclass(frozen=True)
class JawTorques:
    """What the driver sends for one normal force command."""

    commanded_force: float  # f_N asked, N
    applied_force: float  # f_N the clamped forces give, N
    # [left, right] pad forces along the jaw joints, N, positive closes: the jaws' efforts, what
    # gripper_controller/commands carries
    forces: tuple[float, float]
    torques: tuple[float, float]  # [left, right] on the actuators, N m: forces * lever_arm
    saturated: bool  # the actuator limit cut the command


@dataclass(frozen=True)
class JawDrive:
    """Jaw geometry and actuator limit."""

    lever_arm: float  # m, actuator axis to the pad's contact
    torque_limit: float  # N m, largest torque each jaw actuator may be asked for

    def __post_init__(self) -> None:
        for name in ("lever_arm", "torque_limit"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise ValueError(f"JawDrive.{name} must be a positive finite number, got {v!r}")

    @property
    def force_limit(self) -> float:
        """The torque limit as a limit of each jaw's pad force (N, the joint's effort)."""
        return pad_force(self.torque_limit, self.lever_arm)

    @property
    def max_normal_force(self) -> float:
        """The largest f_N the two actuators can give."""
        return normal_force_of_pad(self.force_limit)

    def torques_for(self, normal_force: float) -> JawTorques:
        f = normal_force
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not math.isfinite(f):
            raise ValueError(f"normal force must be a finite number of newtons, got {f!r}")
        if f < 0.0:
            raise ValueError(f"normal force must be >= 0 N (jaws can only press), got {f!r} N")
        force = jaw_force(f)
        saturated = force > self.force_limit
        force = min(force, self.force_limit)
        tau = pad_torque(force, self.lever_arm)
        return JawTorques(
            float(f), normal_force_of_pad(force), (force, force), (tau, tau), saturated
        )

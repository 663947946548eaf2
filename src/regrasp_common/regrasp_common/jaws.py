"""The jaws' force model and how a jaw appears on the topics (ROS-free; docs/architecture.md,
"Conventions").

The jaws are prismatic joints in the URDF (`jaw_left_joint`, `jaw_right_joint`; positive position
closes), so their fields are in a prismatic joint's units: position in m, velocity in m/s and
effort in N, the force of the pad along the joint's axis, positive closing. That effort is what
/joint_states reports and what `gripper_controller/commands` carries ([F_left, F_right], N: the
command of an effort controller on the two joints, the ros2_control block's unit too). A jaw is
driven by a torque tau on an actuator shaft whose finger touches the bar at `lever_arm` from the
shaft's axis, so the pad force is tau / lever_arm (`pad_force`) and the torque for a pad force F is
F * lever_arm (`pad_torque`). The torque is the jaw drivers' own business, not on the command
topic: the gripper torque driver's limit (`jaws.torque_limit`, a pad force limit of
torque_limit / lever_arm), the simulated motor, the servos' current. Two jaws share the paper's
normal force f_N: each pad presses with f_N / 2 (`jaw_force`, `normal_force_of_pad`).
"""

from __future__ import annotations


def _check_lever(lever_arm: float) -> float:
    if not lever_arm > 0.0:
        raise ValueError(f"jaw lever_arm = {lever_arm!r} m must be positive")
    return float(lever_arm)


def pad_force(torque: float, lever_arm: float) -> float:
    """A jaw's force along its prismatic axis (N, the joint's effort) from its torque (N m)."""
    return float(torque) / _check_lever(lever_arm)


def pad_torque(force: float, lever_arm: float) -> float:
    """The torque on a jaw's actuator (N m) that presses its pad with `force` (N, the joint's
    effort, as on gripper_controller/commands): the inverse of `pad_force`."""
    return float(force) * _check_lever(lever_arm)


# The params file's catch force (regrasp_common.sections.control.Catch): the least force a jaw
# driver keeps on command silence and in a fault.
CATCH_FORCE_KEY = "catch.normal_force"

# Two opposing jaws share the paper's normal force f_N equally: each pad presses with f_N / JAWS.
JAWS = 2


def jaw_force(normal_force: float) -> float:
    """Each jaw's pad force (N, the joint's effort) that gives the normal force f_N (N)."""
    return float(normal_force) / JAWS


def jaw_torque(normal_force: float, lever_arm: float) -> float:
    """The torque on each jaw's actuator (N m) that gives the normal force f_N (N)."""
    return jaw_force(normal_force) * float(lever_arm)


def normal_force_of_pad(force: float) -> float:
    """The f_N (N) the two jaws give with each pad pressing with `force` (N): the inverse of
    `jaw_force`."""
    return JAWS * float(force)


def normal_force_of(torque: float, lever_arm: float) -> float:
    """The f_N (N) the two jaws give with `torque` (N m) on each actuator (with the torque limit:
    the largest f_N the jaws can give)."""
    return normal_force_of_pad(pad_force(torque, lever_arm))


def least_safe_force(own: float, own_name: str, catch_force: float | None) -> float:
    """The least f_N a jaw driver keeps when its commands stop or its link fails (the safe-hold
    rule, docs/faults.md): its own setting `own` (0: unset), at least the catch force of the
    params file (catch.normal_force), which is also what an unset `own` means. 0 when neither is
    given (the driver then keeps its last command only). ValueError naming both when `own` is
    set below the catch force: that hold would let the bar slip out."""
    if catch_force is not None and 0.0 < own < catch_force:
        raise ValueError(
            f"{own_name} = {own} N is below catch.normal_force = {catch_force} N: the grip kept "
            "on silence and in a fault must be at least the catch clamp"
        )
    if own == 0.0 and catch_force is not None:
        return float(catch_force)
    return float(own)

"""How a jaw appears in /joint_states (ROS-free; docs/architecture.md, "Conventions").

The jaws are prismatic joints in the URDF (`jaw_left_joint`, `jaw_right_joint`; positive position
closes), so their JointState fields are in a prismatic joint's units: position in m, velocity in
m/s and effort in N, the force of the pad along the joint's axis, positive closing. A jaw is driven
by a torque tau on an actuator shaft whose finger touches the bar at `lever_arm` from the shaft's
axis, so that force is tau / lever_arm (the model the gripper torque driver inverts); the torque
itself (N m) is what goes on `gripper_controller/commands`.
"""

from __future__ import annotations


def pad_force(torque: float, lever_arm: float) -> float:
    """A jaw's force along its prismatic axis (N, the JointState effort) from its torque (N m)."""
    if not lever_arm > 0.0:
        raise ValueError(f"jaw lever_arm = {lever_arm!r} m must be positive")
    return float(torque) / float(lever_arm)


# The params file's catch force (regrasp_common.sections.control.Catch): the least force a jaw
# driver keeps on command silence and in a fault.
CATCH_FORCE_KEY = "catch.normal_force"

# Two opposing jaws share the paper's normal force f_N equally: each pad presses with f_N / JAWS.
JAWS = 2


def jaw_torque(normal_force: float, lever_arm: float) -> float:
    """The torque on each jaw's actuator (N m) that gives the normal force f_N (N)."""
    return float(normal_force) / JAWS * float(lever_arm)


def normal_force_of(torque: float, lever_arm: float) -> float:
    """The f_N (N) the two jaws give with `torque` (N m) on each actuator (with the torque limit:
    the largest f_N the jaws can give)."""
    return JAWS * float(torque) / float(lever_arm)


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

"""Topic, service and action names of the graph (see docs/architecture.md).

All names are relative, so a namespace (`--ros-args -r __ns:=/robot1`, `regrasp demo --namespace
robot1`) puts the whole graph under it; only /clock and /diagnostics stay absolute, where every ROS
tool (and a standard diagnostic_aggregator) expects them. Bags and reports hold resolved names:
`resolve(name, namespace)`.
"""

from __future__ import annotations

import re

JOINT_STATES = "joint_states"
CLOCK = "/clock"
CAMERA_IMAGE = "camera/image_raw"
CAMERA_INFO = "camera/camera_info"
ARM_COMMANDS = "arm_controller/commands"
# std_msgs/Float64MultiArray [F_left, F_right]: the jaw joints' efforts, N (pad forces along the
# prismatic joints, positive closes; regrasp_common.jaws), an effort controller's command topic
GRIPPER_COMMANDS = "gripper_controller/commands"
GROUND_TRUTH = "sim/ground_truth"
SIM_RESET = "sim/reset"

OBJECT_STATE = "regrasp/object_state"
GRIPPER_STATE = "regrasp/gripper_state"
GRIPPER_ACCEL_CMD = "regrasp/gripper_accel_cmd"
NORMAL_FORCE_CMD = "regrasp/normal_force_cmd"
GRIPPER_DRIVER_STATUS = "regrasp/gripper_driver/status"
SUPERVISOR_STATUS = "regrasp/status"
TRACKER_DEBUG_IMAGE = "regrasp/tracker/debug_image"
REGRASP_ACTION = "regrasp/regrasp"

# Absolute, as diagnostic_updater publishes it: one topic for every robot on the host; the status
# names carry the namespace instead (regrasp_common.diagnostics.qualified).
DIAGNOSTICS = "/diagnostics"
# The DiagnosticStatus name of the gripper hardware driver (regrasp_hardware's Dynamixel node),
# qualified by its namespace: at level ERROR the supervisor of the same namespace aborts a running
# regrasp into the hold with its message as the reason.
GRIPPER_HARDWARE_DIAGNOSTIC = "regrasp_hardware: dynamixel gripper"
# Its values of the bus-health gate (issue #28): "false" in FLIGHT_READY_KEY, and the supervisor
# releases no toss (the reason in FLIGHT_READY_REASON_KEY); a missing key is ready.
FLIGHT_READY_KEY = "flight_ready"
FLIGHT_READY_REASON_KEY = "flight_ready_reason"
ROBOT_DESCRIPTION = "robot_description"
TF = "tf"
TF_STATIC = "tf_static"

_NAMESPACE = re.compile(r"^(/[A-Za-z][A-Za-z0-9_]*)*$")


def check_namespace(namespace: str) -> str:
    """'robot1', '/robot1' or '/a/b' -> the absolute namespace ('' for none); ValueError if bad."""
    ns = namespace.strip()
    if ns and not ns.startswith("/"):
        ns = "/" + ns
    ns = ns.rstrip("/") if ns != "/" else ""
    if not _NAMESPACE.match(ns):
        raise ValueError(
            f"namespace {namespace!r} is not a ROS namespace (parts of letters, digits and '_', "
            "each starting with a letter, separated by '/')"
        )
    return ns


def resolve(name: str, namespace: str = "") -> str:
    """The absolute name of `name` in `namespace` (absolute names stay as they are)."""
    if name.startswith("/"):
        return name
    return f"{check_namespace(namespace)}/{name}"


def find_namespace(names) -> str:
    """The namespace of a recorded graph: the prefix of its supervisor status topic ('' if none)."""
    tail = "/" + SUPERVISOR_STATUS
    for n in sorted(names, key=len):
        if n.endswith(tail):
            return n[: -len(tail)]
    return ""

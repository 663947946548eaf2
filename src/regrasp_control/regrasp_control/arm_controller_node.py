"""Arm controller: the supervisor's vertical acceleration of the gripper -> joint velocities of the
arm.

Subscribes /joint_states (merged by joint name: the jaws may come from another publisher) and
/regrasp/gripper_accel_cmd (geometry_msgs/AccelStamped, linear.z in m/s^2, world z up). Publishes
/regrasp/gripper_state (height, vertical velocity and pitch of the URDF frame `gripper_contact`) on
every joint state, and /arm_controller/commands (one joint velocity per arm joint, URDF order) on
every accel command. The law (regrasp_control.arm.velocity_law) integrates a, keeps the horizontal
place and pitch latched when the commands start, and scales the result into the joint limits. When
accel commands stop for `command_timeout`, every further joint state brings a command that
decelerates the gripper to a stop and holds it there. It knows the arm from the URDF only: it works
the same on the simulator and on a real arm driver.

Parameters (besides use_sim_time): arm, urdf_path, max_joint_velocity, max_joint_acceleration,
command_timeout, stop_deceleration, position_gain, orientation_gain, height_hold_gain,
nullspace_gain, damping.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import AccelStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from regrasp_common import qos, topics
from regrasp_common.config import ConfigError
from regrasp_common.diagnostics import OK, WARN, NodeDiagnostics, Status
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_parameters
from regrasp_common.spec import spec
from regrasp_common.stamps import now_seconds, stamp_seconds
from regrasp_common.throttle import Repeats
from regrasp_control.arm import ArmKinematics, JointLimits, TaskGains, VerticalAccelerationLaw
from regrasp_control.arm.joint_states import MAX_STEP, JointStateTracker
from regrasp_description import ARM_JOINTS, ARMS, urdf_path
from regrasp_interfaces.msg import GripperState

NODE_NAME = "arm_motion"
WORLD_FRAME = "world"
# How often, at most, a binding limit is repeated on /diagnostics and in the log (node clock, s).
REPORT_PERIOD = 1.0


def _gain(description: str, default: float, hi: float = 1000.0):
    return spec(description, unit="1/s", lo=0.0, hi=hi, default=default)


@dataclass(frozen=True)
class ArmControllerParameters:
    """The node's own parameters."""

    arm: str = spec("Arm model (regrasp_description)", default="planar3", choices=ARMS)
    urdf_path: str = spec(
        "URDF of the arm with the gripper; empty: regrasp_description.urdf_path(arm)", default=""
    )
    max_joint_velocity: float = spec(
        "Joint velocity limit; 0: each joint's URDF <limit velocity>",
        unit="rad/s",
        lo=0.0,
        hi=100.0,
        default=0.0,
    )
    max_joint_acceleration: float = spec(
        "Joint acceleration limit on the command", unit="rad/s^2", lo=0.1, hi=1e5, default=400.0
    )
    command_timeout: float = spec(
        "Silence on the accel command before stopping", unit="s", lo=1e-3, hi=10.0, default=0.05
    )
    stop_deceleration: float = spec(
        "Vertical deceleration of the stop after a timeout",
        unit="m/s^2",
        lo=0.01,
        hi=1000.0,
        default=5.0,
    )
    position_gain: float = _gain("Horizontal place feedback", 10.0)
    orientation_gain: float = _gain("Pitch (orientation) feedback", 10.0)
    height_hold_gain: float = _gain("Height feedback while stopped", 10.0)
    nullspace_gain: float = _gain("Redundant arms: pull to the start pose", 2.0)
    damping: float = spec(
        "Largest damping of the least squares near a singularity", lo=0.0, hi=10.0, default=0.05
    )


class ArmControllerNode(Node):
    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self._silence_reports = Repeats(REPORT_PERIOD)
        self._early_reports = Repeats(REPORT_PERIOD)
        own = declare_parameters(self, ArmControllerParameters)
        self.command_timeout = own.command_timeout
        gains = TaskGains(
            position=own.position_gain,
            orientation=own.orientation_gain,
            height_hold=own.height_hold_gain,
            nullspace=own.nullspace_gain,
            damping=own.damping,
        )
        self.kin, self.law = self._build(
            own.arm,
            own.urdf_path,
            own.max_joint_velocity,
            own.max_joint_acceleration,
            gains,
            own.stop_deceleration,
        )
        self.joints = JointStateTracker(self.kin.joint_names, self.law.limits.max_velocity)
        self._last_cmd_time: float | None = None  # node clock at the last valid accel command
        self._last_cmd_stamp: float | None = None
        self._limited = False
        self._last_report = -math.inf

        self.state_pub = self.create_publisher(GripperState, topics.GRIPPER_STATE, qos.CONTROL)
        self.cmd_pub = self.create_publisher(Float64MultiArray, topics.ARM_COMMANDS, qos.CONTROL)
        self._limit_status = Status(OK, "no command yet")
        self.diagnostics = NodeDiagnostics(self)
        self.diagnostics.add("joint limits", lambda: self._limit_status)
        self.create_subscription(JointState, topics.JOINT_STATES, self.on_joint_states, qos.CONTROL)
        self.create_subscription(AccelStamped, topics.GRIPPER_ACCEL_CMD, self.on_accel, qos.CONTROL)
        self.get_logger().info(
            f"arm '{own.arm}', joints {list(self.kin.joint_names)}, velocity limits "
            f"{np.round(self.law.limits.max_velocity, 3).tolist()} rad/s, acceleration limit "
            f"{own.max_joint_acceleration} rad/s^2"
        )

    def _build(self, arm, urdf, v_max, a_max, gains, stop_decel):
        path = urdf or str(urdf_path(arm))
        try:
            kin = ArmKinematics.from_file(path, ARM_JOINTS[arm])
        except ValueError as exc:
            raise ConfigError(f"urdf_path = {path!r}: {exc}") from exc
        v = np.full(kin.n, v_max) if v_max > 0.0 else kin.velocity_limits.copy()
        if np.any(v <= 0.0):
            raise ConfigError(
                f"joints {list(kin.joint_names)} have no URDF velocity limit ({v.tolist()}): "
                "set max_joint_velocity"
            )
        return kin, VerticalAccelerationLaw(
            kin, JointLimits(v, np.full(kin.n, a_max)), gains, stop_decel
        )

    # -- joint states -> gripper state (and the stop when commands went silent) -------------------
    def on_joint_states(self, msg: JointState) -> None:
        update = self.joints.update(
            stamp_seconds(msg.header.stamp), msg.name, msg.position, msg.velocity
        )
        if self.law.active and update.jumped:
            # The arm was moved by something else than our commands (a simulator reset, a teach
            # pendant): what the law latched no longer holds. Re-latch at the next command.
            self.law.active = False
            self.get_logger().warn(
                "joint states jumped beyond the joint velocity limits: "
                "re-taking the gripper's place at the next command"
            )

        out = GripperState()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = WORLD_FRAME
        if not update.valid:
            out.valid = False
            out.reason = f"no finite position/velocity yet for {list(update.missing)}"
            self.state_pub.publish(out)
            return
        st = self.kin.state(self.joints.q, self.joints.dq)
        out.height = st.height
        out.velocity = st.vertical_velocity
        out.pitch = st.pitch
        out.valid = True
        self.state_pub.publish(out)

        if (
            self.law.active
            and self._last_cmd_time is not None
            and now_seconds(self) - self._last_cmd_time > self.command_timeout
        ):
            if not self.law.holding and self._silence_reports.count(time.monotonic()):
                self.get_logger().warn(
                    f"no accel command for more than {self.command_timeout} "
                    f"s: stopping and holding ({self._silence_reports.since_report} periods)"
                )
            self._send(self.law.stop_step(self.joints.q, self.joints.period or 0.0))

    # -- accel command -> joint velocities ------------------------------------------------------
    def on_accel(self, msg: AccelStamped) -> None:
        if not self.joints.complete:
            if self._early_reports.count(time.monotonic()):
                self.get_logger().warn(
                    "accel command before a complete joint state: ignored "
                    f"({self._early_reports.since_report} since the last report)"
                )
            return
        a = msg.accel.linear.z
        if not math.isfinite(a):
            self.get_logger().error(
                f"accel command linear.z = {a!r} is not finite: rejected, stopping"
            )
            if self.law.active:
                self._send(self.law.stop_step(self.joints.q, self.joints.period or 0.0))
            return
        now = now_seconds(self)
        stamp = stamp_seconds(msg.header.stamp)
        fresh = (
            not self.law.active
            or self.law.holding
            or self._last_cmd_time is None
            or now - self._last_cmd_time > self.command_timeout
        )
        if fresh:
            # (Re)start: latch place, pitch and pose here; the first step spans one joint state
            # period.
            dq = self.joints.dq
            self.law.activate(self.joints.q, dq if np.all(np.isfinite(dq)) else None)
            dt = self.joints.period or 0.0
        elif (
            self._last_cmd_stamp
            and stamp > self._last_cmd_stamp
            and stamp - self._last_cmd_stamp <= MAX_STEP
        ):
            dt = stamp - self._last_cmd_stamp
        else:  # unstamped commands: the node clock tells the period
            dt = min(max(now - self._last_cmd_time, 0.0), MAX_STEP)
        self._last_cmd_time = now
        self._last_cmd_stamp = stamp if stamp > 0.0 else None
        self._send(self.law.step(self.joints.q, a, dt))

    def _send(self, cmd) -> None:
        self.cmd_pub.publish(Float64MultiArray(data=[float(v) for v in cmd.joint_velocity]))
        now = now_seconds(self)
        if cmd.limited != self._limited or (
            cmd.limited and now - self._last_report >= REPORT_PERIOD
        ):
            self._report(cmd, now)
        self._limited = cmd.limited

    def _report(self, cmd, now: float) -> None:
        self._last_report = now
        values = {
            "velocity_limited": cmd.velocity_limited,
            "acceleration_limited": cmd.acceleration_limited,
        }
        if cmd.limited:
            which = " and ".join(
                w
                for w, on in (
                    ("velocity", cmd.velocity_limited),
                    ("acceleration", cmd.acceleration_limited),
                )
                if on
            )
            message = f"joint {which} limits bind: the gripper moves slower than commanded"
            self._limit_status = Status(WARN, message, values)
            self.get_logger().warn(message)
        else:
            self._limit_status = Status(OK, "within joint limits", values)
        self.diagnostics.publish()  # at once on a change, besides the 1 Hz report


def main(args=None) -> int:
    return run_node(ArmControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

"""Supervisor: the regrasp state machine (regrasp_control.core) behind a ROS face.

Every /regrasp/gripper_state message (one per control period, from the arm controller) is one
control step with the newest /regrasp/object_state (from the tracker, at the camera's rate): it
publishes the gripper's vertical acceleration command (/regrasp/gripper_accel_cmd), the normal force
command (/regrasp/normal_force_cmd) and what it decided (/regrasp/status). Between goals it holds
the bar (the state machine's safe hold). It serves the Regrasp action on /regrasp/regrasp: a goal
outside [0, L] or not finite is aborted at once with the reason in the result (an action server's
plain rejection cannot carry one); a cancel ends in a hold.

Faults end in a safe hold and an aborted goal with the reason: tracking invalid or stale (the
state machine's supervision.tracking_timeout), object states out of order or from the future,
non-finite inputs (all in the state machine), and a silent arm controller (no gripper state for
`gripper_state_timeout`; then only the clamp can be commanded, and it is).
"""
from __future__ import annotations

import math

from geometry_msgs.msg import AccelStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node
from rclpy.time import Time

from regrasp_common import qos, topics
from regrasp_common.config import ConfigError
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_config
from regrasp_control.core import (PRESETS, ControllerParams, Measurement, Phase, RegraspController,
                                  controller_options)
from regrasp_interfaces.action import Regrasp
from regrasp_interfaces.msg import GripperState, NormalForceCommand, ObjectState, SupervisorStatus

NODE_NAME = "supervisor"
CONFIG_SECTIONS = ("bar", "friction", "task", "energy", "catch", "clqr", "gripper", "loop",
                   "supervision", "controller")
WORLD_FRAME = "world"


def stamp_seconds(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


class SupervisorNode(Node):
    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.cfg = declare_config(self, CONFIG_SECTIONS)
        variant_default = self.cfg.controller.variant if self.cfg.controller is not None else "regrasp"
        variant = self.declare_parameter(
            "controller_variant", variant_default,
            ParameterDescriptor(description="Controller: " + ", ".join(PRESETS)
                                + " (default: controller.variant of the config)")).value
        self.gripper_state_timeout = self.declare_parameter(
            "gripper_state_timeout", 0.05,
            ParameterDescriptor(description="No gripper state for this long: the arm controller is "
                                            "taken as dead, the goal aborts and the jaws clamp [s]",
                                floating_point_range=[FloatingPointRange(from_value=1e-3, to_value=10.0)])).value
        try:
            self.controller = RegraspController(ControllerParams.from_config(self.cfg),
                                                controller_options(variant))
        except ValueError as exc:
            raise ConfigError(str(exc)) from exc
        self.object_state: ObjectState | None = None
        self.last_gripper_t = -math.inf
        self.last_command = None
        self.goal_handle = None
        self.goal_future = None
        self._goal_serial = 0

        self.accel_pub = self.create_publisher(AccelStamped, topics.GRIPPER_ACCEL_CMD, qos.CONTROL)
        self.force_pub = self.create_publisher(NormalForceCommand, topics.NORMAL_FORCE_CMD, qos.CONTROL)
        self.status_pub = self.create_publisher(SupervisorStatus, topics.SUPERVISOR_STATUS, qos.CONTROL)
        self.create_subscription(ObjectState, topics.OBJECT_STATE, self.on_object_state, qos.CONTROL)
        self.create_subscription(GripperState, topics.GRIPPER_STATE, self.on_gripper_state, qos.CONTROL)
        self.action_server = ActionServer(self, Regrasp, topics.REGRASP_ACTION, self.execute,
                                          goal_callback=self.on_goal, cancel_callback=self.on_cancel)
        self.watchdog = self.create_timer(self.gripper_state_timeout, self.on_watchdog)
        self.get_logger().info(f"controller '{variant}', cLQR gains K = ({self.controller.gains[0]:.2f}, "
                               f"{self.controller.gains[1]:.2f})")

    # ---- inputs ------------------------------------------------------------------------------
    def on_object_state(self, msg: ObjectState) -> None:
        # Kept as it comes: an out-of-order or non-finite one reaches the state machine, which aborts.
        self.object_state = msg

    def _measurement(self, msg: GripperState) -> Measurement:
        t = stamp_seconds(msg.header.stamp)
        o = self.object_state
        if o is None:
            return Measurement(t=t, gripper_height=msg.height, gripper_velocity=msg.velocity,
                               y=math.nan, y_dot=math.nan, object_stamp=-math.inf, object_valid=False)
        return Measurement(t=t, gripper_height=msg.height, gripper_velocity=msg.velocity, y=o.y,
                           y_dot=o.y_dot, object_stamp=stamp_seconds(o.header.stamp), object_valid=o.valid)

    def on_gripper_state(self, msg: GripperState) -> None:
        m = self._measurement(msg)
        if not msg.valid:
            m = Measurement(t=m.t, gripper_height=math.nan, gripper_velocity=math.nan, y=m.y,
                            y_dot=m.y_dot, object_stamp=m.object_stamp, object_valid=m.object_valid)
            if not self.controller.active:  # before the arm controller is ready: just hold
                self._publish(self.controller.safe_hold_command(None, msg.reason or "gripper state invalid"),
                              msg.header.stamp, m)
                return
        self.last_gripper_t = self._now()
        cmd = self.controller.step(m)
        self._publish(cmd, msg.header.stamp, m)
        self._update_goal(m)

    def on_watchdog(self) -> None:
        if self.last_gripper_t == -math.inf:
            return
        silent = self._now() - self.last_gripper_t
        if silent <= self.gripper_state_timeout:
            return
        if self.controller.active:
            self.controller.abort(f"no gripper state for {silent:.3f} s > gripper_state_timeout "
                                  f"{self.gripper_state_timeout} s: arm controller dead?")
            self.get_logger().error(self.controller._abort_request or "arm controller silent")
            # The state machine takes the abort at its next step; without steps, end it here.
            self.controller.step(Measurement(t=self._last_step_t(), gripper_height=0.0, gripper_velocity=0.0,
                                             y=math.nan, y_dot=math.nan, object_stamp=-math.inf,
                                             object_valid=False))
            self._update_goal(None)
        # The arm cannot be reached; the jaws can: keep the bar clamped.
        cmd = self.controller.safe_hold_command(None, "arm controller silent")
        stamp = self.get_clock().now().to_msg()
        self.force_pub.publish(NormalForceCommand(header=self._header(stamp), normal_force=cmd.normal_force))

    def _last_step_t(self) -> float:
        t = self.controller._last_t
        return t if math.isfinite(t) else 0.0

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # ---- outputs -----------------------------------------------------------------------------
    def _header(self, stamp):
        from std_msgs.msg import Header
        return Header(stamp=stamp, frame_id=WORLD_FRAME)

    def _publish(self, cmd, stamp, m: Measurement) -> None:
        self.last_command = cmd
        header = self._header(stamp)
        accel = AccelStamped(header=header)
        accel.accel.linear.z = float(cmd.accel)
        self.accel_pub.publish(accel)
        self.force_pub.publish(NormalForceCommand(header=header, normal_force=float(cmd.normal_force)))
        phase = self.controller.phase
        self.status_pub.publish(SupervisorStatus(
            header=header, phase=int(phase), phase_name=phase.name.lower(), energy=float(cmd.energy),
            goal_energy=float(cmd.goal_energy), y=float(m.y), y_dot=float(m.y_dot),
            y_goal=float(self.controller.y_goal), gripper_height=float(m.gripper_height),
            gripper_velocity=float(m.gripper_velocity), accel_cmd=float(cmd.accel),
            friction_force_cmd=float(cmd.friction_force), normal_force_cmd=float(cmd.normal_force),
            clipped=bool(cmd.clipped), reason=cmd.reason))

    # ---- the Regrasp action ------------------------------------------------------------------
    def on_goal(self, goal: Regrasp.Goal) -> GoalResponse:
        # Accepted even when bad, so that `execute` can abort it with the reason in the result.
        return GoalResponse.ACCEPT

    def on_cancel(self, goal_handle) -> CancelResponse:
        return CancelResponse.ACCEPT

    def _update_goal(self, m: Measurement | None) -> None:
        gh = self.goal_handle
        if gh is None:
            return
        if m is not None and self.controller.phase not in (Phase.DONE, Phase.ABORT):
            fb = Regrasp.Feedback(phase=self.controller.phase.name.lower(),
                                  y=float(m.y), y_dot=float(m.y_dot))
            gh.publish_feedback(fb)
        if gh.is_cancel_requested and self.controller.active:
            self.controller.cancel()
        out = self.controller.outcome
        if out is not None and self.goal_future is not None and not self.goal_future.done():
            self.goal_future.set_result(out)

    async def execute(self, goal_handle):
        goal = goal_handle.request
        offset = None if (not math.isfinite(goal.offset) or goal.offset < 0.0) else goal.offset
        why = self.controller.check_goal(goal.y_goal, offset)
        if not why and self.goal_handle is not None:
            why = "another regrasp goal is running"
        if why:
            self.get_logger().error(f"Regrasp goal refused: {why}")
            goal_handle.abort()
            return Regrasp.Result(y_final=math.nan, error=math.nan, success=False, reason=why)
        from rclpy.task import Future
        self.controller.start(goal.y_goal, offset)
        self.goal_handle = goal_handle
        self.goal_future = Future()
        self.get_logger().info(f"Regrasp goal accepted: y_d = {goal.y_goal} m"
                               + (f", lambda = {offset} m" if offset is not None else ""))
        try:
            outcome = await self.goal_future
        finally:
            self.goal_handle = None
            self.goal_future = None
        result = Regrasp.Result(y_final=float(outcome.y), error=float(outcome.y - goal.y_goal),
                                success=bool(outcome.success), reason="" if outcome.success else outcome.reason)
        if outcome.success:
            goal_handle.succeed()
        elif goal_handle.is_cancel_requested:
            goal_handle.canceled()
        else:
            goal_handle.abort()
        self.get_logger().info(f"Regrasp {'done' if outcome.success else 'failed'}: {outcome.reason}")
        return result


def main(args=None):
    return run_node(lambda: SupervisorNode(), args)


if __name__ == "__main__":
    main()

"""The supervisor's Regrasp action: goals in, feedback and results out, the regrasp itself run by
the state machine in the supervisor's control steps.

A goal is accepted even when bad, so that it can be aborted with the reason in its result (an
action server's plain rejection cannot carry one). It is a deferred goal (rclpy's
handle_accepted_callback): executed, with its result, once the outcome is known. An execute
callback awaiting a Future would busy-spin the executor for the length of the regrasp (rclpy 7
re-queues a pending task at once: ros2/rclpy#1405), a whole core in real time. The goal's status
reads ACCEPTED while the regrasp runs.
"""

from __future__ import annotations

import math
import time

from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node

from regrasp_common import topics
from regrasp_common.throttle import Throttle
from regrasp_control.core import Measurement, Phase, RegraspController
from regrasp_interfaces.action import Regrasp

# The feedback goes out at most this often (wall time); a new phase at once.
FEEDBACK_MAX_RATE_HZ = 50.0


class RegraspAction:
    """The action server on /regrasp/regrasp for `controller`, on `node`."""

    def __init__(self, node: Node, controller: RegraspController):
        self.node = node
        self.controller = controller
        self.goal_handle = None  # the goal whose regrasp runs
        self.feedback_throttle = Throttle(FEEDBACK_MAX_RATE_HZ)
        self._feedback_phase: Phase | None = None
        self.server = ActionServer(
            node,
            Regrasp,
            topics.REGRASP_ACTION,
            self._no_outcome,
            goal_callback=self.on_goal,
            cancel_callback=self.on_cancel,
            handle_accepted_callback=self.on_accepted,
        )

    def destroy(self) -> None:
        self.server.destroy()

    def on_goal(self, goal: Regrasp.Goal) -> GoalResponse:
        return GoalResponse.ACCEPT  # even a bad one: see the module's docstring

    def on_cancel(self, goal_handle) -> CancelResponse:
        return CancelResponse.ACCEPT

    def on_accepted(self, goal_handle) -> None:
        goal = goal_handle.request
        offset = None if (not math.isfinite(goal.offset) or goal.offset < 0.0) else goal.offset
        why = self.controller.check_goal(goal.y_goal, offset)  # regrasp_common.goal's rule
        if not why and self.goal_handle is not None:
            why = "another regrasp goal is running"
        if why:
            self.node.get_logger().error(f"Regrasp goal refused: {why}")
            goal_handle.execute(lambda handle, why=why: self._refuse_goal(handle, why))
            return
        self.controller.start(goal.y_goal, offset)
        self.goal_handle = goal_handle
        self.node.get_logger().info(
            f"Regrasp goal accepted: y_d = {goal.y_goal} m"
            + (f", lambda = {offset} m" if offset is not None else "")
        )

    def update(self, m: Measurement | None) -> None:
        """After a control step: the feedback, a cancel asked for, the result once there is an
        outcome."""
        gh = self.goal_handle
        if gh is None:
            return
        phase = self.controller.phase
        if m is not None and phase not in (Phase.DONE, Phase.ABORT):
            # at most FEEDBACK_MAX_RATE_HZ (wall time), and at once on a new phase
            new_phase = phase != self._feedback_phase
            if self.feedback_throttle.ready(time.monotonic(), force=new_phase):
                self._feedback_phase = phase
                fb = Regrasp.Feedback(phase=phase.name.lower(), y=float(m.y), y_dot=float(m.y_dot))
                gh.publish_feedback(fb)
        if gh.is_cancel_requested and self.controller.active:
            self.controller.cancel()
        out = self.controller.outcome
        if out is not None:
            self.goal_handle = None
            gh.execute(lambda handle, out=out: self._finish_goal(handle, out))

    @staticmethod
    def _refuse_goal(goal_handle, why: str):
        goal_handle.abort()
        return Regrasp.Result(y_final=math.nan, error=math.nan, success=False, reason=why)

    def _no_outcome(self, goal_handle):
        # every goal is executed with its own callback (on_accepted, update)
        return self._refuse_goal(goal_handle, "executed without an outcome")

    def _finish_goal(self, goal_handle, outcome):
        goal = goal_handle.request
        result = Regrasp.Result(
            y_final=float(outcome.y),
            error=float(outcome.y - goal.y_goal),
            success=bool(outcome.success),
            reason="" if outcome.success else outcome.reason,
        )
        if outcome.success:
            goal_handle.succeed()
        elif goal_handle.is_cancel_requested:
            goal_handle.canceled()
        else:
            goal_handle.abort()
        self.node.get_logger().info(
            f"Regrasp {'done' if outcome.success else 'failed'}: {outcome.reason}"
        )
        return result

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
`gripper_state_timeout`; then only the clamp can be commanded, and it is). The watchdog ticks every
control period of the node's clock (sim time in simulation): while the arm controller is late it
repeats the last normal force command, after the timeout it sends the clamp and the status, so the
jaws' command stream, and with it a lockstep simulator's clock, never stops with the arm controller.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, replace

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import AccelStamped
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node
from std_msgs.msg import Header

from regrasp_common import qos, topics
from regrasp_common.config import ConfigError
from regrasp_common.diagnostics import ERROR, OK, NodeDiagnostics, Status
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_config, declare_parameters
from regrasp_common.sections.control import expected_object_age
from regrasp_common.spec import spec
from regrasp_common.stamps import now_seconds, stamp_seconds, wall_stamp
from regrasp_common.throttle import Repeats, Throttle
from regrasp_control.core import (
    PRESETS,
    ControllerParams,
    Measurement,
    Phase,
    RegraspController,
    controller_options,
)
from regrasp_control.core.input_faults import (
    CLOCK_SKEW_S,
    FUTURE,
    PAIRING_SLACK_S,
    object_input_fault,
)
from regrasp_control.core.messages import blind_measurement
from regrasp_control.core.state_machine import replace_options
from regrasp_control.core.watchdog import ON_TIME_PERIODS, Silence, SilenceWatchdog
from regrasp_interfaces.action import Regrasp
from regrasp_interfaces.msg import (
    GripperDriverStatus,
    GripperState,
    NormalForceCommand,
    ObjectState,
    SupervisorStatus,
)

NODE_NAME = "supervisor"
CONFIG_SECTIONS = (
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
    "camera",
)
WORLD_FRAME = "world"
# The Regrasp action's feedback goes out at most this often (wall time); a new phase at once.
FEEDBACK_MAX_RATE_HZ = 50.0
# Slack on the camera schedule's oldest object state before a control step counts it as stale (s).
STALE_SLACK_S = 5e-4
# Object states kept to pair a gripper state with the newest one not newer than it: the camera and
# the arm are separate streams, so on a wall clock an image can arrive before the gripper state of
# an earlier period (a few periods' worth is plenty; older ones are stale anyway).
OBJECT_HISTORY = 16
# Repeated per-period events (skipped gripper states) are reported at most this often, counted.
REPORT_PERIOD_S = 1.0
ZERO_TIME = TimeMsg()


def object_state_fault(
    msg: ObjectState, previous: ObjectState | None, now: float = math.inf
) -> str:
    """Why this object state is a fault on its own as it arrives (empty when it is not): the
    state machine's check (core/input_faults.py) against the one it follows and the node's clock
    `now` (s)."""
    t = stamp_seconds(msg.header.stamp)
    return object_input_fault(
        msg.valid,
        msg.y,
        msg.y_dot,
        t,
        stamp_seconds(previous.header.stamp) if previous is not None else -math.inf,
        now=now if now > 0.0 else math.inf,
        slack=CLOCK_SKEW_S,
        now_is="the clock: the tracker's (camera's) clock is wrong",
    )


def _timeout(description: str):
    return spec(description, unit="s", lo=1e-3, hi=10.0, default=0.05)


@dataclass(frozen=True)
class SupervisorParameters:
    """The node's own parameters (the rest is the params file's sections, CONFIG_SECTIONS)."""

    controller_variant: str = spec(
        "Controller variant; empty: controller.variant of the config",
        default="",
        choices=("", *PRESETS),
    )
    gripper_driver_timeout: float = _timeout(
        "No gripper driver status for this long (once one came) while a regrasp runs: the "
        "gripper driver is taken as dead and the goal aborts; the jaws keep their last clamp"
    )
    gripper_state_timeout: float = _timeout(
        "No gripper state for this long: the arm controller is taken as dead, the goal aborts "
        "and the jaws clamp"
    )
    compensate_toss_loss: str = spec(
        "Override the variant's toss-loss compensation (raise E'_d by the gripper's travel while "
        "braking and f_min in flight): 'true', 'false', or empty for the variant's own",
        default="",
        choices=("", "true", "false"),
    )


class SupervisorNode(Node):
    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.cfg = declare_config(self, CONFIG_SECTIONS)
        variant_default = (
            self.cfg.controller.variant if self.cfg.controller is not None else "regrasp"
        )
        own = declare_parameters(self, SupervisorParameters)
        self.driver_status_timeout = own.gripper_driver_timeout
        self.gripper_state_timeout = own.gripper_state_timeout
        variant = own.controller_variant or variant_default
        compensate = own.compensate_toss_loss
        try:
            options = controller_options(variant)
            if compensate:
                options = replace_options(options, compensate_toss_loss=compensate == "true")
            self.controller = RegraspController(ControllerParams.from_config(self.cfg), options)
        except ValueError as exc:
            raise ConfigError(str(exc)) from exc
        self.object_state: ObjectState | None = None  # the newest one
        self._object_states: deque[ObjectState] = deque(maxlen=OBJECT_HISTORY)
        self._used_object_stamp = -math.inf  # the object state the last step used
        self._last_step_stamp = -math.inf  # the gripper state of the last step
        self.skipped = Repeats(REPORT_PERIOD_S)  # gripper states that were no step
        self.last_driver_t = -math.inf
        self.last_command = None
        self._last_force_stamp = None  # header stamp of the last command's step
        self.goal_handle = None

        self.accel_pub = self.create_publisher(AccelStamped, topics.GRIPPER_ACCEL_CMD, qos.CONTROL)
        self.force_pub = self.create_publisher(
            NormalForceCommand, topics.NORMAL_FORCE_CMD, qos.CONTROL
        )
        self.status_pub = self.create_publisher(
            SupervisorStatus, topics.SUPERVISOR_STATUS, qos.CONTROL
        )
        self.create_subscription(
            ObjectState, topics.OBJECT_STATE, self.on_object_state, qos.CONTROL
        )
        self.create_subscription(
            GripperState, topics.GRIPPER_STATE, self.on_gripper_state, qos.CONTROL
        )
        self.create_subscription(
            GripperDriverStatus, topics.GRIPPER_DRIVER_STATUS, self.on_driver_status, qos.CONTROL
        )
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self.on_diagnostics, 10)
        # A deferred goal (rclpy's handle_accepted_callback): accepted, the regrasp runs in the
        # control steps, and the goal is executed, with its result, once the outcome is known.
        # An execute callback awaiting a Future would busy-spin this executor for the length of
        # the regrasp (rclpy 7 re-queues a pending task at once: ros2/rclpy#1405), a whole core
        # in real time. The goal's status reads ACCEPTED while the regrasp runs.
        self.action_server = ActionServer(
            self,
            Regrasp,
            topics.REGRASP_ACTION,
            self._no_outcome,
            goal_callback=self.on_goal,
            cancel_callback=self.on_cancel,
            handle_accepted_callback=self.on_accepted,
        )
        self.control_period = self.controller.p.control_period
        # An object state older than this at a control step came late or a frame was lost.
        self.stale_age = expected_object_age(self.cfg.loop, self.cfg.camera) + STALE_SLACK_S
        # In simulation's lockstep the watchdog's force commands keep the simulator's clock going
        # when the arm controller is dead, so it ticks every period; on the wall clock nothing waits
        # for it and it ticks only as often as it can act (a gripper state is late after
        # ON_TIME_PERIODS), a callback less per period.
        self._sim_time = bool(self.get_parameter("use_sim_time").value)
        self.silence = SilenceWatchdog(self.control_period, self.gripper_state_timeout)
        self.watchdog = self.create_timer(
            self.control_period * (1.0 if self._sim_time else ON_TIME_PERIODS), self.on_watchdog
        )
        self.feedback_throttle = Throttle(FEEDBACK_MAX_RATE_HZ)
        self._feedback_phase = None
        self.diagnostics = NodeDiagnostics(self)
        self.diagnostics.add("regrasp", self.status)
        self.get_logger().info(
            f"controller '{variant}', cLQR gains K = ({self.controller.gains[0]:.2f}, "
            f"{self.controller.gains[1]:.2f})"
        )

    # ---- inputs ------------------------------------------------------------------------------
    def destroy_node(self):
        # rclpy's destroy_node leaves actions be, and a live action server keeps the node, with
        # its topics, on the domain after its context is shut down.
        self.action_server.destroy()
        return super().destroy_node()

    def on_object_state(self, msg: ObjectState) -> None:
        # Kept as it comes: an out-of-order or non-finite one reaches the state machine, which
        # aborts. Checked here as well, because the newest one may replace it before the next
        # control step.
        why = object_state_fault(msg, self.object_state, now_seconds(self))
        if why.startswith(FUTURE):
            # Not kept: every gripper state would look late next to it (and the arm controller
            # would be blamed for the silence that follows).
            self.get_logger().error(f"bad object state: {why}", throttle_duration_sec=1.0)
            if self.controller.active:
                self.controller.abort(why)
            return
        if why:
            self.get_logger().error(f"bad object state: {why}", throttle_duration_sec=1.0)
            if self.controller.active:
                self.controller.abort(why)
            # out of order or non-finite: the next step takes it as it is (the state machine
            # aborts on it), so it replaces the history
            self._object_states.clear()
        self.object_state = msg
        self._object_states.append(msg)

    def _object_state_for(self, t: float) -> ObjectState | None:
        """The newest object state stamped at or before the gripper state's time `t` (the
        measurement pairs two streams by their stamps); the newest one when every kept one is
        newer (the step then judges it)."""
        for o in reversed(self._object_states):
            if stamp_seconds(o.header.stamp) <= t + PAIRING_SLACK_S:
                return o
        return self.object_state

    def _measurement(self, msg: GripperState) -> Measurement:
        t = stamp_seconds(msg.header.stamp)
        age = now_seconds(self) - t
        o = self._object_state_for(t)
        if o is None:
            return replace(blind_measurement(t, msg.height, msg.velocity), age=age)
        return Measurement(
            t=t,
            gripper_height=msg.height,
            gripper_velocity=msg.velocity,
            y=o.y,
            y_dot=o.y_dot,
            object_stamp=stamp_seconds(o.header.stamp),
            object_valid=o.valid,
            age=age,
        )

    def on_gripper_state(self, msg: GripperState) -> None:
        m = self._measurement(msg)
        late = m.t < self._last_step_stamp or (
            m.object_valid
            and (m.object_stamp > m.t + PAIRING_SLACK_S or m.object_stamp < self._used_object_stamp)
        )
        if late:
            # Older than every kept camera image, or than the last step: a late gripper state (the
            # loop is broken, e.g. the arm controller died with it in flight). Not a step; the
            # watchdog judges the silence. Counted, and reported at most once a second.
            if self.skipped.count(time.monotonic()):
                self.get_logger().warn(
                    f"gripper state stamped {m.t:.6f} s is older than the object state "
                    f"({m.object_stamp:.6f} s) or the last step: skipped "
                    f"({self.skipped.since_report} since the last report, "
                    f"{self.skipped.total} in all)"
                )
            return
        self._last_step_stamp = m.t
        if m.object_valid:
            self._used_object_stamp = max(self._used_object_stamp, m.object_stamp)
        if not msg.valid:
            m = Measurement(
                t=m.t,
                gripper_height=math.nan,
                gripper_velocity=math.nan,
                y=m.y,
                y_dot=m.y_dot,
                object_stamp=m.object_stamp,
                object_valid=m.object_valid,
                age=m.age,
            )
            if not self.controller.active:  # before the arm controller is ready: just hold
                self._publish(
                    self.controller.terminal_hold(None, msg.reason or "gripper state invalid"),
                    msg.header.stamp,
                    m,
                )
                return
        # Silence is measured from the stamp (the measurement's time), not from when it arrived: in
        # lockstep the clock can be taken ahead of the message that belongs to the same period.
        self.silence.heard(m.t)
        age = m.age
        if age > self.gripper_state_timeout and self.controller.active:
            # It came, but too late to act on: the graph does not keep its deadlines (on a wall
            # clock: the host cannot keep up). Acting on it would steer by an old state.
            self.controller.abort(
                f"gripper state {age:.3f} s old on arrival > gripper_state_timeout "
                f"{self.gripper_state_timeout} s: the control loop misses its deadlines"
            )
        cmd = self.controller.step(m)
        self._publish(cmd, msg.header.stamp, m)
        self._update_goal(m)

    def on_driver_status(self, msg: GripperDriverStatus) -> None:
        t = stamp_seconds(msg.header.stamp)
        if math.isfinite(t):
            self.last_driver_t = max(self.last_driver_t, t)

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        """A gripper hardware fault (the Dynamixel driver's ERROR: bus silent, CRC, hardware error,
        port gone) aborts a running regrasp into the hold, with the hardware's message as reason."""
        for st in msg.status:
            if st.name != self.diagnostics.qualified(topics.GRIPPER_HARDWARE_DIAGNOSTIC):
                continue
            # the bus-health gate (issue #28): no toss released over a bus that may not last it
            kv = {v.key: v.value for v in st.values}
            ready = kv.get(topics.FLIGHT_READY_KEY, "true") != "false"
            self.controller.set_flight_veto(
                "" if ready else kv.get(topics.FLIGHT_READY_REASON_KEY) or st.message
            )
            if st.level == DiagnosticStatus.ERROR and self.controller.active:
                reason = f"gripper hardware fault: {st.message}"
                self.get_logger().error(reason + " Aborting the regrasp")
                self.controller.abort(reason)

    def _check_driver(self) -> None:
        """Abort the regrasp into the hold when the gripper driver's status went stale."""
        if self.last_driver_t == -math.inf or not self.controller.active:
            return
        silent = now_seconds(self) - self.last_driver_t
        if silent > self.driver_status_timeout:
            reason = (
                f"no gripper driver status for {silent:.3f} s > gripper_driver_timeout "
                f"{self.driver_status_timeout} s: gripper driver dead? (the jaws keep their last "
                "clamp)"
            )
            self.get_logger().error(reason + " Aborting the regrasp")
            self.controller.abort(reason)

    def on_watchdog(self) -> None:
        self._check_driver()
        verdict = self.silence.check(now_seconds(self))
        if verdict.silence in (Silence.NEVER_HEARD, Silence.ON_TIME):
            return
        stamp = self.get_clock().now().to_msg()
        if verdict.silence == Silence.LATE:
            # Late, not yet dead: the last force again, with the stamp of the step it came from
            # (it is that command, not a newer one; the gripper driver would hold it anyway). Once
            # an abort waits for the next step it is raised to the hold, a new command: the last
            # force may be the slide's f_min.
            if self.last_command is not None:
                force = float(self.last_command.normal_force)
                at = self._last_force_stamp or stamp
                if self.controller.abort_pending or self.controller.phase == Phase.ABORT:
                    hold = float(self.controller.terminal_hold(None).normal_force)
                    if hold > force:
                        force, at = hold, stamp
                self.force_pub.publish(
                    NormalForceCommand(header=self._header(at), normal_force=force)
                )
            return
        reason = verdict.reason
        if verdict.report:
            self.get_logger().error(
                reason
                + (
                    " Aborting the regrasp, jaws clamped"
                    if self.controller.active
                    else " Jaws clamped"
                )
            )
        if self.controller.active:
            self.controller.abort(reason)
            # The state machine takes the abort at its next step; without steps, end it here with a
            # step that carries no object state (finite gripper values: a non-finite one would be a
            # fault of its own and would name itself instead).
            self.controller.step(blind_measurement(self._last_step_t(), 0.0, 0.0))
            self._update_goal(None)
        # The arm cannot be reached; the jaws can: keep the bar clamped, and say so.
        cmd = self.controller.terminal_hold(
            None, self.controller.reason if self.controller.phase == Phase.ABORT else reason
        )
        blind = blind_measurement(now_seconds(self), math.nan, math.nan)
        self.last_command, self._last_force_stamp = cmd, stamp
        header = self._header(stamp)
        self.force_pub.publish(
            NormalForceCommand(header=header, normal_force=float(cmd.normal_force))
        )
        self._publish_status(cmd, header, blind)

    def _step_time(self, stamp):
        """When this control step ran, on the clock the loop runs on: in simulation (sim time) the
        simulator's period the step belongs to (its measurement's stamp: a lockstep loop runs on
        those, and the node's /clock lags or leads them by a period); on the wall clock the node's
        clock at the step, jitter and all."""
        return stamp if self._sim_time else self.get_clock().now().to_msg()

    def _last_step_t(self) -> float:
        t = self.controller.last_time
        return t if math.isfinite(t) else 0.0

    # ---- outputs -----------------------------------------------------------------------------
    def _header(self, stamp):
        return Header(stamp=stamp, frame_id=WORLD_FRAME)

    def _publish(self, cmd, stamp, m: Measurement) -> None:
        self.last_command = cmd
        self._last_force_stamp = stamp
        header = self._header(stamp)
        accel = AccelStamped(header=header)
        accel.accel.linear.z = float(cmd.accel)
        self.accel_pub.publish(accel)
        force = NormalForceCommand(header=header, normal_force=float(cmd.normal_force))
        o = self._object_state_for(m.t) if math.isfinite(m.t) else self.object_state
        if o is not None:  # the latency chain: from the image's exposure and its arrival
            force.exposure = o.header.stamp
            force.image_received = o.received
        force.published = wall_stamp()
        self.force_pub.publish(force)
        self._publish_status(cmd, header, m)

    def _publish_status(self, cmd, header, m: Measurement) -> None:
        phase = self.controller.phase
        age = m.t - m.object_stamp
        self.status_pub.publish(
            SupervisorStatus(
                header=header,
                phase=int(phase),
                phase_name=phase.name.lower(),
                energy=float(cmd.energy),
                goal_energy=float(cmd.goal_energy),
                y=float(m.y),
                y_dot=float(m.y_dot),
                y_goal=float(self.controller.y_goal),
                gripper_height=float(m.gripper_height),
                gripper_velocity=float(m.gripper_velocity),
                accel_cmd=float(cmd.accel),
                friction_force_cmd=float(cmd.friction_force),
                normal_force_cmd=float(cmd.normal_force),
                clipped=bool(cmd.clipped),
                reason=cmd.reason,
                **self._recovery_fields(),
                step_time=self._step_time(header.stamp),
                object_age=float(age) if math.isfinite(age) else math.nan,
                object_stale=bool(math.isfinite(age) and age > self.stale_age),
            )
        )

    def status(self) -> Status:
        """ERROR after an abort (the safe hold), OK otherwise; phase, goal and last reason."""
        c = self.controller
        cmd = self.last_command
        values = {
            "phase": c.phase.name.lower(),
            "goal_active": self.goal_handle is not None,
            "y_goal_m": float(c.y_goal),
            "reason": cmd.reason if cmd is not None else "",
            "skipped_gripper_states": self.skipped.total,
        }
        if c.phase == Phase.ABORT:
            return Status(ERROR, f"aborted, holding: {values['reason']}", values)
        return Status(OK, values["phase"], values)

    def _recovery_fields(self) -> dict:
        """The toss under way and the online nu/m, mu/m estimates (NaN while unknown)."""
        c = self.controller
        nu, mu = c.nu_over_m, c.mu_over_m
        return {
            "toss": min(len(c.tosses), 255),
            "nu_over_m": float(nu.value) if nu.known else math.nan,
            "nu_over_m_sigma": float(nu.sigma) if nu.known else math.nan,
            "mu_over_m": float(mu.value) if mu.known else math.nan,
            "mu_over_m_sigma": float(mu.sigma) if mu.known else math.nan,
        }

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

    def on_accepted(self, goal_handle) -> None:
        goal = goal_handle.request
        offset = None if (not math.isfinite(goal.offset) or goal.offset < 0.0) else goal.offset
        why = self.controller.check_goal(goal.y_goal, offset)  # regrasp_common.goal's rule
        if not why and self.goal_handle is not None:
            why = "another regrasp goal is running"
        if why:
            self.get_logger().error(f"Regrasp goal refused: {why}")
            goal_handle.execute(lambda handle, why=why: self._refuse_goal(handle, why))
            return
        self.controller.start(goal.y_goal, offset)
        self.goal_handle = goal_handle
        self.get_logger().info(
            f"Regrasp goal accepted: y_d = {goal.y_goal} m"
            + (f", lambda = {offset} m" if offset is not None else "")
        )

    @staticmethod
    def _refuse_goal(goal_handle, why: str):
        goal_handle.abort()
        return Regrasp.Result(y_final=math.nan, error=math.nan, success=False, reason=why)

    def _no_outcome(self, goal_handle):
        # every goal is executed with its own callback (on_accepted, _update_goal)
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
        self.get_logger().info(
            f"Regrasp {'done' if outcome.success else 'failed'}: {outcome.reason}"
        )
        return result


def main(args=None) -> int:
    return run_node(SupervisorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

"""Supervisor: the regrasp state machine (regrasp_control.core) behind a ROS face.

Every /regrasp/gripper_state message (one per control period, from the arm controller) is one
control step with the newest /regrasp/object_state (from the tracker, at the camera's rate): it
publishes the gripper's vertical acceleration command (/regrasp/gripper_accel_cmd), the normal force
command (/regrasp/normal_force_cmd) and what it decided (/regrasp/status). Between goals it holds
the bar (the state machine's safe hold). It serves the Regrasp action on /regrasp/regrasp
(regrasp_action.py): a goal outside [0, L] or not finite is aborted at once with the reason in the
result; a cancel ends in a hold. The pairing of the two streams is object_states.py's, the status
message supervisor_status.py's.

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
from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import AccelStamped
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
from regrasp_common.throttle import Repeats
from regrasp_control.core import (
    PRESETS,
    ControllerParams,
    Measurement,
    Phase,
    RegraspController,
    controller_options,
)
from regrasp_control.core.input_faults import (
    FUTURE,
)
from regrasp_control.core.messages import blind_measurement
from regrasp_control.core.state_machine import replace_options
from regrasp_control.core.watchdog import ON_TIME_PERIODS, Silence, SilenceWatchdog
from regrasp_control.object_states import ObjectStates, object_state_fault
from regrasp_control.regrasp_action import RegraspAction
from regrasp_control.supervisor_status import status_message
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
# Slack on the camera schedule's oldest object state before a control step counts it as stale (s).
STALE_SLACK_S = 5e-4
# Repeated per-period events (skipped gripper states) are reported at most this often, counted.
REPORT_PERIOD_S = 1.0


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


def make_controller(cfg, own: SupervisorParameters) -> RegraspController:
    """The state machine of the config's model and the variant the parameters name (the config's
    controller.variant when they name none); a bad one is a ConfigError."""
    variant = own.controller_variant or (
        cfg.controller.variant if cfg.controller is not None else "regrasp"
    )
    try:
        options = controller_options(variant)
        if own.compensate_toss_loss:
            options = replace_options(
                options, compensate_toss_loss=own.compensate_toss_loss == "true"
            )
        return RegraspController(ControllerParams.from_config(cfg), options)
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc


class SupervisorNode(Node):
    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.cfg = declare_config(self, CONFIG_SECTIONS)
        own = declare_parameters(self, SupervisorParameters)
        self.driver_status_timeout = own.gripper_driver_timeout
        self.gripper_state_timeout = own.gripper_state_timeout
        self.controller = make_controller(self.cfg, own)
        self.object_states = ObjectStates()
        self.skipped = Repeats(REPORT_PERIOD_S)  # gripper states that were no step
        self.last_driver_t = -math.inf
        self.last_command = None
        self._last_force_stamp = None  # header stamp of the last command's step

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
        self.action = RegraspAction(self, self.controller)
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
        self.diagnostics = NodeDiagnostics(self)
        self.diagnostics.add("regrasp", self.status)
        k = self.controller.gains
        self.get_logger().info(
            f"controller '{self.controller.options.name}', cLQR gains K = ({k[0]:.2f}, {k[1]:.2f})"
        )

    # ---- inputs ------------------------------------------------------------------------------
    def destroy_node(self):
        # rclpy's destroy_node leaves actions be, and a live action server keeps the node, with
        # its topics, on the domain after its context is shut down.
        self.action.destroy()
        return super().destroy_node()

    def on_object_state(self, msg: ObjectState) -> None:
        # Kept as it comes: an out-of-order or non-finite one reaches the state machine, which
        # aborts. Checked here as well, because the newest one may replace it before the next
        # control step.
        why = object_state_fault(msg, self.object_states.newest, now_seconds(self))
        if why:
            self.get_logger().error(f"bad object state: {why}", throttle_duration_sec=1.0)
            if self.controller.active:
                self.controller.abort(why)
        if why.startswith(FUTURE):
            # Not kept: every gripper state would look late next to it (and the arm controller
            # would be blamed for the silence that follows).
            return
        self.object_states.keep(msg, faulty=bool(why))

    def on_gripper_state(self, msg: GripperState) -> None:
        m = self.object_states.measurement(msg, now_seconds(self))
        if self.object_states.late(m):
            # Not a step; the watchdog judges the silence. Counted, reported at most once a second.
            if self.skipped.count(time.monotonic()):
                self.get_logger().warn(
                    f"gripper state stamped {m.t:.6f} s is older than the object state "
                    f"({m.object_stamp:.6f} s) or the last step: skipped "
                    f"({self.skipped.since_report} since the last report, "
                    f"{self.skipped.total} in all)"
                )
            return
        self.object_states.stepped(m)
        if not msg.valid and not self.controller.active:
            # before the arm controller is ready: just hold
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
        self.action.update(m)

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
            self.action.update(None)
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
        o = self.object_states.for_time(m.t) if math.isfinite(m.t) else self.object_states.newest
        if o is not None:  # the latency chain: from the image's exposure and its arrival
            force.exposure = o.header.stamp
            force.image_received = o.received
        force.published = wall_stamp()
        self.force_pub.publish(force)
        self._publish_status(cmd, header, m)

    def _publish_status(self, cmd, header, m: Measurement) -> None:
        self.status_pub.publish(
            status_message(
                self.controller, cmd, header, m, self._step_time(header.stamp), self.stale_age
            )
        )

    def status(self) -> Status:
        """ERROR after an abort (the safe hold), OK otherwise; phase, goal and last reason."""
        c = self.controller
        cmd = self.last_command
        values = {
            "phase": c.phase.name.lower(),
            "goal_active": self.action.goal_handle is not None,
            "y_goal_m": float(c.y_goal),
            "reason": cmd.reason if cmd is not None else "",
            "skipped_gripper_states": self.skipped.total,
        }
        if c.phase == Phase.ABORT:
            return Status(ERROR, f"aborted, holding: {values['reason']}", values)
        return Status(OK, values["phase"], values)


def main(args=None) -> int:
    return run_node(SupervisorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

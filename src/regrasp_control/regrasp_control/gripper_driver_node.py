"""Gripper torque driver: the supervisor's normal force f_N -> the efforts of the two jaw joints.

Subscribes /regrasp/normal_force_cmd (NormalForceCommand, f_N total: each jaw presses f_N / 2) and
publishes /gripper_controller/commands ([F_left, F_right], N: each jaw's pad force along its
prismatic joint, positive closes, the joints' effort as an effort controller takes it) and
/regrasp/gripper_driver/status (GripperDriverStatus, with the actuators' torques F * lever_arm, N m)
at most every `status_period` (and at once when the command, the saturation or the hold changes:
nobody needs it at the command rate). The pad forces are clamped to the actuators' torque limit as
a force (jaws.torque_limit / jaws.lever_arm) and `saturated` says so. A command that is not finite
or is negative is refused with a logged error and the last good clamping forces are sent again.
When commands stop for `silence_timeout`, a timer keeps sending the last clamping forces every
`hold_period` with `holding_on_silence` set: the driver never lets go by silence (only an explicit
0 N command opens), and it clamps with at least `safe_force` (default: the params file's
catch.normal_force), since a supervisor that died with the bar in flight or sliding last asked for
too little to hold it.
Before the first command it sends nothing.

Parameters (besides use_sim_time): the params file's `jaws` section (lever_arm [m], torque_limit
[N m]), silence_timeout [s], hold_period [s], safe_force [N], status_period [s].
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from regrasp_common import qos, topics
from regrasp_common.config import ConfigError
from regrasp_common.diagnostics import OK, WARN, NodeDiagnostics, Status
from regrasp_common.jaws import CATCH_FORCE_KEY, least_safe_force
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_key, declare_parameters, declare_section
from regrasp_common.spec import spec
from regrasp_common.stamps import now_seconds
from regrasp_common.throttle import Repeats
from regrasp_control.gripper import ForceHold, JawDrive, JawTorques
from regrasp_interfaces.msg import GripperDriverStatus, NormalForceCommand

NODE_NAME = "gripper_driver"
# Silence of the supervisor taken as its death: 20 control periods at 1 kHz (s). Short, because the
# bar may be in flight with f_min when it dies; a jitter longer than this only clamps for a moment.
SILENCE_TIMEOUT_S = 0.02
# While holding, the forces go out every control period (s): a lockstep simulator steps on them.
HOLD_PERIOD_S = 0.001
# Repeat a saturation warning at most this often (s).
REPORT_PERIOD = 1.0


@dataclass(frozen=True)
class GripperDriverParameters:
    """The node's own parameters (besides the params file's `jaws` and catch.normal_force)."""

    silence_timeout: float = spec(
        "No command for this long: hold the last clamping force",
        unit="s",
        lo=1e-3,
        hi=10.0,
        default=SILENCE_TIMEOUT_S,
    )
    hold_period: float = spec(
        "Period of the jaw forces sent while holding",
        unit="s",
        lo=1e-4,
        hi=1.0,
        default=HOLD_PERIOD_S,
    )
    status_period: float = spec(
        "Longest gap between two driver status messages while nothing changes; 0: every command",
        unit="s",
        lo=0.0,
        hi=1.0,
        default=0.01,
    )
    safe_force: float = spec(
        "Least normal force the jaws keep when the supervisor goes silent; 0: the params file's "
        "catch.normal_force (it must be at least the catch force)",
        unit="N",
        lo=0.0,
        hi=500.0,
        default=0.0,
    )


class GripperDriverNode(Node):
    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self._saturation_reports = Repeats(REPORT_PERIOD)
        jaws = declare_section(self, "jaws")  # the same jaws as the simulator's or the servos'
        lever, limit = jaws.lever_arm, jaws.torque_limit
        own = declare_parameters(self, GripperDriverParameters)
        self.status_period = own.status_period
        self._status_last = -float("inf")
        self._status_key = None
        try:
            safe = least_safe_force(
                own.safe_force, f"{NODE_NAME}.safe_force", declare_key(self, CATCH_FORCE_KEY)
            )
            self.hold = ForceHold(JawDrive(lever, limit), own.silence_timeout, safe)
        except ValueError as exc:
            raise ConfigError(str(exc)) from exc
        if safe == 0.0:
            self.get_logger().warning(
                f"no safe_force and no {CATCH_FORCE_KEY}: the hold on silence keeps the last "
                "force only"
            )
        self._holding = False
        self.command_pub = self.create_publisher(
            Float64MultiArray, topics.GRIPPER_COMMANDS, qos.CONTROL
        )
        self.status_pub = self.create_publisher(
            GripperDriverStatus, topics.GRIPPER_DRIVER_STATUS, qos.CONTROL
        )
        self.create_subscription(
            NormalForceCommand, topics.NORMAL_FORCE_CMD, self.on_command, qos.CONTROL
        )
        self.hold_timer = self.create_timer(own.hold_period, self.on_hold_timer)
        self._last_out: JawTorques | None = None
        self.diagnostics = NodeDiagnostics(self)
        self.diagnostics.add("jaw torques", self.status)
        self.get_logger().info(
            f"lever arm {lever} m, torque limit {limit} N m per jaw (a pad force of "
            f"{self.hold.drive.force_limit:.1f} N): f_N up to "
            f"{self.hold.drive.max_normal_force:.1f} N; on silence at least {safe:.2f} N"
        )

    def on_command(self, msg: NormalForceCommand) -> None:
        now = now_seconds(self)
        try:
            out = self.hold.command(msg.normal_force, now)
        except ValueError as exc:
            held = self.hold.last
            self.get_logger().error(
                f"rejected normal force command: {exc}; "
                + (f"keeping {held.applied_force:.3f} N" if held else "nothing sent yet")
            )
            if held is not None:
                self._publish(held, commanded=msg.normal_force, holding=False)
            return
        if self._holding:
            self.get_logger().info("commands are back: holding ends")
        self._holding = False
        if out.saturated and self._saturation_reports.count(time.monotonic()):
            self.get_logger().warn(
                f"f_N = {out.commanded_force:.3f} N is beyond the actuators: clamped to "
                f"{out.applied_force:.3f} N ({self._saturation_reports.since_report} commands "
                "since the last report)"
            )
        self._publish(out, commanded=out.commanded_force, holding=False)

    def on_hold_timer(self) -> None:
        held = self.hold.held(now_seconds(self))
        if held is None:
            return
        if not self._holding:
            self.get_logger().warn(
                f"no normal force command for {self.hold.timeout} s: holding "
                f"{held.applied_force:.3f} N (never letting go by silence; supervisor dead?)"
            )
        self._holding = True
        self._publish(held, commanded=held.commanded_force, holding=True)

    def status(self) -> Status:
        """WARN while holding on silence or saturated; the newest forces and torques."""
        out = self._last_out
        if out is None:
            return Status(OK, "no normal force command yet")
        values = {
            "commanded_force_n": out.commanded_force,
            "applied_force_n": out.applied_force,
            "jaw_force_n": [round(f, 6) for f in out.forces],
            "jaw_torque_nm": [round(t, 6) for t in out.torques],
            "saturated": out.saturated,
            "holding_on_silence": self._holding,
        }
        if self._holding:
            return Status(WARN, "no command: holding the last clamping force", values)
        if out.saturated:
            return Status(WARN, "force beyond the actuators: clamped", values)
        return Status(OK, "driving the jaws", values)

    def _publish(self, out: JawTorques, commanded: float, holding: bool) -> None:
        self._last_out = out
        self.command_pub.publish(Float64MultiArray(data=[float(f) for f in out.forces]))
        now = self.get_clock().now()
        t = now.nanoseconds * 1e-9
        key = (float(commanded), out.applied_force, bool(out.saturated), holding)
        if not holding and key == self._status_key and t - self._status_last < self.status_period:
            return
        self._status_key, self._status_last = key, t
        status = GripperDriverStatus()
        status.header.stamp = now.to_msg()
        status.commanded_force = float(commanded)
        status.applied_force = out.applied_force
        status.jaw_torque = [float(t) for t in out.torques]
        status.saturated = out.saturated
        status.holding_on_silence = holding
        self.status_pub.publish(status)


def main(args=None) -> int:
    return run_node(GripperDriverNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

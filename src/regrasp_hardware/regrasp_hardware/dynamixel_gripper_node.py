"""DynamixelGripperNode: the two MX-106(2.0) jaws as the simulator's jaws look to the rest of the
graph.

Subscribes /gripper_controller/commands (std_msgs/Float64MultiArray [F_left, F_right], N: the jaw
joints' efforts, each pad's force along its prismatic joint, positive closes; the core turns each
into the servo torque F * jaws.lever_arm and that into Goal Current through the calibration),
publishes sensor_msgs/JointState of the jaw joints on `hardware.joint_states_topic` (position m,
velocity m/s, effort N: the pad force, regrasp_common.jaws) and diagnostics (1 Hz and on a change of
state); the service ~/reset (std_srvs/Trigger) leaves the safe state. The bus work is
GripperDriverCore's. Bus cycles run on a thread of their own at `hardware.cycle_rate` (wall clock,
like the servos' watchdog), so a busy executor does not trip the watchdog; with
`hardware.cycle_on_command` each command also runs a cycle at once (lockstep with the controller)
and the thread only keeps the bus alive when commands pause. One lock serialises the bus.
"""

from __future__ import annotations

import dataclasses
import sys
import threading
import time

from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from regrasp_common import topics
from regrasp_common.config import ConfigError
from regrasp_common.diagnostics import ERROR, OK, STALE, WARN, NodeDiagnostics, Status
from regrasp_common.jaws import CATCH_FORCE_KEY, least_safe_force
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_key, declare_section
from regrasp_common.qos import CONTROL
from regrasp_common.stamps import now_seconds
from regrasp_hardware.dynamixel import bus as dxl_bus
from regrasp_hardware.dynamixel.bus import DynamixelCommError, DynamixelServoError
from regrasp_hardware.dynamixel.gripper import (
    CommandError,
    DriverState,
    GripperDriverCore,
    GripperSettings,
)

# What the safe state does, as the diagnostics (and so the supervisor's reason) say it. The hold
# command is written every cycle, but a write reaches the servos only over a working bus: on a bus
# that died they keep their last goal current (or, with the servos' bus watchdog armed, turn their
# torque off), and in free flight that is the release force f_min, which cannot hold the bar
# (docs/faults.md, "A bus that dies in free flight").
# The bus-health gate's values in the diagnostics (the supervisor reads them: no toss released
# while "flight_ready" is "false").
FLIGHT_READY_KEY = topics.FLIGHT_READY_KEY
FLIGHT_READY_REASON_KEY = topics.FLIGHT_READY_REASON_KEY
SAFE_STATE_TEXT = (
    "safe state (commands refused; the hold command reaches the servos only over a working bus: "
    "a bus lost in free flight leaves them at f_min, which does not hold the bar)"
)


class DynamixelGripperNode(Node):
    def __init__(self, **kwargs):
        super().__init__("dynamixel_gripper", **kwargs)
        self.hw = declare_section(self, "hardware")
        self.jaws = declare_section(self, "jaws")
        dxl_bus.set_packet_latency(self.hw.packet_latency)
        self.hw = self._with_safe_force(self.hw)
        self.core = GripperDriverCore(GripperSettings.from_section(self.hw, self.jaws))
        self.core.on_fault = self._on_fault
        try:
            self.core.start()
        except (DynamixelCommError, DynamixelServoError) as exc:
            self.core.close()
            # a wrong port, id or baud rate: refused at start like any bad setting (exit 2)
            raise ConfigError(
                f"cannot start the gripper with hardware.gripper_port = "
                f"{self.hw.gripper_port!r}, gripper_ids = {list(self.hw.gripper_ids)}, "
                f"gripper_baudrate = {self.hw.gripper_baudrate}: {exc}"
            ) from exc
        self.get_logger().info(
            f"gripper servos {self.hw.gripper_ids} on {self.hw.gripper_port} at "
            f"{self.hw.gripper_baudrate} "
            f"bit/s: current control, limit {self.hw.current_limit} A, watchdog "
            f"{self.hw.bus_watchdog} s"
        )
        self._period = 1.0 / self.hw.cycle_rate
        self._last_cycle = 0.0
        self._last_state = self.core.state
        self._last_ready = self.core.flight_ready()[0]
        self.joint_pub = self.create_publisher(JointState, self.hw.joint_states_topic, CONTROL)
        ids = ",".join(str(i) for i in self.hw.gripper_ids)
        self.diagnostics = NodeDiagnostics(
            self, hardware_id=f"{self.hw.gripper_port} (Dynamixel ids {ids})"
        )
        self.diagnostics.add("servos", self.status, name=topics.GRIPPER_HARDWARE_DIAGNOSTIC)
        self.create_subscription(
            Float64MultiArray, topics.GRIPPER_COMMANDS, self._on_command, CONTROL
        )
        self.create_service(Trigger, "~/reset", self._on_reset)
        self._bus_lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._bus_loop, name="dynamixel-bus", daemon=True)
        self._thread.start()

    def _with_safe_force(self, hw):
        """hardware.safe_force, else the params file's catch.normal_force (at least that)."""
        try:
            safe = least_safe_force(
                hw.safe_force, "hardware.safe_force", declare_key(self, CATCH_FORCE_KEY)
            )
        except ValueError as exc:
            raise ConfigError(str(exc)) from exc
        if safe == 0.0:
            self.get_logger().warning(
                f"no hardware.safe_force and no {CATCH_FORCE_KEY}: on silence and in a fault the "
                "jaws keep the last command only"
            )
        return dataclasses.replace(hw, safe_force=safe)

    def _on_command(self, msg: Float64MultiArray) -> None:
        with self._bus_lock:
            try:
                self.core.set_efforts(list(msg.data), now_seconds(self))
            except CommandError as exc:
                self.get_logger().error(f"jaw command refused: {exc}", throttle_duration_sec=1.0)
                return
            if self.hw.cycle_on_command:
                self._cycle()

    def _bus_loop(self) -> None:
        # The loop itself, or a keepalive when commands drive the cycles. It never dies silently:
        # whatever a cycle raises is a fault (the grip is kept), reported, and the loop goes on.
        while not self._stop.wait(self._period / 4):
            with self._bus_lock:
                if self._stop.is_set():
                    return
                if time.monotonic() - self._last_cycle >= 0.9 * self._period:
                    self._cycle()

    def _cycle(self) -> None:
        """One bus cycle and its publications; the caller holds the bus lock."""
        self._last_cycle = time.monotonic()
        try:
            sample = self.core.cycle(now_seconds(self))
        except Exception as exc:  # not a bus error the core knows: still a fault, never silent
            self.core.enter_fault(f"bus cycle failed: {exc!r}")
            sample = None
        try:
            self._publish_cycle(sample)
        except Exception as exc:  # e.g. the context went away at shutdown
            if not self._stop.is_set():
                self.get_logger().error(f"cannot publish the gripper state: {exc!r}")

    def _publish_cycle(self, sample) -> None:
        if sample is not None:
            js = JointState()
            js.header.stamp = self.get_clock().now().to_msg()
            js.name = list(self.hw.joint_names)
            js.position = list(sample.position)
            js.velocity = list(sample.velocity)
            js.effort = list(sample.effort)
            self.joint_pub.publish(js)
        ready = self.core.flight_ready()[0]
        # at once on a change of state or of flight readiness, besides the 1 Hz report
        if self.core.state is not self._last_state or ready != self._last_ready:
            self._last_state = self.core.state
            self._last_ready = ready
            self.diagnostics.publish()

    def status(self) -> Status:
        """The servos' diagnostics: ERROR in the safe state, WARN holding on silence or after failed
        bus cycles, STALE once closed."""
        c = self.core
        holding = c.holding_on_silence(now_seconds(self))
        if c.state is DriverState.FAULT:
            level, message = ERROR, f"{SAFE_STATE_TEXT}: {c.fault}"
        elif c.state is DriverState.CLOSED:
            level, message = STALE, "closed"
        elif holding or c.comm_failures:
            level = WARN
            message = (
                "holding the last command on silence"
                if holding
                else f"{c.comm_failures} failed bus cycle(s)"
            )
        else:
            level, message = OK, "running"
        ready, why = c.flight_ready()
        if level == OK and not ready:
            level, message = WARN, f"bus not flight-ready, no toss is released: {why}"
        values = {
            FLIGHT_READY_KEY: str(ready).lower(),
            FLIGHT_READY_REASON_KEY: why,
            "state": c.state.value,
            "fault": c.fault,
            "cycles": str(c.cycles),
            "comm_failures": str(c.comm_failures),
            "holding_on_silence": str(holding),
            "command_torque": str(list(c.command)),
        }
        for jaw, i in enumerate(self.hw.gripper_ids):
            values[f"servo_{i}_hardware_error"] = f"0x{c.hardware_errors.get(i, 0):02x}"
            if c.last_sample is not None:
                values[f"servo_{i}_goal_current_a"] = f"{c.last_sample.goal_current[jaw]:.4f}"
                values[f"servo_{i}_present_current_a"] = f"{c.last_sample.current[jaw]:.4f}"
        return Status(level, message, values)

    def _on_fault(self, reason: str) -> None:
        self.get_logger().error(
            f"gripper in the safe state (the hold command, >= {self.hw.safe_force} N, is written "
            f"every cycle, best effort; commands refused): {reason}"
        )

    def _on_reset(self, request, response):
        with self._bus_lock:
            try:
                self.core.reset()
                response.success, response.message = True, "gripper running again"
                self.get_logger().info("gripper reset: running")
            except (DynamixelCommError, DynamixelServoError) as exc:
                response.success, response.message = False, f"reset failed: {exc}"
                self.get_logger().error(response.message)
        return response

    def close(self) -> None:
        """Stop the bus thread, leave the jaws as `hardware.release_on_stop` says (a clamping jaw
        holds by default) and close the port (idempotent)."""
        self._stop.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        with self._bus_lock:
            was_open = self.core.bus is not None
            left = self.core.close()
        if was_open:
            text = f"stopped: {left}"
            if self.context.ok():
                self.get_logger().info(text)
            else:  # after Ctrl-C / SIGTERM the context is down and /rosout cannot take it
                print(f"[{self.get_name()}] {text}", file=sys.stderr, flush=True)


def main(args=None) -> int:
    return run_node(DynamixelGripperNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

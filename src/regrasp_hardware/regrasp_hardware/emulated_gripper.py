"""Bring-up helpers for running the regrasp with the simulator's arm and bar but the jaw commands
routed through the Dynamixel driver and the emulated MX-106 bus (`--hardware-gripper emulated`).

    gripper_driver ─/gripper_controller/commands─▶ DynamixelGripperNode ─pty─▶ EmulatedGripperBus
                          (jaw JointState on /hardware/joint_states)              │ goal current
    sim ◀─/sim/gripper_controller/commands─ EmulatedGripperBridgeNode ◀─(calibration)─┘
    sim ─/joint_states (jaw positions)─▶ EmulatedGripperBridgeNode ─▶ emulator
                                                                   Present Position/Velocity

The simulator's jaw command topic is remapped to SIM_GRIPPER_COMMANDS (SIM_REMAP_ARGS), so the only
path from the controller to the simulated jaws goes through the driver's register writes on the
bus. Both jaw command topics carry the jaw joints' efforts [F_left, F_right] in N (each pad's
force along its prismatic joint, positive closes): the driver's input, and on the simulator's
topic what the emulated motors' torques press the pads with (torque / jaws.lever_arm,
regrasp_common.jaws). ROS-free; the nodes around it (driver and bridge) are put together by
regrasp_hardware.emulated_gripper_rig.
"""

from __future__ import annotations

import math
import threading
from typing import Callable

from regrasp_common.jaws import pad_force
from regrasp_common.sections.jaws import Jaws
from regrasp_hardware.dynamixel import control_table as ct
from regrasp_hardware.dynamixel.calibration import CurrentTorqueCalibration
from regrasp_hardware.emulator import protocol2 as p2
from regrasp_hardware.emulator.pty_bus import EmulatedBus, Transaction

SIM_GRIPPER_COMMANDS = "sim/gripper_controller/commands"
HARDWARE_JOINT_STATES = "hardware/joint_states"
SIM_REMAP_RULE = f"gripper_controller/commands:={SIM_GRIPPER_COMMANDS}"
SIM_REMAP_ARGS = [
    "--ros-args",
    "-r",
    SIM_REMAP_RULE,
]  # append "-r", SIM_REMAP_RULE to existing ones
# In lockstep every command runs a bus cycle; the thread only keeps the watchdog fed in pauses.
EMULATED_KEEPALIVE_RATE = 25.0  # Hz: at most ~50 ms between packets, under the 100 ms watchdog


class EmulatedGripperBus:
    """The two jaw servos of `hw` (a Hardware section) on an emulated bus, started in a thread.

    `port` is the pty path to give the driver. Goal-current listeners get [F_left, F_right] (N,
    positive closes, the jaw joints' efforts: `jaw_efforts`): the pad forces of the torque the
    emulated motors produce, through the same calibration table, direction signs and lever arm the
    driver uses, so the round trip is the driver's quantisation only.
    """

    def __init__(self, hw, jaws=None):
        self.hw = hw
        self.jaws = jaws if jaws is not None else Jaws()
        self.ids = tuple(hw.gripper_ids)
        self.direction = tuple(hw.gripper_direction)
        self.calibration = CurrentTorqueCalibration.from_table(
            hw.calibration_current, hw.calibration_torque
        )
        self.bus = EmulatedBus(self.ids)
        self._listeners: list[Callable[[list[float]], None]] = []
        self._lock = threading.Lock()
        self.bus.add_listener(self._on_transaction)

    def start(self) -> "EmulatedGripperBus":
        self.bus.start()
        return self

    def close(self) -> None:
        self.bus.stop()

    def __enter__(self) -> "EmulatedGripperBus":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def port(self) -> str:
        return self.bus.port

    def add_goal_listener(self, fn: Callable[[list[float]], None]) -> None:
        """`fn(efforts)` after each write that may change the motors' output (N, `jaw_efforts`)."""
        self._listeners.append(fn)

    def jaw_torques(self) -> list[float]:
        """Torque each emulated motor produces now (0 with torque off, watchdog tripped, fault)."""
        out = []
        with self.bus.lock:
            for jaw, i in enumerate(self.ids):
                amps = (
                    self.direction[jaw]
                    * self.bus.servos[i].effective_current_units()
                    * ct.CURRENT_UNIT_A
                )
                out.append(self.calibration.torque_for_current(amps))
        return out

    def jaw_efforts(self) -> list[float]:
        """Each jaw's pad force now (N, the jaw joint's effort, positive closes): the motor's
        torque / jaws.lever_arm, what the simulated jaws are driven with."""
        return [pad_force(t, self.jaws.lever_arm) for t in self.jaw_torques()]

    def feed_jaw_motion(self, position: list[float], velocity: list[float]) -> None:
        """Jaw joint positions (m) and velocities (m/s) of the simulator -> the servos'
        registers."""
        r = self.jaws.lever_arm
        for jaw, i in enumerate(self.ids):
            d = self.direction[jaw]
            s = max(-1.0, min(1.0, position[jaw] / r))
            theta = math.asin(s)
            ticks = self.hw.gripper_zero_position[jaw] + d * theta * ct.POSITION_TICKS_PER_REV / (
                2 * math.pi
            )
            omega = velocity[jaw] / (r * max(math.cos(theta), 1e-6))
            self.bus.set_motion(
                i, int(round(ticks)), int(round(d * omega / ct.VELOCITY_UNIT_RAD_S))
            )

    def _on_transaction(self, t: Transaction) -> None:
        if (
            t.instruction in (p2.SYNC_WRITE, p2.WRITE, p2.REBOOT)
            and t.crc_ok
            and (
                t.instruction == p2.REBOOT
                or t.address <= ct.GOAL_CURRENT.address < t.address + t.length
                or t.address == ct.TORQUE_ENABLE.address
            )
        ):
            efforts = self.jaw_efforts()
            for fn in self._listeners:
                fn(efforts)

"""A session on a Dynamixel Protocol 2.0 bus through dynamixel-sdk (the code used on real servos).

Thin over the SDK: checked register writes/reads that raise on failure, one GroupSyncRead of the
state block (Present Current, Velocity, Position) and one GroupSyncWrite of Goal Current. The SDK's
GroupSyncRead drops each status packet's error byte, so the packet handler is extended to keep it:
a servo with a hardware error sets the alert bit in every answer, which the driver checks each
cycle at no extra bus cost. The SDK's port polls for an answer in a busy loop (its serial port
has timeout 0); the port here waits for the bytes in select(2) instead, to the same deadline.
"""

from __future__ import annotations

import select

import dynamixel_sdk
from dynamixel_sdk import COMM_SUCCESS, GroupSyncRead, GroupSyncWrite, PortHandler
from dynamixel_sdk.protocol2_packet_handler import Protocol2PacketHandler

from regrasp_hardware.dynamixel import control_table as ct


class DynamixelCommError(RuntimeError):
    """No answer, a corrupted answer, or a port failure."""


class DynamixelPortError(DynamixelCommError):
    """The port itself failed (the USB adapter unplugged, the device gone): not a lost packet."""


def _port_io(port_name: str, what: str, fn, *args):
    """Run one SDK call; a port failure (pyserial's SerialException, OSError, ...) becomes a
    DynamixelPortError naming the port, so that no caller (the bus thread) dies of it silently."""
    try:
        return fn(*args)
    except (DynamixelCommError, DynamixelServoError):
        raise
    except Exception as exc:
        raise DynamixelPortError(f"{what}: port '{port_name}' failed: {exc!r}") from exc


class DynamixelServoError(RuntimeError):
    """The servo answered with an error (access, range, CRC, ...) or a hardware alert."""

    def __init__(self, message: str, dxl_id: int, error: int):
        super().__init__(message)
        self.dxl_id = dxl_id
        self.error = error


class _AlertKeepingPacketHandler(Protocol2PacketHandler):
    """Protocol 2.0 packet handler that remembers the error byte of every status packet per id."""

    def __init__(self):
        super().__init__()
        self.last_error: dict[int, int] = {}

    def readRx(self, port, dxl_id, length):  # the SDK's name
        data, result, error = super().readRx(port, dxl_id, length)
        if result == COMM_SUCCESS:
            self.last_error[dxl_id] = error
        return data, result, error


class _WaitingPortHandler(PortHandler):
    """The SDK's port, but a read waits for its bytes (select on the port, up to the packet's
    deadline) instead of returning at once: the SDK's receive loop calls read until the packet
    is whole or timed out, and with a non-blocking read it spun a core for every answer (half a
    core at a 200 Hz bus cycle, whoever owns the bus)."""

    def readPort(self, length):  # the SDK's name
        left = (self.packet_timeout - (self.getCurrentTime() - self.packet_start_time)) / 1000.0
        if left > 0.0 and not self.ser.in_waiting:
            select.select([self.ser.fileno()], [], [], min(left, MAX_READ_WAIT_S))
        return self.ser.read(length)


# The longest one read waits (a packet timeout set far off still ends each read this soon).
MAX_READ_WAIT_S = 0.05


def set_packet_latency(seconds: float) -> None:
    """The SDK waits 2 x LATENCY_TIMER + 2 ms (+ wire time) for an answer; a module-wide
    constant."""
    dynamixel_sdk.port_handler.LATENCY_TIMER = seconds * 1000.0


class DynamixelBus:
    """One open port with the servos `ids`; `state_ids` are sync-read and sync-written together."""

    def __init__(self, port: str, baudrate: int, ids: list[int]):
        self.port_name = port
        self.ids = list(ids)
        self.port = _WaitingPortHandler(port)
        self.ph = _AlertKeepingPacketHandler()
        self.sync_read = GroupSyncRead(
            self.port, self.ph, ct.STATE_BLOCK_ADDRESS, ct.STATE_BLOCK_SIZE
        )
        self.health_read = GroupSyncRead(
            self.port, self.ph, ct.HEALTH_BLOCK_ADDRESS, ct.HEALTH_BLOCK_SIZE
        )
        self.sync_write = GroupSyncWrite(
            self.port, self.ph, ct.GOAL_CURRENT.address, ct.GOAL_CURRENT.size
        )
        for i in self.ids:
            self.sync_read.addParam(i)
            self.health_read.addParam(i)
            self.sync_write.addParam(i, [0, 0])
        try:
            opened = self.port.setBaudRate(baudrate)  # opens the port at that rate
        except Exception as exc:  # serial.SerialException and OSError: name the port
            raise DynamixelCommError(f"cannot open Dynamixel port '{port}': {exc}") from exc
        if not opened:
            raise DynamixelCommError(
                f"cannot open Dynamixel port '{port}' at {baudrate} bit/s "
                "(the SDK accepts only standard rates)"
            )

    def close(self) -> None:
        if self.port.is_open:
            try:
                self.port.closePort()
            except Exception:  # a vanished device: nothing left to close
                pass

    # -- checked single-servo access --------------------------------------------------------
    def _check(self, what: str, dxl_id: int, result: int, error: int) -> None:
        if result != COMM_SUCCESS:
            raise DynamixelCommError(
                f"{what} on servo {dxl_id} at {self.port_name}: {self.ph.getTxRxResult(result)}"
            )
        if error & ~ct.ERROR_ALERT_BIT:
            raise DynamixelServoError(
                f"{what} on servo {dxl_id}: {self.ph.getRxPacketError(error)}", dxl_id, error
            )

    def ping(self, dxl_id: int) -> int:
        model, result, error = _port_io(self.port_name, "ping", self.ph.ping, self.port, dxl_id)
        self._check("ping", dxl_id, result, error)
        return model

    def write(self, dxl_id: int, reg: ct.Register, value: int) -> None:
        value = ct.to_unsigned(int(value), reg.size)
        fn = {1: self.ph.write1ByteTxRx, 2: self.ph.write2ByteTxRx, 4: self.ph.write4ByteTxRx}[
            reg.size
        ]
        what = f"write {reg.name} = {value}"
        result, error = _port_io(self.port_name, what, fn, self.port, dxl_id, reg.address, value)
        self._check(what, dxl_id, result, error)

    def read(self, dxl_id: int, reg: ct.Register) -> int:
        fn = {1: self.ph.read1ByteTxRx, 2: self.ph.read2ByteTxRx, 4: self.ph.read4ByteTxRx}[
            reg.size
        ]
        what = f"read {reg.name}"
        value, result, error = _port_io(self.port_name, what, fn, self.port, dxl_id, reg.address)
        self._check(what, dxl_id, result, error)
        return value

    def reboot(self, dxl_id: int) -> None:
        result, error = _port_io(self.port_name, "reboot", self.ph.reboot, self.port, dxl_id)
        self._check("reboot", dxl_id, result, error)

    # -- the cycle --------------------------------------------------------------------------
    def write_goal_currents(self, units: dict[int, int]) -> None:
        for i, u in units.items():
            raw = ct.to_unsigned(int(u), 2)
            self.sync_write.changeParam(i, [raw & 0xFF, raw >> 8])
        result = _port_io(self.port_name, "sync write", self.sync_write.txPacket)
        if result != COMM_SUCCESS:
            raise DynamixelCommError(
                f"sync write Goal Current at {self.port_name}: {self.ph.getTxRxResult(result)}"
            )

    def read_state(self) -> tuple[dict[int, tuple[int, int, int]], dict[int, int]]:
        """{id: (current units, velocity units, position ticks)} signed, and {id: status error
        byte}."""
        self.ph.last_error.clear()
        result = _port_io(self.port_name, "sync read", self.sync_read.txRxPacket)
        if result != COMM_SUCCESS:
            raise DynamixelCommError(
                f"sync read of the state at {self.port_name}: {self.ph.getTxRxResult(result)}"
            )
        out = {}
        for i in self.ids:
            cur = self.sync_read.getData(i, ct.PRESENT_CURRENT.address, 2)
            vel = self.sync_read.getData(i, ct.PRESENT_VELOCITY.address, 4)
            pos = self.sync_read.getData(i, ct.PRESENT_POSITION.address, 4)
            out[i] = (ct.to_signed(cur, 2), ct.to_signed(vel, 4), ct.to_signed(pos, 4))
        return out, dict(self.ph.last_error)

    def read_health(self) -> dict[int, tuple[int, int, int]]:
        """{id: (Torque Enable, Hardware Error Status, Bus Watchdog)} in one sync read."""
        result = _port_io(self.port_name, "health read", self.health_read.txRxPacket)
        if result != COMM_SUCCESS:
            raise DynamixelCommError(
                f"sync read of the servos' health at {self.port_name}: "
                f"{self.ph.getTxRxResult(result)}"
            )
        g = self.health_read.getData
        return {
            i: (
                g(i, ct.TORQUE_ENABLE.address, 1),
                g(i, ct.HARDWARE_ERROR_STATUS.address, 1),
                g(i, ct.BUS_WATCHDOG.address, 1),
            )
            for i in self.ids
        }

"""The gripper driver's core, ROS-free: jaw commands in (the joints' efforts, N, as
gripper_controller/commands carries them: set_efforts; or the servos' torques, N m: set_command),
goal currents out, jaw states back, and the safe state machine. A jaw's effort F (its pad's force
along the prismatic joint, positive closes) is the torque F * lever_arm on its servo
(regrasp_common.jaws), and that torque the current through the calibration table.

States: CLOSED -> (start) -> RUNNING -> FAULT -> (reset) -> RUNNING; close() -> CLOSED.
- start(): per servo, with torque off: Bus Watchdog 0 (clears an old trip), Operating Mode 0
  (current control), Current Limit; then Goal Current 0, Torque Enable 1, and the Bus Watchdog
  armed only if `bus_watchdog` > 0. The default is 0 (off): a tripped servo watchdog stops the
  motor, and for a gripper that means the jaws open and the bar falls; with it off a servo that
  loses its host keeps its last Goal Current (docs/hardware.md, "Keeping the grip").
- cycle(): one sync write of Goal Current for the command in force, one sync read of Present
  Current, Velocity and Position of both jaws. A cycle that fails to communicate is counted;
  `max_comm_failures` in a row, a port that fails (DynamixelPortError: the adapter is gone), or
  any servo's hardware alert end in FAULT.
- FAULT (the safe state) keeps the grip: each clamping jaw's goal current is raised to at least
  `safe_torque` and written (best effort) every cycle; torque is NOT turned off; commands are
  refused and `fault` says why. reset() reboots servos with hardware errors and runs start() again.
Silence of the commander is not a fault: the last good command stands (never let go by silence),
raised to at least `safe_torque` for each clamping jaw, and `holding_on_silence` reports it once
`command_timeout` passes. A jaw commanded to open (torque <= 0) stays open.
"""

from __future__ import annotations

import collections
import enum
import math
import time
from dataclasses import dataclass
from typing import Callable, Sequence

from regrasp_common.jaws import jaw_torque, pad_force, pad_torque
from regrasp_common.sections.jaws import Jaws
from regrasp_hardware.dynamixel import control_table as ct
from regrasp_hardware.dynamixel.bus import (
    DynamixelBus,
    DynamixelCommError,
    DynamixelPortError,
    DynamixelServoError,
)
from regrasp_hardware.dynamixel.calibration import CurrentTorqueCalibration

SETUP_ATTEMPTS = 3  # a setup write that gets no answer is tried again before start() gives up
HEALTH_CHECK_EVERY = (
    10  # cycles between reads of Torque Enable, Hardware Error Status, Bus Watchdog
)


class DriverState(enum.Enum):
    CLOSED = "closed"
    RUNNING = "running"
    FAULT = "fault"


class CommandError(ValueError):
    """A jaw command that cannot be used (wrong length, not finite); the last good one stands."""


@dataclass(frozen=True)
class GripperSettings:
    port: str
    baudrate: int
    ids: tuple[int, int]  # [left, right]
    direction: tuple[int, int]  # +1: positive current closes
    zero_position: tuple[int, int]  # ticks at jaw position 0 (open)
    calibration: CurrentTorqueCalibration
    current_limit: float  # A
    lever_arm: float  # m
    bus_watchdog: float  # s
    command_timeout: float  # s
    max_comm_failures: int
    safe_torque: float = 0.0  # N m per jaw: the least clamp on silence and in FAULT
    release_on_stop: bool = False  # close(): torque off even while a jaw clamps
    health_window: float = 1.0  # s: the bus cycles flight_ready looks at
    health_max_latency: float = 0.1  # s: a slower cycle in the window: not flight-ready

    @classmethod
    def from_section(cls, hw, jaws=None) -> "GripperSettings":
        """From the Hardware and Jaws sections (already validated; jaws default: the section's
        defaults)."""
        if jaws is None:
            jaws = Jaws()
        return cls(
            port=hw.gripper_port,
            baudrate=hw.gripper_baudrate,
            ids=tuple(hw.gripper_ids),
            direction=tuple(hw.gripper_direction),
            zero_position=tuple(hw.gripper_zero_position),
            calibration=CurrentTorqueCalibration.from_table(
                hw.calibration_current, hw.calibration_torque
            ),
            current_limit=hw.current_limit,
            lever_arm=jaws.lever_arm,
            bus_watchdog=hw.bus_watchdog,
            command_timeout=hw.command_timeout,
            max_comm_failures=hw.max_comm_failures,
            safe_torque=jaw_torque(hw.safe_force, jaws.lever_arm),
            release_on_stop=hw.release_on_stop,
            health_window=hw.health_window,
            health_max_latency=hw.health_max_latency,
        )

    @property
    def current_limit_units(self) -> int:
        return min(ct.CURRENT_LIMIT_MAX_UNITS, int(self.current_limit / ct.CURRENT_UNIT_A))

    @property
    def watchdog_units(self) -> int:
        """Bus Watchdog register value; 0: off."""
        if self.bus_watchdog <= 0.0:
            return 0
        return max(1, min(ct.WATCHDOG_MAX_UNITS, round(self.bus_watchdog / ct.WATCHDOG_UNIT_S)))


@dataclass(frozen=True)
class JawSample:
    """Both jaws after one cycle, [left, right]; position in m (0 open, positive closes)."""

    position: tuple[float, float]
    velocity: tuple[float, float]  # m/s
    effort: tuple[float, float]  # N, pad force (regrasp_common.jaws) from the present current
    torque: tuple[float, float]  # N m, jaw torque from the present current, positive closes
    current: tuple[float, float]  # A, positive closes
    goal_current: tuple[float, float]  # A sent this cycle, positive closes
    saturated: bool  # the current limit or the table's end cut the command


class GripperDriverCore:
    def __init__(
        self, settings: GripperSettings, *, bus_factory: Callable[..., DynamixelBus] = DynamixelBus
    ):
        self.s = settings
        self._bus_factory = bus_factory
        self.bus: DynamixelBus | None = None
        self.state = DriverState.CLOSED
        self.fault = ""
        self.hardware_errors: dict[int, int] = {i: 0 for i in settings.ids}
        self.comm_failures = 0
        self.cycles = 0
        self.command: tuple[float, float] = (0.0, 0.0)
        self.command_time: float | None = None
        self.last_sample: JawSample | None = None
        self.on_fault: Callable[[str], None] | None = None
        # the bus-health gate: (monotonic time, cycle ok, cycle latency s) of the recent cycles
        self.clock: Callable[[], float] = time.monotonic
        self._health: collections.deque[tuple[float, bool, float]] = collections.deque()

    # -- lifecycle --------------------------------------------------------------------------
    def start(self) -> None:
        """Open the bus and configure both servos; raises DynamixelCommError /
        DynamixelServoError."""
        if self.bus is None:
            self.bus = self._bus_factory(self.s.port, self.s.baudrate, list(self.s.ids))
        b = _Retrying(self.bus)
        for i in self.s.ids:
            model = b.ping(i)
            if model != ct.MODEL_NUMBER_MX106_2:
                raise DynamixelServoError(
                    f"servo {i} at {self.s.port} is model {model}, not an "
                    f"MX-106(2.0) ({ct.MODEL_NUMBER_MX106_2})",
                    i,
                    0,
                )
        for i in self.s.ids:
            b.write(i, ct.TORQUE_ENABLE, 0)  # EEPROM (mode, limit) is writable only now
            b.write(i, ct.BUS_WATCHDOG, 0)  # clears a previous watchdog trip
            b.write(i, ct.OPERATING_MODE, ct.OPERATING_MODE_CURRENT)
            b.write(i, ct.CURRENT_LIMIT, self.s.current_limit_units)
            b.write(i, ct.GOAL_CURRENT, 0)
        for i in self.s.ids:
            b.write(i, ct.TORQUE_ENABLE, 1)
            if self.s.watchdog_units:
                b.write(i, ct.BUS_WATCHDOG, self.s.watchdog_units)
        self.command = (0.0, 0.0)
        self.command_time = None
        self.comm_failures = 0
        self.hardware_errors = {i: 0 for i in self.s.ids}
        self.fault = ""
        self.state = DriverState.RUNNING

    def close(self) -> str:
        """Orderly stop, then the port closes; what was left on the servos, in words.

        A clamping jaw keeps its hold command (the last command, at least safe_torque) with torque
        on, unless `release_on_stop`: with the Bus Watchdog off the servos hold it after the host
        is gone, so stopping the driver does not drop the bar. Jaws that do not clamp, or all with
        `release_on_stop`, get goal current 0 and torque off (best effort)."""
        left = "nothing (not started)"
        if self.bus is not None:
            if self.state in (DriverState.RUNNING, DriverState.FAULT):
                hold = self.hold_command()
                if self.s.release_on_stop or not any(t > 0.0 for t in hold):
                    self._torque_off_all()
                    left = "torque off"
                else:
                    self._leave_holding(hold)
                    left = (
                        f"jaws holding [{hold[0]:.3f}, {hold[1]:.3f}] N m with torque on "
                        "(hardware.release_on_stop: false)"
                    )
            self.bus.close()
            self.bus = None
        self.state = DriverState.CLOSED
        return left

    def reset(self) -> None:
        """Leave FAULT: reboot servos that report hardware errors, then configure again."""
        if self.bus is None:
            self.start()
            return
        for i in self.s.ids:
            try:
                if self.bus.read(i, ct.HARDWARE_ERROR_STATUS):
                    self.bus.reboot(i)
            except (DynamixelCommError, DynamixelServoError):
                pass  # start() below names the servo that still fails
        self.start()

    # -- commands ---------------------------------------------------------------------------
    def set_efforts(self, efforts: Sequence[float], now: float) -> None:
        """[F_left, F_right] N, the jaw joints' efforts (each pad's force along its joint,
        positive closes: gripper_controller/commands), as the servos' torques F * lever_arm
        (set_command). Refused in FAULT or when malformed; the last good command stands."""
        f = list(efforts)
        if len(f) != 2:
            raise CommandError(f"jaw command needs 2 efforts [left, right] in N, got {len(f)}: {f}")
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in f):
            raise CommandError(f"jaw command has a non-finite effort (N): {f}")
        self.set_command([pad_torque(v, self.s.lever_arm) for v in f], now)

    def set_command(self, torques: Sequence[float], now: float) -> None:
        """[tau_left, tau_right] N m, positive closes. Refused in FAULT or when malformed."""
        t = list(torques)
        if len(t) != 2:
            raise CommandError(f"jaw command needs 2 torques [left, right], got {len(t)}: {t}")
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in t):
            raise CommandError(f"jaw command has a non-finite torque: {t}")
        if self.state is not DriverState.RUNNING:
            raise CommandError(
                f"driver is {self.state.value} ({self.fault or 'not started'}); command {t} refused"
            )
        self.command = (float(t[0]), float(t[1]))
        self.command_time = now

    def holding_on_silence(self, now: float) -> bool:
        return self.command_time is not None and now - self.command_time > self.s.command_timeout

    def hold_command(self) -> tuple[float, float]:
        """The command raised to at least safe_torque on each clamping jaw (an opened jaw stays)."""
        safe = self.s.safe_torque
        return tuple(max(t, safe) if t > 0.0 else t for t in self.command)  # type: ignore[return-value]

    def goal_current_units(self, torque: float, jaw: int) -> tuple[int, bool]:
        """Goal Current register value for a jaw torque (positive closes) and whether it was cut."""
        amps = self.s.calibration.current_for_torque(torque)
        saturated = abs(torque) > self.s.calibration.max_torque
        limit = self.s.current_limit_units
        units = int(round(amps / ct.CURRENT_UNIT_A))
        if abs(units) > limit:
            units, saturated = int(math.copysign(limit, units)), True
        return self.s.direction[jaw] * units, saturated

    # -- the cycle --------------------------------------------------------------------------
    def cycle(self, now: float | None = None) -> JawSample | None:
        """One bus cycle; None when it could not read the jaws. `now` (the command clock): on
        silence the hold command goes out. In FAULT the hold command is written, best effort."""
        if self.bus is None or self.state is DriverState.CLOSED:
            return None
        if self.state is DriverState.FAULT:
            return self._fault_cycle()
        command = self.command
        if now is not None and self.holding_on_silence(now):
            command = self.hold_command()
        goal, saturated = {}, False
        for jaw, i in enumerate(self.s.ids):
            goal[i], sat = self.goal_current_units(command[jaw], jaw)
            saturated |= sat
        t0 = self.clock()
        try:
            self.bus.write_goal_currents(goal)
            raw, errors = self.bus.read_state()
        except DynamixelPortError as exc:
            self.comm_failures += 1
            self._record_cycle(t0, False)
            self._enter_fault(f"port gone: {exc}")
            return None
        except DynamixelCommError as exc:
            self.comm_failures += 1
            self._record_cycle(t0, False)
            if self.comm_failures >= self.s.max_comm_failures:
                self._enter_fault(
                    f"communication lost: {self.comm_failures} bus cycles in a row "
                    f"failed, last: {exc}"
                )
            return None
        self.comm_failures = 0
        self.cycles += 1
        self._record_cycle(t0, True)
        alerted = [i for i, e in errors.items() if e & ct.ERROR_ALERT_BIT]
        if alerted:
            self._hardware_fault(alerted)
            return None
        if self.cycles % HEALTH_CHECK_EVERY == 0 and not self._health_ok():
            return None
        sample = self._convert(raw, goal, saturated)
        self.last_sample = sample
        return sample

    # -- the bus-health gate ----------------------------------------------------------------
    def _record_cycle(self, t0: float, ok: bool) -> None:
        t = self.clock()
        self._health.append((t, ok, t - t0))
        while self._health and self._health[0][0] < t - self.s.health_window:
            self._health.popleft()

    def flight_ready(self) -> tuple[bool, str]:
        """Whether the bus's recent health says it will last a flight: RUNNING, at least one
        cycle in the last `health_window` s, none of them failed and none slower than
        `health_max_latency`. (False, why) otherwise. A bus that dies without warning still can;
        a bar in free flight then is lost (docs/faults.md)."""
        if self.state is not DriverState.RUNNING:
            return False, f"the driver is {self.state.value}" + (
                f": {self.fault}" if self.fault else ""
            )
        now, w = self.clock(), self.s.health_window
        recent = [c for c in self._health if c[0] >= now - w]
        if not recent:
            return False, f"no bus cycle in the last {w:g} s"
        failed = sum(1 for _, ok, _ in recent if not ok)
        if failed:
            return False, f"{failed} failed bus cycle(s) in the last {w:g} s"
        slow = max(lat for _, _, lat in recent)
        if slow > self.s.health_max_latency:
            return False, (
                f"a bus cycle took {slow * 1e3:.1f} ms > hardware.health_max_latency "
                f"{self.s.health_max_latency * 1e3:g} ms in the last {w:g} s"
            )
        return True, ""

    def _fault_cycle(self) -> JawSample | None:
        """In FAULT: keep writing the hold command (the grip), read the jaws if they answer."""
        goal, saturated = {}, False
        for jaw, i in enumerate(self.s.ids):
            goal[i], sat = self.goal_current_units(self.command[jaw], jaw)
            saturated |= sat
        try:
            self.bus.write_goal_currents(goal)
            raw, _ = self.bus.read_state()
        except (DynamixelCommError, DynamixelServoError):
            return None
        sample = self._convert(raw, goal, saturated)
        self.last_sample = sample
        return sample

    def _convert(self, raw, goal, saturated) -> JawSample:
        pos, vel, eff, tau, cur, gc = [], [], [], [], [], []
        for jaw, i in enumerate(self.s.ids):
            d = self.s.direction[jaw]
            current_u, velocity_u, ticks = raw[i]
            theta = (
                d * (ticks - self.s.zero_position[jaw]) * 2.0 * math.pi / ct.POSITION_TICKS_PER_REV
            )
            omega = d * velocity_u * ct.VELOCITY_UNIT_RAD_S
            amps = d * current_u * ct.CURRENT_UNIT_A
            pos.append(self.s.lever_arm * math.sin(theta))
            vel.append(self.s.lever_arm * math.cos(theta) * omega)
            cur.append(amps)
            tau.append(self.s.calibration.torque_for_current(amps))
            eff.append(pad_force(tau[-1], self.s.lever_arm))
            gc.append(d * goal[i] * ct.CURRENT_UNIT_A)
        return JawSample(
            tuple(pos), tuple(vel), tuple(eff), tuple(tau), tuple(cur), tuple(gc), saturated
        )

    # -- faults -----------------------------------------------------------------------------
    def _health_ok(self) -> bool:
        try:
            health = self.bus.read_health()
        except DynamixelPortError as exc:
            self._enter_fault(f"port gone: {exc}")
            return False
        except DynamixelCommError:
            return True  # counted as a failed cycle by the next cycle if it persists
        problems = []
        for i, (torque, hw_error, watchdog) in health.items():
            if hw_error:
                self.hardware_errors[i] = hw_error
                problems.append(
                    f"servo {i}: hardware error 0x{hw_error:02x} "
                    f"({ct.describe_hardware_error(hw_error)})"
                )
            elif self.s.watchdog_units and watchdog == ct.WATCHDOG_TRIPPED:
                problems.append(
                    f"servo {i}: bus watchdog tripped (the bus was silent for more "
                    f"than {self.s.watchdog_units * ct.WATCHDOG_UNIT_S:.2f} s); it stopped"
                )
            elif not torque:
                problems.append(f"servo {i}: torque went off by itself (a reboot or brown-out?)")
        if problems:
            self._enter_fault("; ".join(problems))
            return False
        return True

    def _hardware_fault(self, alerted: list[int]) -> None:
        parts = []
        for i in alerted:
            try:
                bits = self.bus.read(i, ct.HARDWARE_ERROR_STATUS)
            except (DynamixelCommError, DynamixelServoError) as exc:
                parts.append(f"servo {i}: hardware alert, status unreadable ({exc})")
                continue
            self.hardware_errors[i] = bits
            parts.append(
                f"servo {i}: hardware error 0x{bits:02x} ({ct.describe_hardware_error(bits)})"
            )
        self._enter_fault("; ".join(parts))

    def _enter_fault(self, reason: str) -> None:
        """The safe state keeps the grip: the hold command (at least safe_torque on each clamping
        jaw) from now on, written at once and every cycle; torque stays on; commands are refused."""
        if self.state is DriverState.FAULT:
            return
        self.state = DriverState.FAULT
        self.fault = reason
        self.command = self.hold_command()
        if self.on_fault is not None:
            self.on_fault(reason)
        self._fault_cycle()

    def enter_fault(self, reason: str) -> None:
        """A fault found outside the cycle (e.g. the bus thread failed): the same safe state."""
        self._enter_fault(reason)

    def _leave_holding(self, hold: tuple[float, float]) -> None:
        """The hold command written once more; a jaw that does not clamp is turned off."""
        for jaw, i in enumerate(self.s.ids):
            if hold[jaw] <= 0.0:
                self._torque_off(i)
                continue
            try:
                self.bus.write(i, ct.GOAL_CURRENT, self.goal_current_units(hold[jaw], jaw)[0])
            except (DynamixelCommError, DynamixelServoError):
                pass  # unreachable: it keeps what it last got (Bus Watchdog off)

    def _torque_off_all(self) -> None:
        for i in self.s.ids:
            self._torque_off(i)

    def _torque_off(self, i: int) -> None:
        """Goal current 0 and torque off for servo `i`, best effort."""
        try:
            self.bus.write(i, ct.GOAL_CURRENT, 0)
        except (DynamixelCommError, DynamixelServoError):
            pass  # e.g. a watchdog-tripped servo refuses Goal writes; torque off still works
        try:
            self.bus.write(i, ct.TORQUE_ENABLE, 0)
        except (DynamixelCommError, DynamixelServoError):
            pass  # unreachable: its Bus Watchdog stops it


class _Retrying:
    """The bus's single-servo calls, each tried SETUP_ATTEMPTS times on a communication error."""

    def __init__(self, bus: DynamixelBus):
        self._bus = bus

    def __getattr__(self, name):
        fn = getattr(self._bus, name)

        def call(*args):
            for attempt in range(SETUP_ATTEMPTS):
                try:
                    return fn(*args)
                except DynamixelCommError:
                    if attempt == SETUP_ATTEMPTS - 1:
                        raise

        return call

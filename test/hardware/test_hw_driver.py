"""The driver core against the emulated MX-106 bus: register writes, cycle, watchdog, faults."""

import math
import time

import pytest
from regrasp_testing.hardware import emulated_core

from regrasp_hardware.dynamixel import control_table as ct
from regrasp_hardware.dynamixel.bus import DynamixelCommError
from regrasp_hardware.dynamixel.gripper import HEALTH_CHECK_EVERY, CommandError, DriverState


def test_start_sets_current_mode_with_torque_off_then_arms_the_watchdog():
    with emulated_core(bus_watchdog=0.1, current_limit=4.0) as (emu, core):
        for i in (1, 2):
            w = [(a, d) for (_, _id, a, d) in emu.writes(dxl_id=i)]
            addrs = [a for a, _ in w]
            # operating mode and current limit are written while torque is off ...
            t_off, mode, limit = addrs.index(64), addrs.index(11), addrs.index(38)
            t_on = len(addrs) - 1 - addrs[::-1].index(64)
            assert w[t_off][1] == b"\x00" and t_off < mode < t_on and t_off < limit < t_on
            assert w[mode][1] == b"\x00"  # current control
            assert int.from_bytes(w[limit][1], "little") == int(4.0 / ct.CURRENT_UNIT_A)
            assert w[t_on][1] == b"\x01"
            # ... and the watchdog is armed after torque on: 0.1 s = 5 x 20 ms
            assert addrs[-1] == 98 and w[-1][1] == bytes([5])
            s = emu.servos[i]
            assert s.get("Operating Mode") == 0 and s.torque_enabled and s.get("Bus Watchdog") == 5
        assert emu.crc_errors_received == 0


def test_a_cycle_sync_writes_goal_currents_and_sync_reads_the_state():
    with emulated_core() as (emu, core):
        emu.set_motion(1, 2048 + 256, 10)  # left jaw closed by 1/16 turn, moving
        emu.set_motion(2, 2048 - 256, -10)  # right servo mirrored: the same jaw motion
        core.set_command([1.1, 2.5], now=0.0)
        sample = core.cycle()
        gw = emu.writes(address=ct.GOAL_CURRENT.address)
        assert gw[-1][0] == "SYNC_WRITE" and gw[-2][0] == "SYNC_WRITE"
        # 1.1 N m and 2.5 N m are calibration points at 1.0 A and 2.0 A; the right servo is mirrored
        assert emu.servos[1].get("Goal Current") == round(1.0 / ct.CURRENT_UNIT_A)
        assert emu.servos[2].get("Goal Current") == -round(2.0 / ct.CURRENT_UNIT_A)
        last = emu.transactions[-1]
        assert (
            last.name == "SYNC_READ"
            and last.address == 126
            and last.length == 10
            and last.ids == (1, 2)
        )
        assert sample.torque == pytest.approx((1.1, 2.5), abs=0.01)
        # the jaw joints are prismatic: effort is the pad force, torque / lever arm, in N
        assert sample.effort == pytest.approx((1.1 / 0.05, 2.5 / 0.05), abs=0.2)
        assert sample.current == pytest.approx((1.0, 2.0), abs=0.004)
        expected = 0.05 * math.sin(2 * math.pi / 16)  # lever arm x sin(1/16 turn)
        assert sample.position == pytest.approx((expected, expected))
        assert sample.velocity[0] == pytest.approx(sample.velocity[1]) and sample.velocity[0] > 0


def test_the_topics_jaw_efforts_in_newtons_are_the_servos_torques_through_the_lever_arm():
    # gripper_controller/commands carries each jaw joint's effort, N (issue #29): the core turns it
    # into the servo torque F * lever_arm, and that into Goal Current.
    with emulated_core() as (emu, core):
        core.set_efforts([22.0, 50.0], now=0.0)  # 1.1 N m and 2.5 N m at 5 cm: 1.0 A and 2.0 A
        assert core.command == pytest.approx((1.1, 2.5))
        sample = core.cycle()
        assert emu.servos[1].get("Goal Current") == round(1.0 / ct.CURRENT_UNIT_A)
        assert emu.servos[2].get("Goal Current") == -round(2.0 / ct.CURRENT_UNIT_A)
        assert sample.effort == pytest.approx((22.0, 50.0), abs=0.2)  # the same unit comes back
    from regrasp_common.sections.hardware import Hardware
    from regrasp_common.sections.jaws import Jaws
    from regrasp_hardware.dynamixel.gripper import GripperDriverCore, GripperSettings

    core = GripperDriverCore(GripperSettings.from_section(Hardware(), Jaws(lever_arm=0.04)))
    core.state = DriverState.RUNNING  # no bus: the command only
    core.set_efforts([27.5, -10.0], now=0.0)
    assert core.command == pytest.approx((1.1, -0.4))
    for bad in ([1.0], [1.0, 2.0, 3.0], [float("nan"), 1.0]):
        with pytest.raises(CommandError, match="effort"):
            core.set_efforts(bad, now=0.01)
    assert core.command == pytest.approx((1.1, -0.4))  # the last good one stands


def test_goal_current_is_clamped_to_the_current_limit():
    with emulated_core(current_limit=2.0) as (emu, core):
        core.set_command([6.0, -6.0], now=0.0)
        sample = core.cycle()
        limit = int(2.0 / ct.CURRENT_UNIT_A)
        assert emu.servos[1].get("Goal Current") == limit
        assert emu.servos[2].get("Goal Current") == limit  # mirrored servo, opening torque
        assert sample.saturated


@pytest.mark.parametrize("bad", [[1.0], [1.0, 2.0, 3.0], [float("nan"), 1.0], [1.0, float("inf")]])
def test_a_malformed_command_is_refused_and_the_last_good_one_stands(bad):
    with emulated_core() as (emu, core):
        core.set_command([1.1, 1.1], now=0.0)
        with pytest.raises(CommandError):
            core.set_command(bad, now=0.01)
        core.cycle()
        assert emu.servos[1].get("Goal Current") == round(1.0 / ct.CURRENT_UNIT_A)


def test_silence_holds_the_last_command():
    with emulated_core(command_timeout=0.05) as (emu, core):
        core.set_command([1.1, 1.1], now=10.0)
        assert not core.holding_on_silence(10.04)
        assert core.holding_on_silence(10.2)
        core.cycle()
        assert emu.servos[1].get("Goal Current") == round(1.0 / ct.CURRENT_UNIT_A)


def test_the_watchdog_stops_the_servos_when_the_driver_goes_silent():
    # 0.3 s: wide enough that a loaded test machine does not trip it between two fed cycles
    with emulated_core(bus_watchdog=0.3) as (emu, core):
        core.set_command([2.5, 2.5], now=0.0)
        for _ in range(5):
            core.cycle()
            time.sleep(0.01)  # cycles 10 ms apart keep the watchdog fed
        assert emu.servos[1].get("Present Current") > 0 and not emu.servos[1].watchdog_tripped
        time.sleep(0.6)  # the driver "dies": no packet for longer than 0.3 s
        for i in (1, 2):
            assert emu.servos[i].watchdog_tripped and emu.servos[i].get("Present Current") == 0
        # the driver notices at its next health check and goes to the safe state
        for _ in range(HEALTH_CHECK_EVERY):
            core.cycle()
        assert core.state is DriverState.FAULT and "watchdog" in core.fault
        # The tripped servos produce no current: the grip is lost. This is why the default keeps
        # the watchdog off (next test).
        assert emu.servos[1].get("Present Current") == 0


def test_with_the_default_watchdog_off_a_silent_driver_leaves_the_grip():
    with emulated_core() as (emu, core):  # bus_watchdog 0: off
        assert all(emu.servos[i].get("Bus Watchdog") == 0 for i in (1, 2))
        core.set_command([2.5, 2.5], now=0.0)
        core.cycle()
        held = {i: emu.servos[i].get("Present Current") for i in (1, 2)}
        time.sleep(0.6)  # the driver "dies"
        for i in (1, 2):
            assert not emu.servos[i].watchdog_tripped
            assert emu.servos[i].get("Present Current") == held[i] != 0


def test_a_stopped_driver_leaves_a_clamping_jaw_holding_unless_told_to_release():
    """close() (Ctrl-C, SIGTERM) keeps torque on a clamping jaw with its hold command: the bar
    stays in the jaws after the driver exits. `release_on_stop` turns torque off."""
    safe_force = 9.0
    with emulated_core(safe_force=safe_force) as (emu, core):
        core.set_command([0.003, 0.0], now=0.0)  # left clamps at f_min, right open
        core.cycle(now=0.0)
        left = core.close()
        assert "holding" in left, left
        safe_units, _ = core.goal_current_units(0.5 * safe_force * 0.05, 0)
        assert emu.servos[1].torque_enabled and emu.servos[1].get("Goal Current") == safe_units
        assert not emu.servos[2].torque_enabled  # a jaw that did not clamp is let go
        time.sleep(0.3)
        assert emu.servos[1].get("Present Current") != 0
    with emulated_core(release_on_stop=True) as (emu, core):
        core.set_command([2.5, 2.5], now=0.0)
        core.cycle(now=0.0)
        assert core.close() == "torque off"
        assert not any(emu.servos[i].torque_enabled for i in (1, 2))
    with emulated_core() as (emu, core):
        core.set_command([0.0, 0.0], now=0.0)  # opened: nothing to hold
        core.cycle(now=0.0)
        assert core.close() == "torque off"
        assert not any(emu.servos[i].torque_enabled for i in (1, 2))


def test_silence_raises_a_small_clamp_to_the_safe_torque_but_not_an_open_jaw():
    safe_force = 9.0  # N: 0.225 N m per jaw at the 0.05 m lever, 0.2 A on the placeholder table
    with emulated_core(command_timeout=0.05, safe_force=safe_force) as (emu, core):
        core.set_command([0.003, 0.003], now=10.0)  # f_min in flight
        core.cycle(now=10.01)
        small = emu.servos[1].get("Goal Current")
        core.cycle(now=10.2)  # silent: the hold command
        safe_units, _ = core.goal_current_units(0.5 * safe_force * 0.05, 0)
        assert emu.servos[1].get("Goal Current") == safe_units > small
        assert emu.servos[2].get("Goal Current") == -safe_units  # mirrored
        core.set_command([0.0, 0.0], now=11.0)  # opened on purpose
        core.cycle(now=12.0)
        assert emu.servos[1].get("Goal Current") == 0 == emu.servos[2].get("Goal Current")


def test_no_answer_is_tolerated_once_then_ends_in_the_safe_state():
    with emulated_core(max_comm_failures=3) as (emu, core):
        core.set_command([1.1, 1.1], now=0.0)
        emu.inject_no_answer(2, count=1)
        assert core.cycle() is None and core.state is DriverState.RUNNING
        assert core.cycle() is not None and core.comm_failures == 0
        emu.inject_no_answer(2)  # servo 2 gone for good
        for _ in range(3):
            core.cycle()
        assert core.state is DriverState.FAULT and "communication lost" in core.fault
        # The safe state keeps the grip: torque stays on, the hold goes on being written.
        assert emu.servos[1].torque_enabled and emu.servos[2].torque_enabled
        assert emu.servos[1].get("Goal Current") == round(1.0 / ct.CURRENT_UNIT_A)
        with pytest.raises(CommandError, match="fault"):
            core.set_command([0.0, 0.0], now=1.0)
        n = len(emu.writes(address=ct.GOAL_CURRENT.address))
        core.cycle()
        assert len(emu.writes(address=ct.GOAL_CURRENT.address)) == n + 2  # one sync write, 2 ids
        assert emu.servos[1].get("Goal Current") == round(1.0 / ct.CURRENT_UNIT_A)


def test_a_corrupted_answer_counts_as_a_communication_failure():
    with emulated_core(max_comm_failures=2) as (emu, core):
        emu.inject_crc_error(1, count=1)
        assert core.cycle() is None and core.comm_failures == 1
        emu.inject_crc_error(1)
        core.cycle()
        core.cycle()
        assert core.state is DriverState.FAULT and "incorrect status packet" in core.fault.lower()


def test_a_hardware_error_is_reported_by_name_and_reset_recovers():
    with emulated_core() as (emu, core):
        core.set_command([1.1, 1.1], now=0.0)
        core.cycle()
        emu.inject_hardware_error(2, 0x20)  # overload: the servo shuts itself down
        assert core.cycle() is None
        assert core.state is DriverState.FAULT
        assert (
            "servo 2" in core.fault and "overload" in core.fault and core.hardware_errors[2] == 0x20
        )
        # The servo in overload shut itself down; the driver does not release the other jaw.
        assert emu.servos[1].torque_enabled and emu.servos[1].get("Present Current") > 0
        core.reset()  # reboots servo 2, configures both again
        assert any(t.name == "REBOOT" and t.dxl_id == 2 for t in emu.transactions)
        assert core.state is DriverState.RUNNING and emu.servos[2].hardware_error == 0
        assert emu.servos[2].torque_enabled and emu.servos[2].get("Bus Watchdog") == 0


def test_eeprom_is_locked_while_torque_is_on_in_the_emulator():
    with emulated_core() as (emu, core):
        with pytest.raises(Exception, match="not available|Access|access"):
            core.bus.write(1, ct.OPERATING_MODE, 3)
        assert emu.servos[1].get("Operating Mode") == 0


def test_a_missing_port_is_named():
    from regrasp_common.sections.hardware import Hardware
    from regrasp_hardware.dynamixel.gripper import GripperDriverCore, GripperSettings

    core = GripperDriverCore(
        GripperSettings.from_section(Hardware(gripper_port="/dev/does-not-exist"))
    )
    with pytest.raises(DynamixelCommError, match="/dev/does-not-exist"):
        core.start()


def test_a_bus_that_goes_silent_is_a_fault_that_keeps_the_grip():
    with emulated_core(max_comm_failures=3) as (emu, core):
        core.set_command([1.1, 1.1], now=0.0)
        core.cycle()
        emu.go_silent()  # a cut cable: nothing reaches the servos, nothing answers
        for _ in range(3):
            assert core.cycle() is None
        assert core.state is DriverState.FAULT and "communication lost" in core.fault
        time.sleep(0.3)
        assert emu.servos[1].get("Present Current") == round(1.0 / ct.CURRENT_UNIT_A)
        assert emu.servos[1].torque_enabled and emu.servos[2].torque_enabled


def test_a_port_that_vanishes_is_a_fault_not_an_exception():
    """A USB adapter pulled out: pyserial raises on the port; the core names it, keeps going."""
    with emulated_core() as (emu, core):
        core.set_command([1.1, 1.1], now=0.0)
        core.cycle()
        emu.vanish()
        assert emu.gone
        for _ in range(3):
            assert core.cycle() is None  # no exception escapes
        assert core.state is DriverState.FAULT and "port gone" in core.fault
        assert emu.servos[1].get("Present Current") == round(1.0 / ct.CURRENT_UNIT_A)


def test_a_bus_read_waits_for_its_answer_instead_of_polling():
    """The SDK's receive loop calls readPort until the packet is whole or its time is up; its own
    port returns at once (timeout 0), so an answer 30 ms away cost tens of thousands of calls, a
    core spinning. The bus's port waits in select(2): a handful of calls, the bytes as they come."""
    import os
    import pty
    import threading

    from regrasp_hardware.dynamixel import bus as bus_mod

    master, slave = pty.openpty()
    try:
        port = bus_mod._WaitingPortHandler(os.ttyname(slave))
        assert port.setBaudRate(1_000_000)
        calls = []
        read = port.readPort

        def counted(length):
            calls.append(length)
            return read(length)

        port.readPort = counted
        port.setPacketTimeoutMillis(60.0)
        threading.Timer(0.03, lambda: os.write(master, b"\x01\x02\x03")).start()
        got = b""
        while len(got) < 3 and not port.isPacketTimeout():
            got += port.readPort(3 - len(got))
        assert got == b"\x01\x02\x03"
        assert len(calls) < 10, len(calls)
        # nothing coming: it waits out the deadline, and returns no bytes
        port.setPacketTimeoutMillis(20.0)
        calls.clear()
        while not port.isPacketTimeout():
            assert port.readPort(1) == b""
        assert len(calls) < 10, len(calls)
        port.closePort()
    finally:
        os.close(master)
        os.close(slave)

"""Shared pieces of the hardware tests (not a test module)."""

from __future__ import annotations

import contextlib

from regrasp_common.sections.hardware import Hardware
from regrasp_hardware.dynamixel import bus as dxl_bus
from regrasp_hardware.dynamixel.gripper import GripperDriverCore, GripperSettings
from regrasp_hardware.emulator.pty_bus import EmulatedBus

TEST_LATENCY_S = 0.01  # the SDK then gives up on a missing answer after ~22 ms instead of ~34 ms


@contextlib.contextmanager
def emulated_core(**overrides):
    """An EmulatedBus with servos 1 and 2 and a started GripperDriverCore on its pty."""
    old = dxl_bus.dynamixel_sdk.port_handler.LATENCY_TIMER
    dxl_bus.set_packet_latency(TEST_LATENCY_S)
    with EmulatedBus([1, 2]) as emu:
        hw = Hardware(gripper_port=emu.port, **overrides)
        core = GripperDriverCore(GripperSettings.from_section(hw))
        try:
            core.start()
            yield emu, core
        finally:
            core.close()
            dxl_bus.dynamixel_sdk.port_handler.LATENCY_TIMER = old

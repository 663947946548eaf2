"""The jaws' actuators: one section for every node between a jaw torque and a pad force (the
simulator, the gripper torque driver, the Dynamixel driver and its emulator)."""

from __future__ import annotations

from dataclasses import dataclass

from regrasp_common.spec import spec


@dataclass(frozen=True)
class Jaws:
    """Each jaw is a servo whose finger meets the bar `lever_arm` from the servo's axis: a torque
    tau presses the pad with tau / lever_arm (regrasp_common.jaws), and each jaw gives f_N / 2."""

    lever_arm: float = spec(
        "Lever arm from a jaw servo's axis to its pad: pad force = torque / lever arm",
        unit="m",
        lo=1e-3,
        hi=0.5,
        default=0.05,
    )
    torque_limit: float = spec(
        "Largest torque of each jaw servo (Dynamixel MX-106R stall at 12 V: 8.4 N m)",
        unit="N m",
        lo=0.0,
        lo_open=True,
        hi=100.0,
        default=8.4,
    )

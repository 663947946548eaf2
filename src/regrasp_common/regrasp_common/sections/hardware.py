"""Section of the hardware drivers (Dynamixel gripper, camera source)."""
from __future__ import annotations

from dataclasses import dataclass

from regrasp_common.config import spec


@dataclass(frozen=True)
class Hardware:
    gripper_port: str = spec("Serial port of the Dynamixel bus", default="/dev/ttyUSB0")

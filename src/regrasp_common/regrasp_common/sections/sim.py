"""Sections of the PyBullet simulator and its camera."""
from __future__ import annotations

from dataclasses import dataclass

from regrasp_common.config import spec


@dataclass(frozen=True)
class Sim:
    arm: str = spec("Arm model: planar3 (3-DOF, vertical plane) or iiwa (KUKA LBR iiwa 7R)", default="planar3")
    physics_dt: float = spec("Fixed physics step", unit="s", lo=1e-5, hi=0.01, default=0.001)

    def check(self, cfg) -> None:
        from regrasp_common.config import ConfigError
        if self.arm not in ("planar3", "iiwa"):
            raise ConfigError(f"sim.arm = {self.arm!r} is not one of planar3, iiwa")


@dataclass(frozen=True)
class Camera:
    rate: float = spec("Camera frame rate in sim time", unit="Hz", lo=1.0, hi=2000.0, default=200.0)
    width: int = spec("Image width", unit="px", lo=16, hi=4096, default=320)
    height: int = spec("Image height", unit="px", lo=16, hi=4096, default=240)

"""Section of the hardware drivers (Dynamixel MX-106 gripper, camera source).

Every key has a default so that the reference config files need not list the section; the real
servos' values live in config/hardware_mx106.yaml, passed as a second --params-file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from regrasp_common.errors import ConfigError
from regrasp_common.spec import spec

# Placeholder calibration of an MX-106(2.0) jaw: output torque against motor current. The
# datasheet's 8.4 N m at 5.2 A is a transient stall peak; the steady torque per ampere is lower and
# has a friction dead band near zero. Measure yours (docs/hardware.md) and put it in
# hardware_mx106.yaml.
DEFAULT_CALIBRATION_CURRENT = [0.0, 0.2, 0.5, 1.0, 2.0, 3.0, 4.0, 5.2]
DEFAULT_CALIBRATION_TORQUE = [0.0, 0.05, 0.4, 1.1, 2.5, 3.9, 5.2, 6.8]


@dataclass(frozen=True)
class Hardware:
    # Dynamixel bus
    gripper_port: str = spec(
        "Serial port of the Dynamixel bus (U2D2: /dev/ttyUSB0)", default="/dev/ttyUSB0"
    )
    gripper_baudrate: int = spec(
        "Bus baud rate; the servos' Baud Rate register must match",
        unit="bit/s",
        lo=9600,
        hi=4500000,
        default=1000000,
    )
    gripper_ids: list[int] = spec(
        "Dynamixel ids of the [left, right] jaw servos", lo=0, hi=252, length=2, default=[1, 2]
    )
    gripper_direction: list[int] = spec(
        "Per servo: +1 if positive goal current closes the jaw, -1 if it opens",
        lo=-1,
        hi=1,
        length=2,
        default=[1, -1],
    )
    gripper_zero_position: list[int] = spec(
        "Per servo: Present Position (ticks) at jaw joint position 0",
        lo=-1048575,
        hi=1048575,
        length=2,
        default=[2048, 2048],
    )
    joint_names: list[str] = spec(
        "Jaw joint names, [left, right], as in the URDF",
        length=2,
        default=["jaw_left_joint", "jaw_right_joint"],
    )
    # Current-to-torque calibration (one table for both jaws, applied through gripper_direction)
    calibration_current: list[float] = spec(
        "Calibration: motor current, increasing from 0",
        unit="A",
        lo=0.0,
        hi=10.0,
        default=DEFAULT_CALIBRATION_CURRENT,
    )
    calibration_torque: list[float] = spec(
        "Calibration: jaw torque at each calibration_current, increasing from 0",
        unit="N m",
        lo=0.0,
        hi=20.0,
        default=DEFAULT_CALIBRATION_TORQUE,
    )
    current_limit: float = spec(
        "Current Limit written to the servos; goal currents are clamped to it",
        unit="A",
        lo=0.0,
        lo_open=True,
        hi=6.87,
        default=5.2,
    )
    # Timing and faults
    cycle_rate: float = spec(
        "Bus cycles per second (sync write + sync read), wall clock",
        unit="Hz",
        lo=1.0,
        hi=2000.0,
        default=500.0,
    )
    cycle_on_command: bool = spec(
        "Also run a bus cycle on every jaw command (lockstep with the controller)", default=False
    )
    command_timeout: float = spec(
        "Silence after which the driver reports that it holds the last command",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=10.0,
        default=0.1,
    )
    bus_watchdog: float = spec(
        "BUS Watchdog of the servos: they stop (the jaws open) when the bus is silent this long "
        "(20 ms steps, up to 2.54); 0: off, so a servo that loses its host keeps its last goal "
        "current and the grip (docs/hardware.md)",
        unit="s",
        lo=0.0,
        hi=2.54,
        default=0.0,
    )
    release_on_stop: bool = spec(
        "Turn the servos' torque off when the driver stops (Ctrl-C, SIGTERM); false: a clamping "
        "jaw is left at its last command, at least safe_force, with torque on (the servos hold "
        "after the driver exits, so stopping it does not drop the bar)",
        default=False,
    )
    safe_force: float = spec(
        "Least pad normal force a clamping jaw keeps on command silence and in a bus fault; 0: "
        "the params file's catch.normal_force",
        unit="N",
        lo=0.0,
        hi=500.0,
        default=0.0,
    )
    max_comm_failures: int = spec(
        "Consecutive failed bus cycles before the safe state", lo=1, hi=1000, default=3
    )
    health_window: float = spec(
        "The bus-health gate: how far back the driver looks at its bus cycles when it says "
        "whether the bus is flight-ready (no toss is released otherwise)",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=60.0,
        default=1.0,
    )
    health_max_latency: float = spec(
        "The bus-health gate: a bus cycle (write and read) slower than this within "
        "health_window makes the bus not flight-ready",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=10.0,
        default=0.1,
    )
    packet_latency: float = spec(
        "Latency the SDK allows for a status packet (its LATENCY_TIMER; "
        "set the USB adapter's latency_timer to match)",
        unit="s",
        lo=0.0,
        hi=0.1,
        default=0.016,
    )
    joint_states_topic: str = spec(
        "Topic of the jaw JointState (a second publisher beside the arm's; relative names sit in "
        "the node's namespace)",
        default="joint_states",
    )
    # Camera source
    camera_source: str = spec(
        "Camera: a V4L2 device index ('0') or path ('/dev/video0'), or a video file", default="0"
    )
    # (its frame rate is camera.rate: one fact, config.ONE_CAMERA_FACT)
    camera_width: int = spec("Image width (0: as delivered)", unit="px", lo=0, hi=8192, default=0)
    camera_height: int = spec("Image height (0: as delivered)", unit="px", lo=0, hi=8192, default=0)
    camera_frame_id: str = spec("frame_id of the images", default="camera_optical_frame")
    camera_calibration: str = spec(
        "camera_info YAML (ROS camera_calibration format); '' for defaults", default=""
    )
    camera_loop: bool = spec("Restart a video file at its end instead of stopping", default=False)

    def __post_init__(self):
        ids = list(self.gripper_ids)
        if ids[0] == ids[1]:
            raise ConfigError(f"hardware.gripper_ids = {ids}: the two jaws need different ids")
        for d in self.gripper_direction:
            if d not in (-1, 1):
                raise ConfigError(
                    f"hardware.gripper_direction = {list(self.gripper_direction)}: "
                    "each value must be +1 or -1"
                )
        cur, tau = list(self.calibration_current), list(self.calibration_torque)
        if len(cur) != len(tau) or len(cur) < 2:
            raise ConfigError(
                f"hardware.calibration_current ({len(cur)} values) and "
                f"hardware.calibration_torque ({len(tau)} values) must have the same "
                "length, at least 2"
            )
        if cur[0] != 0.0 or tau[0] != 0.0:
            raise ConfigError(
                f"hardware calibration must start at (0 A, 0 N m), got ({cur[0]}, {tau[0]})"
            )
        for name, vals in (("calibration_current", cur), ("calibration_torque", tau)):
            for a, b in zip(vals[:-1], vals[1:], strict=True):
                if not b > a:
                    raise ConfigError(
                        f"hardware.{name} = {vals} must increase strictly ({a} then {b})"
                    )
        if cur[-1] < self.current_limit and not math.isclose(cur[-1], self.current_limit):
            raise ConfigError(
                f"hardware.calibration_current ends at {cur[-1]} A, below "
                f"hardware.current_limit = {self.current_limit} A: extend the table"
            )
        if (
            self.camera_width * self.camera_height == 0
            and self.camera_width + self.camera_height != 0
        ):
            raise ConfigError(
                f"hardware.camera_width = {self.camera_width} and camera_height = "
                f"{self.camera_height}: set both or neither"
            )

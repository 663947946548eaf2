"""Sections of the PyBullet simulator and its camera (see docs/sim.md)."""

from __future__ import annotations

from dataclasses import dataclass

from regrasp_common.errors import ConfigError
from regrasp_common.physics import G
from regrasp_common.spec import spec

ARMS = ("planar3", "iiwa")
ARM_INTERFACES = ("velocity", "effort")
BAR_SECTIONS = ("cylinder", "square")


@dataclass(frozen=True)
class Sim:
    arm: str = spec(
        "Arm model: planar3 (3-DOF, vertical plane) or iiwa (KUKA LBR iiwa 7R)",
        default="planar3",
        choices=ARMS,
    )
    physics_dt: float = spec("Fixed physics step", unit="s", lo=1e-5, hi=0.01, default=0.001)
    control_period: float = spec(
        "Control period: the sim steps this much sim time per lockstep cycle "
        "and publishes /joint_states once per period; a multiple of physics_dt",
        unit="s",
        lo=1e-5,
        hi=0.1,
        default=0.001,
    )
    solver_iterations: int = spec("Bullet solver iterations per step", lo=10, hi=1000, default=100)
    gravity: float = spec("Gravity g, along -z", unit="m/s^2", lo=0.0, hi=100.0, default=G)
    arm_command_interface: str = spec(
        "Meaning of /arm_controller/commands: velocity (rad/s) or effort (N m)",
        default="velocity",
        choices=ARM_INTERFACES,
    )
    arm_start_pose: list[float] = spec(
        "Arm start pose, URDF order of the arm joints; empty: the description's START_POSE",
        unit="rad",
        default=[],
    )
    velocity_position_gain: float = spec(
        "Position term of the velocity interface: the drive tracks the "
        "integral of the commanded velocity with this gain, as an "
        "industrial drive does (and holds its place under load)",
        unit="1/s",
        lo=0.0,
        hi=1000.0,
        default=50.0,
    )
    lockstep: bool = spec(
        "Lockstep: step one control period only once a new message has arrived on "
        "both command topics (or lockstep_timeout passed); false: free-running",
        default=True,
    )
    lockstep_timeout: float = spec(
        "Wall time the lockstep waits for the commands of a period before it "
        "steps anyway (the watchdog then applies)",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=60.0,
        default=0.5,
    )
    real_time_factor: float = spec(
        "Free-running speed: sim time over wall time (0: as fast as possible)",
        lo=0.0,
        hi=1000.0,
        default=1.0,
    )
    wall_clock: bool = spec(
        "Free-running on the system clock (real time): sim time follows the system time at "
        "real-time factor 1 and stamps every message with it, as a robot's drivers do; no /clock "
        "(the other nodes run with use_sim_time false). Needs lockstep false",
        default=False,
    )
    render_worker: bool = spec(
        "Render the camera's exposures in a process of its own (the same frames; the render's "
        "CPU, a fifth of a core at 200 Hz, off the simulator's process, as a real camera costs the "
        "robot's computer nothing for its exposure). Real time sets it; lockstep renders in the "
        "simulator's process",
        default=False,
    )
    ground_truth_rate: float = spec(
        "Rate of the ground truth topic (for judging and reports, never for control); 0: every "
        "control period. A change of in_jaws goes out at once whatever the rate. Real time sets "
        "200 Hz: at 1 kHz it is one publication and two deliveries per period that only the "
        "observer and the recorder read",
        unit="Hz",
        lo=0.0,
        hi=100000.0,
        default=0.0,
    )
    command_timeout: float = spec(
        "Watchdog: with no good command for this long (sim time) the arm "
        "joints hold their place; the jaws keep their last torque",
        unit="s",
        lo=0.0,
        lo_open=True,
        hi=10.0,
        default=0.05,
    )
    jaw_open_half_width: float = spec(
        "Pad inner face to the gripper centre with the jaws fully open",
        unit="m",
        lo=1e-3,
        hi=0.3,
        default=0.03,
    )
    jaw_pad_height: float = spec("Pad size along the bar", unit="m", lo=1e-3, hi=0.3, default=0.03)
    jaw_pad_depth: float = spec(
        "Pad size along the approach axis", unit="m", lo=1e-3, hi=0.2, default=0.03
    )
    reset_jaw_torque: float = spec(
        "Jaw torque each jaw holds the bar with after a reset, until a gripper command arrives",
        unit="N m",
        lo=0.0,
        hi=100.0,
        default=1.0,
    )
    slip_speed_threshold: float = spec(
        "Slip speed above which the pads' friction is nu instead of mu "
        "(Bullet has one coefficient for sticking and sliding)",
        unit="m/s",
        lo=0.0,
        lo_open=True,
        hi=1.0,
        default=0.005,
    )
    bar_guided: bool = spec(
        "Keep the bar on the gripper's vertical axis with a prismatic guide (the "
        "paper's assumption); false: a free body",
        default=True,
    )
    bar_section: str = spec(
        "Bar cross-section: cylinder (radius) or square (half width)",
        default="cylinder",
        choices=BAR_SECTIONS,
    )
    seed: int = spec(
        "Seed of the camera's pixel noise, its drops and jitter, and of the run's draws of the "
        "world (arm gain, friction phase: those the 1-D plant draws for the same seed)",
        lo=0,
        hi=2**31 - 1,
        default=0,
    )

    def check(self, cfg) -> None:
        if self.wall_clock and (self.lockstep or self.real_time_factor != 1.0):
            raise ConfigError(
                f"sim.wall_clock needs sim.lockstep false and sim.real_time_factor 1 (got "
                f"lockstep {self.lockstep}, real_time_factor {self.real_time_factor})"
            )
        n = self.control_period / self.physics_dt
        if abs(n - round(n)) > 1e-6 or round(n) < 1:
            raise ConfigError(
                f"sim.control_period = {self.control_period} s is not a whole multiple of "
                f"sim.physics_dt = {self.physics_dt} s"
            )
        if cfg is not None and getattr(cfg, "bar", None) is not None:
            if cfg.bar.radius >= self.jaw_open_half_width:
                raise ConfigError(
                    f"bar.radius = {cfg.bar.radius} m does not fit in the open jaws "
                    f"(sim.jaw_open_half_width = {self.jaw_open_half_width} m)"
                )

    @property
    def steps_per_period(self) -> int:
        return int(round(self.control_period / self.physics_dt))


@dataclass(frozen=True)
class Camera:
    # The camera's rate and latency are one fact for everyone (config.ONE_CAMERA_FACT): the
    # simulator's and the 1-D plant's camera have them, and the controller is told them.
    rate: float = spec(
        "Camera frame rate: the simulator's and the 1-D plant's camera, and the rate the "
        "controller is told (its discrete-time LQR and staleness limits follow it)",
        unit="Hz",
        lo=1.0,
        hi=2000.0,
        default=200.0,
    )
    width: int = spec("Image width", unit="px", lo=16, hi=4096, default=320)
    height: int = spec("Image height", unit="px", lo=16, hi=4096, default=240)
    fov: float = spec("Vertical field of view", unit="deg", lo=5.0, hi=120.0, default=50.0)
    framing_margin: float = spec(
        "Extra view beyond the bar's reach of L above and below the jaws, as a "
        "fraction of L: sets the camera's distance",
        lo=0.0,
        hi=2.0,
        default=0.1,
    )
    latency: float = spec(
        "Delay from exposure to delivery (the stamp stays the exposure time): the plant's "
        "camera has it where realism.camera_latency is on; the controller is told it always",
        unit="s",
        lo=0.0,
        hi=1.0,
        default=0.0,
    )
    pixel_noise: float = spec(
        "Standard deviation of Gaussian pixel noise, 8-bit intensity units",
        lo=0.0,
        hi=128.0,
        default=0.0,
    )
    enabled: bool = spec("Render and publish images", default=True)

    def check(self, cfg) -> None:
        if cfg is not None and getattr(cfg, "sim", None) is not None:
            # Any rate: frames are rendered at the physics step nearest each exposure
            # (regrasp_sim.camera_schedule), so at most one per physics step.
            if self.rate * cfg.sim.physics_dt > 1.0 + 1e-9:
                raise ConfigError(
                    f"camera.rate = {self.rate} Hz is faster than one frame per physics step "
                    f"(sim.physics_dt = {cfg.sim.physics_dt} s: at most "
                    f"{1.0 / cfg.sim.physics_dt:g} Hz)"
                )

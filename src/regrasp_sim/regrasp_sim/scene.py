"""The plant, ROS-free: a PyBullet world with an arm, torque-driven jaws, the bar and an eye-in-hand
camera.

    scene = Scene(bar, friction, sim, camera)      # regrasp_common.sections dataclasses
    scene.reset(y=0.05)                            # bar in the closed jaws, arm at its start pose
    scene.set_arm_command([0.0, 0.0, 0.0])         # rad/s (velocity interface) or N m (effort)
    scene.set_jaw_efforts([4.0, 4.0])              # N per jaw joint (pad force), positive closes
    scene.set_jaw_torques([0.2, 0.2])              # or N m per jaw servo, the same with 5 cm
    scene.step_period()                            # one control period of fixed physics steps
    scene.joint_state(); scene.ground_truth(); scene.render()

With `expose=True` the scene renders on the camera's own schedule (regrasp_sim.camera_schedule:
the physics step nearest each exposure, at any rate) and keeps the frames until `take_frames()`.

Physics choices (measured; the measurements are in docs/sim.md, "Physics"):
- friction between the jaws and the bar is Bullet's contact friction alone. Bullet multiplies the
  two bodies' coefficients: the bar is 1.0 and the pads carry the coefficient; it has one
  coefficient for sticking and sliding, so the pads switch to nu while the bar slips faster than
  sim.slip_speed_threshold and to mu below it. Pyramid friction (enableConeFriction=0) so all of it
  acts along the bar; restitution 0, no damping on any body.
- f_N is the paper's normal force; each jaw presses with f_N / 2 = torque / lever arm. A jaw
  command on the topic is that pad force (N, the prismatic joint's effort); the simulated servo
  applies torque = force * jaws.lever_arm (regrasp_common.jaws), clamped to jaws.torque_limit.
- the bar's guide is a prismatic constraint from the gripper's contact frame to the bar: it follows
  the gripper's horizontal place and keeps the bar on the gripper's z axis, free along it.
- every reset rebuilds the world, so that a run is repeatable for given commands.

Real parts (the config's `realism` section, docs/hardware_models.md), on the plant's side only: the
arm's joint velocity commands go through its profile (regrasp_sim.arm_drive), the jaws' torque
through the servos' bus, current steps, gearbox friction and current loop
(regrasp_common.imperfections.JawResponse), the pads' mu and nu vary along the bar, and a blurred
frame shows the bar half an exposure after its stamp. The run's draws (arm gain, friction phase)
come from sim.seed as the 1-D plant's come from its seed.
"""

from __future__ import annotations

import math
import random
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet as pb

from regrasp_common.arm_profiles import INF
from regrasp_common.config import (
    Bar,
    Camera,
    Friction,
    Jaws,
    Sim,
)  # the sections, via the loader (no import cycle)
from regrasp_common.errors import ConfigError
from regrasp_common.imperfections import (
    JawResponse,
    arm_profile_of,
    bar_surface,
    camera_spec,
    draw_world,
    jaw_spec,
)
from regrasp_common.jaws import jaw_torque, normal_force_of, pad_force, pad_torque
from regrasp_common.physics import G
from regrasp_common.spec import check_choices
from regrasp_description import (
    ARM_JOINTS,
    JAW_JOINTS,
    JAW_LINKS,
    START_POSE,
    TIP_FRAME,
    JawGeometry,
    urdf_path,
)
from regrasp_description.urdf_gen import DEFAULT_JAW, camera_distance
from regrasp_sim.arm_drive import ArmDrive
from regrasp_sim.camera_schedule import CameraSchedule

# Tracker convention for marker colours (docs/architecture.md): never change one without the
# tracker.
TOP_MARKER_RGB = (255, 0, 0)
BOTTOM_MARKER_RGB = (0, 0, 255)
CONTACT_MARKER_RGB = (0, 255, 0)
BAR_RGB = (204, 204, 204)
BACKGROUND_RGB = (20, 20, 24)

BAR_FRICTION = 1.0  # Bullet multiplies coefficients: the pads carry mu or nu
CAMERA_NEAR_CLEARANCE = 0.1  # m in front of the bar's axis: near clipping plane
CAMERA_FAR_CLEARANCE = 0.02  # m behind the pads' contact faces: the arm behind the jaws is clipped


# `--inject toss_scale`: a jaw command that takes the normal force from one that holds the bar
# against gravity (true mass and mu) to one that cannot opens the jaws (a release), and a gripper
# moving up faster than RELEASE_SPEED (m/s) makes it a toss's release. (A release may step down
# through a smaller clamp first, as the controller's release on braking does.)
RELEASE_SPEED = 0.05


class CommandError(ValueError):
    """A command that cannot be applied (wrong length, not finite); the last good one stands."""


@dataclass(frozen=True)
class CameraModel:
    """Pinhole camera fixed to the gripper frame, looking along -x of `gripper_contact` at the jaws.

    Optical frame: z forward (= -x of the gripper), x right (= +y of the gripper: the left jaw
    appears on the right), y down (= -z). Pixel coordinates follow ROS CameraInfo / OpenCV: (0, 0)
    is the centre of the top-left pixel. The contact point projects to (cx, cy) at every pose.
    """

    width: int
    height: int
    fov_deg: float
    distance: float  # m from the camera to the contact point along the gripper's x axis
    near: float
    far: float

    @property
    def fy(self) -> float:
        return (self.height / 2.0) / math.tan(math.radians(self.fov_deg) / 2.0)

    @property
    def fx(self) -> float:
        return self.fy  # square pixels: the projection's aspect is width / height

    # TinyRenderer samples pixel i at window coordinate i (not i + 0.5) and flips rows, so the
    # principal point of the images it renders is (W/2, H/2 - 1) in the pixel-centre convention
    # (measured: test_sim_camera checks it at several sizes).
    @property
    def cx(self) -> float:
        return self.width / 2.0

    @property
    def cy(self) -> float:
        return self.height / 2.0 - 1.0

    @property
    def K(self) -> list[float]:
        return [self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0]

    @property
    def P(self) -> list[float]:
        return [self.fx, 0.0, self.cx, 0.0, 0.0, self.fy, self.cy, 0.0, 0.0, 0.0, 1.0, 0.0]

    def project(self, p_gripper) -> np.ndarray:
        """Pixel (u, v) of a point given in the gripper_contact frame."""
        x, y, z = np.asarray(p_gripper, dtype=float)
        depth = self.distance - x
        return np.array([self.cx + self.fx * y / depth, self.cy - self.fy * z / depth])

    def projection_matrix(self, columns: tuple[int, int] | None = None) -> list[float]:
        """The OpenGL projection of the whole image, or of the sub-window of pixel columns
        [c0, c1): the whole frustum cut at those columns, so that each pixel samples the scene
        where it does in the whole image."""
        if columns is None or columns == (0, self.width):
            return pb.computeProjectionMatrixFOV(
                self.fov_deg, self.width / self.height, self.near, self.far
            )
        c0, c1 = columns
        top = self.near * math.tan(math.radians(self.fov_deg) / 2.0)
        right = top * self.width / self.height
        left_c = -right + 2.0 * right * c0 / self.width
        right_c = -right + 2.0 * right * c1 / self.width
        return pb.computeProjectionMatrix(left_c, right_c, -top, top, self.near, self.far)


def camera_model(bar: Bar, camera: Camera, jaw: JawGeometry = DEFAULT_JAW) -> CameraModel:
    """Frame the whole bar for every y in [0, L]: it reaches L above and below the contact point."""
    distance = camera_distance(bar.length, bar.radius, camera.fov, camera.framing_margin)
    near = max(distance - CAMERA_NEAR_CLEARANCE, 0.01)
    far = distance + jaw.pad_depth / 2.0 + CAMERA_FAR_CLEARANCE
    return CameraModel(camera.width, camera.height, camera.fov, distance, near, far)


@dataclass
class MarkerPixels:
    """True pixel places (u, v) of the markers: bar top end (red), bottom end (blue), jaw contact
    (green).

    The end markers are spheres of the bar's radius centred on the bar's end points, so the centroid
    of a marker's pixels is the end point's projection; the contact marker is the pads' front faces,
    symmetric about the contact point, so its centroid is the contact point's projection.
    """

    top: np.ndarray
    bottom: np.ndarray
    contact: np.ndarray


@dataclass
class CameraFrame:
    image: np.ndarray  # (height, width, 3) uint8 rgb8
    stamp: float  # sim time of capture, s
    markers: MarkerPixels
    y: float  # true y at capture


@dataclass
class GroundTruth:
    stamp: float
    y: float
    y_dot: float
    gripper_height: float
    gripper_velocity: float
    bar_position: np.ndarray  # world, bar centre
    bar_orientation: np.ndarray  # quaternion x, y, z, w
    in_jaws: bool


@dataclass
class JointSample:
    names: list[str]
    position: list[float]
    velocity: list[float]
    effort: list[float]  # arm: N m; jaws: the servo torque in N m (what their command is)


def jaw_geometry(sim: Sim) -> JawGeometry:
    return JawGeometry(
        open_half_width=sim.jaw_open_half_width,
        pad_height=sim.jaw_pad_height,
        pad_depth=sim.jaw_pad_depth,
    )


def bar_urdf(bar: Bar, section: str) -> str:
    """The bar: collision of the true length; grey body and red/blue end spheres as visuals."""
    L, m, r = bar.length, bar.mass, bar.radius
    if section == "cylinder":

        def geo(length: float) -> str:
            return f'<cylinder radius="{r!r}" length="{length!r}"/>'

        ixx = m * (3 * r * r + L * L) / 12.0
        izz = m * r * r / 2.0
    else:

        def geo(length: float) -> str:
            return f'<box size="{2 * r!r} {2 * r!r} {length!r}"/>'

        ixx = m * (4 * r * r + L * L) / 12.0
        izz = m * (8 * r * r) / 12.0
    # The grey body stops one marker radius short of each end, so that the end spheres are never
    # partly hidden by it and their pixel centroid is the end point.
    body = max(L - 2 * r, 1e-4)

    def rgba(c):
        return " ".join(f"{v / 255:.6g}" for v in c) + " 1"

    return (
        f'<?xml version="1.0"?><robot name="bar"><link name="bar">'
        f'<inertial><mass value="{m!r}"/><inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{ixx!r}" '
        f'iyz="0" izz="{izz!r}"/></inertial>'
        f'<visual><geometry>{geo(body)}</geometry><material name="body"><color '
        f'rgba="{rgba(BAR_RGB)}"/></material></visual>'
        f'<visual><origin xyz="0 0 {L / 2!r}"/><geometry><sphere radius="{r!r}"/></geometry>'
        f'<material name="top"><color rgba="{rgba(TOP_MARKER_RGB)}"/></material></visual>'
        f'<visual><origin xyz="0 0 {-L / 2!r}"/><geometry><sphere radius="{r!r}"/></geometry>'
        f'<material name="bottom"><color rgba="{rgba(BOTTOM_MARKER_RGB)}"/></material></visual>'
        f"<collision><geometry>{geo(L)}</geometry></collision></link></robot>"
    )


# sim.seed as a SeedSequence entropy word (non-negative)
_SEED_MASK = (1 << 63) - 1


def world_of(realism, seed: int):
    """The run's draws (arm gain, tilt, friction phase) for `sim.seed`: those of the 1-D plant
    for the same seed, from the same stream."""
    return draw_world(realism, random.Random(f"world-{seed}"))


def bar_tilt(world, seed: int) -> float:
    """The run's tilt (rad) of the bar about the jaws' closing axis (gripper y; positive: the top
    end towards the camera): in the pads' plane, where a clamped round bar can turn and still lie
    flat on both pads. Its size is the world's draw; its side, towards the camera or away from it,
    comes from a stream of its own, so the 1-D plant's draws stay as they are."""
    side = random.Random(f"tilt-side-{seed}").choice((-1.0, 1.0))
    return side * math.radians(world.tilt_deg)


def _camera_only_visuals(urdf: str) -> str:
    """The arm's URDF with visual and collision shapes only on the jaws.

    The camera's far plane lies just behind the pads, so nothing else of the arm can appear in an
    image, yet TinyRenderer would transform every mesh of it each frame (and draws a link's
    collision shapes where it has no visual). Nothing but the pads may touch the bar, and the arm
    has no self-collision or floor, so the other collision shapes have no use. Kinematics and
    inertias are untouched.
    """
    robot = ET.fromstring(urdf)
    for link in robot.iter("link"):
        if link.get("name") not in JAW_LINKS:
            for shape in link.findall("visual") + link.findall("collision"):
                link.remove(shape)
    return ET.tostring(robot, encoding="unicode")


def _check_values(name: str, values, n: int) -> np.ndarray:
    try:
        arr = np.asarray(list(values), dtype=float)
    except (TypeError, ValueError) as exc:
        raise CommandError(f"{name}: values {values!r} are not numbers") from exc
    if arr.shape != (n,):
        raise CommandError(f"{name}: expected {n} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise CommandError(f"{name}: non-finite value in {arr.tolist()}")
    return arr


@dataclass
class _Handles:
    arm: int = -1
    bar: int = -1
    guide: int = -1
    arm_idx: list[int] = field(default_factory=list)
    jaw_idx: list[int] = field(default_factory=list)
    contact_idx: int = -1
    movable_idx: list[int] = field(default_factory=list)  # the Jacobian's columns
    arm_cols: list[int] = field(default_factory=list)  # the arm joints' among them
    effort_limit: np.ndarray = field(default_factory=lambda: np.zeros(0))


class Scene:
    """One PyBullet client (DIRECT) holding the arm, the jaws, the bar and the camera."""

    def __init__(
        self,
        bar: Bar,
        friction: Friction,
        sim: Sim,
        camera: Camera,
        expose: bool = False,
        jaws: Jaws | None = None,
        realism=None,
        accel_limit: float = INF,
    ):
        """`realism`: the config's Realism section (None: ideal parts); `accel_limit`: the arm's
        nominal acceleration limit (gripper.max_accel) where its profile has none."""
        check_choices("sim", sim)  # a Sim built in code, not read from a file
        sim.check(None)
        if bar.radius >= sim.jaw_open_half_width:
            raise ValueError(
                f"bar.radius = {bar.radius} m does not fit in the open jaws "
                f"(sim.jaw_open_half_width = {sim.jaw_open_half_width} m)"
            )
        if friction.mu < friction.nu:
            raise ValueError(f"friction.mu = {friction.mu} is below friction.nu = {friction.nu}")
        self.bar_cfg, self.friction, self.sim, self.camera_cfg = bar, friction, sim, camera
        self.jaws = jaws if jaws is not None else Jaws()
        if realism is not None and realism.arm and sim.arm_command_interface != "velocity":
            raise ConfigError(
                f"realism.arm needs sim.arm_command_interface velocity (got "
                f"{sim.arm_command_interface!r}): the arm profile acts on joint velocity commands"
            )
        self.realism = realism
        # the run's draws, from the stream the 1-D plant draws them from for the same seed
        self.world = world_of(realism, sim.seed)
        self.surface = bar_surface(realism, self.world)
        self.tilt = bar_tilt(self.world, sim.seed)
        self._jaw_spec = jaw_spec(realism, self.world)
        self._arm_profile = arm_profile_of(realism, self.world)
        # Motion blur: a blurred marker's centroid is where the bar was at the exposure's middle
        # (for a steady motion), so the frame shows the state half an exposure after its stamp.
        exposure = camera_spec(realism, camera.rate, camera.latency, 0.0).exposure
        self._blur_steps = int(round(0.5 * exposure / sim.physics_dt))
        self._accel_limit = accel_limit
        self.jaw = jaw_geometry(sim)
        self.arm_joints = list(ARM_JOINTS[sim.arm])
        self.joint_names = self.arm_joints + list(JAW_JOINTS)
        if sim.arm_start_pose:
            if len(sim.arm_start_pose) != len(self.arm_joints):
                raise ValueError(
                    f"sim.arm_start_pose has {len(sim.arm_start_pose)} values; the "
                    f"{sim.arm} arm has {len(self.arm_joints)} joints"
                )
            self.start_pose = np.array(sim.arm_start_pose, dtype=float)
        else:
            self.start_pose = np.array(START_POSE[sim.arm], dtype=float)
        self.cam = camera_model(bar, camera, self.jaw)
        # the columns of the pads' outer corners, open as far as they go: the camera rides on the
        # hand, so they stay where they are in the image (the bar's end markers do not)
        half = self.jaw.open_half_width + self.jaw.pad_thickness
        self._pad_columns = [
            float(self.cam.project([self.jaw.pad_depth / 2.0, side * half, z])[0])
            for side in (-1.0, 1.0)
            for z in (-self.jaw.pad_height / 2.0, self.jaw.pad_height / 2.0)
        ]
        self._tmp = tempfile.TemporaryDirectory(prefix="regrasp_sim_")
        self._urdf = str(Path(self._tmp.name) / "arm.urdf")
        Path(self._urdf).write_text(_camera_only_visuals(urdf_path(sim.arm, self.jaw).read_text()))
        self._bar_urdf = Path(self._tmp.name) / "bar.urdf"
        self._bar_urdf.write_text(bar_urdf(bar, sim.bar_section))
        # The pixel noise of exposure k since the last reset comes from its own stream,
        # (sim.seed, k): a run's frames do not depend on how many the simulator exposed before
        # the reset (in lockstep that number is the wall clock's: the nodes' start), and a render
        # worker draws the same noise from the index alone.
        self._exposures = 0  # exposures since the last reset
        self._noise_index = 0  # the exposure the next render() shows
        self._background = None
        # The camera's schedule: exposures at the physics steps nearest k / rate (any rate).
        self.schedule = (
            CameraSchedule(camera.rate, camera.latency, sim.physics_dt)
            if expose and camera.enabled
            else None
        )
        self._frames: list[CameraFrame] = []
        # scene_kwargs: what a render worker needs to build this scene's twin (render_worker.py)
        self.scene_kwargs = dict(
            bar=bar,
            friction=friction,
            sim=sim,
            camera=camera,
            jaws=self.jaws,
            realism=realism,
            accel_limit=accel_limit,
        )
        self._worker = None  # a render_worker.RenderWorker: exposures rendered in another process
        self._pending_frame: tuple[float, float] | None = None  # (stamp, y) of the worker's frame
        self._next_exposure = 0  # index k of the next exposure
        self._next_exposure_step = 0
        self._cid = pb.connect(pb.DIRECT)
        # the released velocity's factor of `--inject toss_scale` (1: none); set by the sim node
        self.release_scale = 1.0
        self.h = _Handles()
        self.time = 0.0
        self._steps = 0
        self.reset(0.0)

    # -- world --------------------------------------------------------------------------------
    def _build(self) -> None:
        c = self._cid
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0.0, 0.0, -self.sim.gravity, physicsClientId=c)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.sim.physics_dt,
            numSolverIterations=self.sim.solver_iterations,
            enableConeFriction=0,
            deterministicOverlappingPairs=1,
            physicsClientId=c,
        )
        h = _Handles()
        h.arm = pb.loadURDF(
            self._urdf, useFixedBase=True, flags=pb.URDF_USE_IMPLICIT_CYLINDER, physicsClientId=c
        )
        by_name = {}
        limits = {}
        for i in range(pb.getNumJoints(h.arm, physicsClientId=c)):
            info = pb.getJointInfo(h.arm, i, physicsClientId=c)
            by_name[info[1].decode()] = i
            by_name[info[12].decode()] = i  # child link name -> link index
            limits[i] = info[10]
        h.arm_idx = [by_name[n] for n in self.arm_joints]
        h.movable_idx = [
            i
            for i in range(pb.getNumJoints(h.arm, physicsClientId=c))
            if pb.getJointInfo(h.arm, i, physicsClientId=c)[2] != pb.JOINT_FIXED
        ]
        h.arm_cols = [h.movable_idx.index(i) for i in h.arm_idx]
        h.jaw_idx = [by_name[n] for n in JAW_JOINTS]
        h.contact_idx = by_name[TIP_FRAME]
        h.effort_limit = np.array([limits[i] for i in h.arm_idx])
        h.bar = pb.loadURDF(
            str(self._bar_urdf), [0, 0, 0], flags=pb.URDF_USE_IMPLICIT_CYLINDER, physicsClientId=c
        )
        # No hidden damping anywhere; the bar touches only the pads.
        for body in (h.arm, h.bar):
            for link in range(-1, pb.getNumJoints(body, physicsClientId=c)):
                pb.changeDynamics(
                    body,
                    link,
                    linearDamping=0.0,
                    angularDamping=0.0,
                    jointDamping=0.0,
                    restitution=0.0,
                    rollingFriction=0.0,
                    spinningFriction=0.0,
                    physicsClientId=c,
                )
        pb.changeDynamics(h.bar, -1, lateralFriction=BAR_FRICTION, physicsClientId=c)
        for link in range(-1, pb.getNumJoints(h.arm, physicsClientId=c)):
            if link not in h.jaw_idx:
                pb.setCollisionFilterPair(h.arm, h.bar, link, -1, 0, physicsClientId=c)
        self._pad_mu = None
        self._set_pad_friction(self.friction.mu)
        # Default joint motors would lock the jaws: free them (torques are applied every step).
        pb.setJointMotorControlArray(
            h.arm, h.jaw_idx, pb.VELOCITY_CONTROL, forces=[0.0, 0.0], physicsClientId=c
        )
        self.h = h

    def _set_pad_friction(self, coeff: float) -> None:
        if coeff == self._pad_mu:
            return
        for j in self.h.jaw_idx:
            pb.changeDynamics(self.h.arm, j, lateralFriction=coeff, physicsClientId=self._cid)
        self._pad_mu = coeff

    def reset(self, y: float) -> None:
        """The bar at `y` (top end above the contact) in the closed jaws, the arm at its start
        pose."""
        L = self.bar_cfg.length
        if not (math.isfinite(y) and 0.0 <= y <= L):
            raise ValueError(f"reset y = {y!r} m is outside the bar [0, {L}] m")
        self._build()
        c, h = self._cid, self.h
        for i, q in zip(h.arm_idx, self.start_pose, strict=True):
            pb.resetJointState(h.arm, i, float(q), 0.0, physicsClientId=c)
        closed = self.jaw.open_half_width - self.bar_cfg.radius
        for j in h.jaw_idx:
            pb.resetJointState(h.arm, j, closed, 0.0, physicsClientId=c)
        pos, orn = self._contact_pose()
        tilt = pb.getQuaternionFromEuler([0.0, self.tilt, 0.0])  # about the contact frame's y
        _, bar_orn = pb.multiplyTransforms([0, 0, 0], orn, [0, 0, 0], tilt)
        axis = np.reshape(pb.getMatrixFromQuaternion(bar_orn), (3, 3))[:, 2]
        centre = pos + axis * (y - L / 2.0)
        pb.resetBasePositionAndOrientation(h.bar, centre.tolist(), bar_orn, physicsClientId=c)
        pb.resetBaseVelocity(h.bar, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        if self.sim.bar_guided:
            # slides along its own axis, turned by the tilt from the gripper's: the joint axis is
            # in the contact link's frame (the frame orientation turns only the bar), so it is the
            # tilted axis itself, through the contact point
            h.guide = pb.createConstraint(
                h.arm,
                h.contact_idx,
                h.bar,
                -1,
                pb.JOINT_PRISMATIC,
                [math.sin(self.tilt), 0.0, math.cos(self.tilt)],
                [0, 0, 0],
                [0, 0, 0],
                parentFrameOrientation=tilt,
                physicsClientId=c,
            )
            pb.changeConstraint(h.guide, maxForce=1e6, physicsClientId=c)
        self.time = 0.0
        self._steps = 0
        self._q_ref = self.start_pose.copy()
        self._arm_cmd = np.zeros(len(self.arm_joints))
        self._arm_holding = True
        self._jaw_tau = np.full(2, self.sim.reset_jaw_torque)
        self._jaw_applied = self._jaw_tau.copy()  # what the servos realise of it
        f0 = normal_force_of(self.sim.reset_jaw_torque, self.jaws.lever_arm)
        self._jaw_response = None if self._jaw_spec.ideal else JawResponse(self._jaw_spec, f0)
        self._arm_drive = self._new_arm_drive()
        self.releases = 0  # releases seen (toss_scale applied to each)
        self._last_arm_cmd_time = -math.inf
        self._last_jaw_cmd_time = -math.inf
        self._jaw_holding = False
        self._collect_frame()  # a frame of the world before the reset: dropped with the others
        self._frames = []
        self._exposures = 0
        self._next_exposure = 0
        self._next_exposure_step = self._blur_steps
        self._expose_due()

    def render_in_worker(self, worker) -> None:
        """Render every later exposure in `worker` (a render_worker.RenderWorker built from
        `scene_kwargs`): the same frames, the render's CPU off this process.
        The scene closes it."""
        self._worker = worker

    def close(self) -> None:
        if self._worker is not None:
            self._worker.close()
            self._worker = None
        if self._cid >= 0:
            pb.disconnect(self._cid)
            self._cid = -1
        self._tmp.cleanup()

    # -- commands -----------------------------------------------------------------------------
    def set_arm_command(self, values) -> None:
        """Joint velocities (rad/s) or torques (N m), URDF order; raises CommandError, keeps the
        last good."""
        arr = _check_values("arm command", values, len(self.arm_joints))
        if self._arm_holding:
            self._q_ref = self._arm_positions()
        self._arm_cmd = arr
        self._arm_holding = False
        self._last_arm_cmd_time = self.time

    def set_jaw_efforts(self, values) -> None:
        """[F_left, F_right] jaw joint efforts, N: each pad's force along its prismatic joint,
        positive closes (gripper_controller/commands). The servo's torque is F * jaws.lever_arm,
        clamped to the torque limit (set_jaw_torques); raises CommandError, keeps the last good."""
        arr = _check_values("gripper command", values, 2)
        self.set_jaw_torques([pad_torque(f, self.jaws.lever_arm) for f in arr])

    def set_jaw_torques(self, values) -> None:
        """[tau_left, tau_right] servo torques, N m, positive closes; clamped to the torque
        limit."""
        arr = _check_values("gripper command", values, 2)
        injecting = self.release_scale != 1.0  # --inject toss_scale: watch for the release
        held = injecting and self._holds_bar()
        self._jaw_tau = np.clip(arr, -self.jaws.torque_limit, self.jaws.torque_limit)
        if held and not self._holds_bar():
            self._maybe_scale_release()
        self._last_jaw_cmd_time = self.time
        self._jaw_holding = False

    def set_jaw_safe_torque(self, torque: float) -> None:
        """The least torque a clamping jaw keeps when its commands stop for sim.command_timeout (a
        gripper that keeps its grip on link loss); 0: the last command only."""
        if not (math.isfinite(torque) and torque >= 0.0):
            raise CommandError(f"jaw safe torque must be finite and >= 0 N m, got {torque!r}")
        self._jaw_safe_tau = min(float(torque), self.jaws.torque_limit)

    @property
    def jaw_holding(self) -> bool:
        """True while the jaws hold on command silence (see jaw_watchdog)."""
        return self._jaw_holding

    def jaw_watchdog(self) -> bool:
        """No jaw command for sim.command_timeout (after one came): each jaw that clamps (a
        positive torque) keeps at least the safe torque; a jaw opened on purpose (<= 0) stays so."""
        if (
            not self._jaw_holding
            and self.time - self._last_jaw_cmd_time > self.sim.command_timeout
            and math.isfinite(self._last_jaw_cmd_time)
        ):
            safe = getattr(self, "_jaw_safe_tau", 0.0)
            self._jaw_tau = np.where(
                self._jaw_tau > 0.0, np.maximum(self._jaw_tau, safe), self._jaw_tau
            )
            self._jaw_holding = True
        return self._jaw_holding

    def _holds_bar(self) -> bool:
        """Whether the jaws' torques hold the bar against gravity (the plant's true mass, mu)."""
        f_n = normal_force_of(float(np.mean(self._jaw_tau)), self.jaws.lever_arm)
        return self.friction.mu * f_n >= self.bar_cfg.mass * G

    def _maybe_scale_release(self) -> None:
        """The jaws just opened: if the gripper moves up with the bar stuck in them, this is a
        toss's release, and the bar leaves with `release_scale` times its speed along its axis
        (`--inject toss_scale=X`: a plant-side error, the controller is not told)."""
        y, y_dot, pc, vc, pos, orn = self._y_and_rate()
        # (a bar already rising in the jaws is being released too: a release on braking lets it
        # slip up before the jaws open; one sliding down is no toss)
        if vc[2] <= RELEASE_SPEED or y_dot < -self.sim.slip_speed_threshold:
            return
        c = self._cid
        v, w = pb.getBaseVelocity(self.h.bar, physicsClientId=c)
        m = pb.getMatrixFromQuaternion(orn)
        axis = (m[2], m[5], m[8])
        along = sum(v[i] * axis[i] for i in range(3))
        k = (self.release_scale - 1.0) * along
        pb.resetBaseVelocity(
            self.h.bar, [v[i] + k * axis[i] for i in range(3)], list(w), physicsClientId=c
        )
        self.releases += 1

    def watchdog(self) -> bool:
        """Hold the arm where it is when no arm command came for sim.command_timeout; True if
        holding."""
        if not self._arm_holding and self.time - self._last_arm_cmd_time > self.sim.command_timeout:
            self.hold_arm()
        return self._arm_holding

    def hold_arm(self) -> None:
        if not self._arm_holding:
            self._q_ref = self._arm_positions()
        self._arm_cmd = np.zeros(len(self.arm_joints))
        self._arm_holding = True
        self._arm_drive = self._new_arm_drive()  # the arm's own hold: nothing left in its pipeline

    def _new_arm_drive(self) -> ArmDrive | None:
        if self._arm_profile is None:
            return None
        return ArmDrive(
            self._arm_profile,
            len(self.arm_joints),
            self.world.arm_gain,
            self._accel_limit * self.world.arm_accel,
        )

    def _vertical_jacobian(self) -> list[float]:
        """The contact point's vertical velocity per arm joint velocity (m/rad)."""
        c, h = self._cid, self.h
        states = pb.getJointStates(h.arm, h.movable_idx, physicsClientId=c)
        q = [s[0] for s in states]
        zeros = [0.0] * len(q)
        lin, _ = pb.calculateJacobian(
            h.arm, h.contact_idx, [0.0, 0.0, 0.0], q, zeros, zeros, physicsClientId=c
        )
        return [lin[2][k] for k in h.arm_cols]

    @property
    def arm_holding(self) -> bool:
        return self._arm_holding

    # -- stepping -----------------------------------------------------------------------------
    def _arm_positions(self) -> np.ndarray:
        states = pb.getJointStates(self.h.arm, self.h.arm_idx, physicsClientId=self._cid)
        return np.array([s[0] for s in states])

    def _apply_controls(self) -> None:
        c, h, dt = self._cid, self.h, self.sim.physics_dt
        effort = self.sim.arm_command_interface == "effort" and not self._arm_holding
        if effort:
            tau = np.clip(self._arm_cmd, -h.effort_limit, h.effort_limit)
            pb.setJointMotorControlArray(
                h.arm,
                h.arm_idx,
                pb.VELOCITY_CONTROL,
                forces=[0.0] * len(h.arm_idx),
                physicsClientId=c,
            )
            pb.setJointMotorControlArray(
                h.arm, h.arm_idx, pb.TORQUE_CONTROL, forces=tau.tolist(), physicsClientId=c
            )
        else:
            # A velocity drive that tracks the integral of its command (holds its place under load).
            q = self._arm_positions()
            v_cmd = self._arm_cmd
            if self._arm_drive is not None and not self._arm_holding:
                v_cmd = self._arm_drive.step(self.time, v_cmd, self._vertical_jacobian(), dt)
            target = v_cmd + self.sim.velocity_position_gain * (self._q_ref - q)
            pb.setJointMotorControlArray(
                h.arm,
                h.arm_idx,
                pb.VELOCITY_CONTROL,
                targetVelocities=target.tolist(),
                forces=h.effort_limit.tolist(),
                physicsClientId=c,
            )
            self._q_ref = self._q_ref + v_cmd * dt
        tau = self._jaw_tau
        if self._jaw_response is not None and bool(np.all(tau >= 0.0)):
            # the servos realise the commanded clamp late, in current steps, through friction
            f_n = self._jaw_response.step(
                self.time, normal_force_of(float(np.mean(tau)), self.jaws.lever_arm), dt
            )
            tau = np.full(2, min(jaw_torque(f_n, self.jaws.lever_arm), self.jaws.torque_limit))
        self._jaw_applied = tau
        force = [pad_force(t, self.jaws.lever_arm) for t in tau]
        pb.setJointMotorControlArray(
            h.arm, h.jaw_idx, pb.TORQUE_CONTROL, forces=force, physicsClientId=c
        )
        # Bullet has one friction coefficient: nu while the bar slips, mu while it sticks.
        # (Out of contact the pads' coefficient does not matter: no contact query per step.)
        y, y_dot = self._y_and_rate()[:2]
        coeff = self.friction.nu if abs(y_dot) > self.sim.slip_speed_threshold else self.friction.mu
        self._set_pad_friction(coeff * self.surface.friction_factor(y))

    def step_physics(self) -> None:
        self._apply_controls()
        pb.stepSimulation(physicsClientId=self._cid)
        self._steps += 1
        self.time = self._steps * self.sim.physics_dt
        self._expose_due()

    def _expose_due(self) -> None:
        """Render if this physics step is the one nearest the next exposure (camera schedule)."""
        sch = self.schedule
        if sch is None or self._steps < self._next_exposure_step:
            return
        # the exposure started that much before the state it shows
        stamp = self.time - self._blur_steps * self.sim.physics_dt
        self._noise_index = self._exposures
        self._exposures += 1
        if self._worker is not None:
            self._collect_frame()  # one frame at a time in the worker
            self._worker.request(self.render_poses())
            self._pending_frame = (stamp, self._y_and_rate()[0])
        else:
            frame = self.render()
            frame.stamp = stamp
            self._frames.append(frame)
        # Several exposures may round to one step (a camera as fast as the physics): one frame.
        self._next_exposure = sch.first_exposure_at_or_after(self._steps + 1 - self._blur_steps)
        self._next_exposure_step = sch.exposure_step(self._next_exposure) + self._blur_steps

    def render_poses(self) -> tuple:
        """What a render needs of the world: the movable joints' positions (the arm's and the
        jaws', in pybullet's order), the bar's base position and orientation, and the exposure's
        index since the reset (its pixel noise)."""
        c, h = self._cid, self.h
        pos, orn = pb.getBasePositionAndOrientation(h.bar, physicsClientId=c)
        states = pb.getJointStates(h.arm, h.movable_idx, physicsClientId=c)
        return tuple(s[0] for s in states), pos, orn, self._noise_index

    def set_render_poses(self, poses: tuple) -> None:
        """The world as `render_poses()` gave it (a render worker's twin scene; no velocities)."""
        joints, pos, orn, self._noise_index = poses
        c, h = self._cid, self.h
        for i, q in zip(h.movable_idx, joints, strict=True):
            pb.resetJointState(h.arm, i, q, 0.0, physicsClientId=c)
        pb.resetBasePositionAndOrientation(h.bar, pos, orn, physicsClientId=c)

    def _collect_frame(self, wait: bool = True) -> None:
        """The worker's pending frame into the exposed ones (`wait` False: only if it is
        rendered already; else it goes with a later period's frames)."""
        if self._pending_frame is not None and (wait or self._worker.ready()):
            image, (top, bottom, contact) = self._worker.collect()
            markers = MarkerPixels(top, bottom, contact)
            stamp, y = self._pending_frame
            self._pending_frame = None
            self._frames.append(CameraFrame(image, stamp, markers, y))

    def take_frames(self, wait: bool = False) -> list[CameraFrame]:
        """The frames exposed since the last call, oldest first (stamp: scene time of exposure).

        With a render worker, a frame still rendering comes with a later call: the simulator's
        loop does not wait for the other core (at most one period late, on the wall clock only),
        unless `wait`."""
        self._collect_frame(wait=wait)
        frames, self._frames = self._frames, []
        return frames

    def step_period(self) -> None:
        """One control period: sim.control_period / sim.physics_dt fixed physics steps."""
        self.watchdog()
        self.jaw_watchdog()
        for _ in range(self.sim.steps_per_period):
            self.step_physics()

    # -- measurements -------------------------------------------------------------------------
    def _contact_pose(self):
        ls = pb.getLinkState(
            self.h.arm, self.h.contact_idx, computeForwardKinematics=1, physicsClientId=self._cid
        )
        return np.array(ls[4]), ls[5]

    def _y_and_rate(self):
        """y, y_dot of the bar's top end relative to the contact point, along the bar (plain floats:
        numpy costs more than the physics step for 3-vectors)."""
        c = self._cid
        ls = pb.getLinkState(
            self.h.arm,
            self.h.contact_idx,
            computeLinkVelocity=1,
            computeForwardKinematics=1,
            physicsClientId=c,
        )
        pc, vc = ls[4], ls[6]
        pos, orn = pb.getBasePositionAndOrientation(self.h.bar, physicsClientId=c)
        v, w = pb.getBaseVelocity(self.h.bar, physicsClientId=c)
        m = pb.getMatrixFromQuaternion(orn)
        ax, ay, az = m[2], m[5], m[8]  # the bar's z axis (towards the top end)
        h = self.bar_cfg.length / 2.0
        rx, ry, rz = ax * h, ay * h, az * h  # centre -> top end
        vtx = v[0] + w[1] * rz - w[2] * ry
        vty = v[1] + w[2] * rx - w[0] * rz
        vtz = v[2] + w[0] * ry - w[1] * rx
        y = (pos[0] + rx - pc[0]) * ax + (pos[1] + ry - pc[1]) * ay + (pos[2] + rz - pc[2]) * az
        y_dot = (vtx - vc[0]) * ax + (vty - vc[1]) * ay + (vtz - vc[2]) * az
        return y, y_dot, pc, vc, pos, orn

    def _pad_contact(self) -> bool:
        return any(
            pb.getContactPoints(self.h.bar, self.h.arm, -1, j, physicsClientId=self._cid)
            for j in self.h.jaw_idx
        )

    def ground_truth(self) -> GroundTruth:
        y, y_dot, pc, vc, pos, orn = self._y_and_rate()
        in_jaws = 0.0 <= y <= self.bar_cfg.length and self._pad_contact()
        return GroundTruth(
            self.time,
            float(y),
            float(y_dot),
            float(pc[2]),
            float(vc[2]),
            np.array(pos),
            np.array(orn),
            bool(in_jaws),
        )

    def joint_state(self) -> JointSample:
        h = self.h
        arm = pb.getJointStates(h.arm, h.arm_idx, physicsClientId=self._cid)
        jaw = pb.getJointStates(h.arm, h.jaw_idx, physicsClientId=self._cid)
        if self.sim.arm_command_interface == "effort" and not self._arm_holding:
            arm_eff = np.clip(self._arm_cmd, -h.effort_limit, h.effort_limit).tolist()
        else:
            arm_eff = [s[3] for s in arm]
        # real servos report the current they realise; ideal ones the command at once
        jaw_tau = self._jaw_tau if self._jaw_response is None else self._jaw_applied
        return JointSample(
            list(self.joint_names),
            [s[0] for s in arm] + [s[0] for s in jaw],
            [s[1] for s in arm] + [s[1] for s in jaw],
            list(arm_eff) + [pad_force(t, self.jaws.lever_arm) for t in jaw_tau],
        )

    # -- camera -------------------------------------------------------------------------------
    def marker_pixels(self, contact=None) -> MarkerPixels:
        """Where the bar's end markers and the contact point are in the image (`contact`: the
        contact frame's (position, orientation) when the caller has it). Plain floats: numpy's
        overhead on 3-vectors is most of this at every exposure."""
        pc, orn = contact if contact is not None else self._contact_pose()
        r = pb.getMatrixFromQuaternion(orn)  # row-major R: world from gripper_contact
        pos, born = pb.getBasePositionAndOrientation(self.h.bar, physicsClientId=self._cid)
        b = pb.getMatrixFromQuaternion(born)
        h = self.bar_cfg.length / 2.0
        ax, ay, az = b[2] * h, b[5] * h, b[8] * h  # the bar's z axis, half its length
        cam = self.cam
        fx, fy, cx, cy, dist = cam.fx, cam.fy, cam.cx, cam.cy, cam.distance

        def px(wx: float, wy: float, wz: float) -> np.ndarray:
            dx, dy, dz = wx - pc[0], wy - pc[1], wz - pc[2]
            # R^T d: the point in the gripper_contact frame
            x = r[0] * dx + r[3] * dy + r[6] * dz
            y = r[1] * dx + r[4] * dy + r[7] * dz
            z = r[2] * dx + r[5] * dy + r[8] * dz
            depth = dist - x
            return np.array([cx + fx * y / depth, cy - fy * z / depth])

        return MarkerPixels(
            top=px(pos[0] + ax, pos[1] + ay, pos[2] + az),
            bottom=px(pos[0] - ax, pos[1] - ay, pos[2] - az),
            contact=cam.project([self.jaw.pad_depth / 2.0, 0.0, 0.0]),
        )

    def _content_columns(self, markers: MarkerPixels) -> tuple[int, int]:
        """The pixel columns [c0, c1) that can show anything: the bar between its end markers
        and the pads, open as far as they go, with a margin of the bar's width; the rest of the
        image is background (only the pads and the bar have visuals, and the far plane lies just
        behind the pads)."""
        cam = self.cam
        us = [float(markers.top[0]), float(markers.bottom[0]), *self._pad_columns]
        if not all(math.isfinite(u) for u in us):
            return 0, cam.width
        margin = 2.0 + 4.0 * self.bar_cfg.radius * cam.fx / cam.distance
        c0 = max(int(math.floor(min(us) - margin)), 0)
        c1 = min(int(math.ceil(max(us) + margin)) + 1, cam.width)
        return (c0, c1) if c0 < c1 else (0, cam.width)

    def render(self, columns: tuple[int, int] | None = None) -> CameraFrame:
        """An rgb8 image from the eye-in-hand camera (TinyRenderer, flat colours, no shadows).

        Only the columns that can show something are rendered (`_content_columns`; `columns`:
        these instead, (0, width) the whole image), pixel for pixel as in the whole image: the
        renderer's cost goes with the pixels, and the bar takes a narrow strip of them."""
        c = self._cid
        pc, orn = self._contact_pose()
        markers = self.marker_pixels((pc, orn))
        c0, c1 = columns if columns is not None else self._content_columns(markers)
        R = np.reshape(pb.getMatrixFromQuaternion(orn), (3, 3))
        eye = pc + R[:, 0] * self.cam.distance
        view = pb.computeViewMatrix(eye.tolist(), pc.tolist(), R[:, 2].tolist(), physicsClientId=c)
        # Ambient light only: every surface shows its exact colour, as the marker convention needs.
        _, _, rgba, depth, _ = pb.getCameraImage(
            c1 - c0,
            self.cam.height,
            view,
            self.cam.projection_matrix((c0, c1)),
            shadow=0,
            lightAmbientCoeff=1.0,
            lightDiffuseCoeff=0.0,
            lightSpecularCoeff=0.0,
            renderer=pb.ER_TINY_RENDERER,
            flags=pb.ER_NO_SEGMENTATION_MASK,
            physicsClientId=c,
        )
        shape = (self.cam.height, self.cam.width)
        strip = (self.cam.height, c1 - c0)
        rgba = np.reshape(np.asarray(rgba, dtype=np.uint8), strip + (4,))
        # Dark background: start from it and copy only the rendered pixels (few: tight framing);
        # nothing rendered has depth 1 (the far plane).
        if self._background is None or self._background.shape[:2] != shape:
            self._background = np.empty(shape + (3,), dtype=np.uint8)
            self._background[:] = BACKGROUND_RGB
        img = self._background.copy()
        covered = np.reshape(np.asarray(depth, dtype=np.float32), strip + (1,)) < 1.0
        np.copyto(img[:, c0:c1], rgba[:, :, :3], where=covered)  # no index arrays: a masked copy
        if self.camera_cfg.pixel_noise > 0.0:
            # On the rendered strip only: drawing it for every pixel of a VGA frame took 12 ms, and
            # the dark background cannot reach any marker's saturation or value with it.
            part = img[:, c0:c1]
            rng = np.random.default_rng((self.sim.seed & _SEED_MASK, self._noise_index))
            noise = rng.standard_normal(part.shape, dtype=np.float32) * self.camera_cfg.pixel_noise
            img[:, c0:c1] = np.clip(part + noise, 0, 255).astype(np.uint8)
        return CameraFrame(img, self.time, markers, self._y_and_rate()[0])


def render_bar_frame(
    bar: Bar, camera: Camera, y: float, sim: Sim | None = None, friction: Friction | None = None
) -> CameraFrame:
    """One camera frame with the bar at `y` in the closed jaws (arm at its start pose).

    For the tracker's tests: the image and the true pixel places of the markers.
    """
    scene = Scene(bar, friction or Friction(mu=0.85, nu=0.8, epsilon=0.005), sim or Sim(), camera)
    try:
        scene.reset(y)
        return scene.render()
    finally:
        scene.close()

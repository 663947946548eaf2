"""The simulator node: the plant behind the same topics as the arm, gripper and camera drivers.

Publishes /clock, /joint_states, /camera/image_raw + /camera/camera_info (every camera period, after
camera.latency) and /sim/ground_truth (evaluation only); takes /arm_controller/commands and
/gripper_controller/commands (std_msgs/Float64MultiArray, forward-command convention: joint
velocities or torques of the arm; the jaw joints' efforts [F_left, F_right] in N, each pad's force
along its prismatic joint, which the simulated servos turn into torque = F * jaws.lever_arm) and
serves /sim/reset. Lockstep (sim.lockstep): one control period is stepped once a new message arrived
on both command topics since the last step, or sim.lockstep_timeout of wall time passed. A command
topic that has spoken and then stayed silent for a whole lockstep_timeout is taken as dead (its node
crashed): the lockstep stops waiting for it until it speaks again, so the rest of the loop (and sim
time, which the others' watchdogs run on) keeps its pace instead of one period per timeout. When
every topic that spoke is dead (their nodes wait for sim time to pass before they act on the
silence: the arm controller's stop, the gripper driver's hold), one period is stepped per tick of
the lockstep timer (LOCKSTEP_TICK_S), not per whole timeout. In lockstep a period that delivers
camera frames also waits for the tracker: its joint states go out once the object state of the
newest frame is in (or the tracker is taken as dead after lockstep_timeout, until it speaks again),
so the supervisor's step sees the same frames whatever order the executor runs the callbacks in.
Free-running: sim.real_time_factor. All physics lives in regrasp_sim.scene.
"""

from __future__ import annotations

import array
import dataclasses
import math
import time
import types
from collections import deque

from builtin_interfaces.msg import Time
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import Float64MultiArray

from regrasp_common import qos, topics
from regrasp_common.diagnostics import OK, WARN, NodeDiagnostics, Status
from regrasp_common.imperfections import camera_spec
from regrasp_common.inject import SIM_PREFIX, SimInjection
from regrasp_common.jaws import CATCH_FORCE_KEY, jaw_torque
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_key, declare_parameters, declare_section
from regrasp_common.stamps import stamp_from_seconds, stamp_nanoseconds
from regrasp_common.throttle import Repeats
from regrasp_interfaces.msg import BarGroundTruth, ObjectState, SupervisorStatus
from regrasp_interfaces.srv import ResetSim
from regrasp_sim.camera_faults import CameraFaults, CameraImperfections
from regrasp_sim.scene import CommandError, Scene

CAMERA_FRAME = "camera_optical_frame"
FREE_RUN_TICK = 0.002  # s of wall time between free-running catch-up steps
# Longest wall time between two ticks of the lockstep timer (which steps on a timeout, or at each
# tick once every command topic that spoke is dead).
LOCKSTEP_TICK_S = 0.01
FREE_RUN_MAX_BATCH = 200  # periods stepped at most per tick (no spiral when the host is slow)
# On the wall clock the simulator is the arm's and the camera's hardware: a period it could not
# step on time is not made up for by a burst of periods (in a composed process a burst would run
# the plant open-loop, the controller's callbacks queued behind it). It steps at most this many
# periods per tick and skips the rest of the lag (the world stood still meanwhile; every node
# sees the gap in the stamps, and the supervisor counts the missed periods).
WALL_CLOCK_MAX_BATCH = 2


class SimNode(Node):
    def __init__(self, **kwargs):
        super().__init__("sim", **kwargs)
        bar = declare_section(self, "bar")
        friction = declare_section(self, "friction")
        self.sim = declare_section(self, "sim")
        self.camera = declare_section(self, "camera")
        self.jaws = declare_section(self, "jaws")
        # the plant's real parts (docs/hardware_models.md); the arm's nominal limit where its
        # profile has none
        self.realism = declare_section(self, "realism")
        accel_limit = declare_key(self, "gripper.max_accel")
        cross = types.SimpleNamespace(bar=bar, sim=self.sim)
        self.sim.check(cross)
        self.camera.check(cross)
        # the camera under the realism switches, as the 1-D plant's (its pixel noise stands in for
        # that camera's noise on y)
        c = self.camera
        spec = camera_spec(self.realism, c.rate, c.latency, c.pixel_noise)
        camera = dataclasses.replace(c, latency=spec.latency, pixel_noise=spec.noise)
        self.scene = Scene(
            bar,
            friction,
            self.sim,
            camera,
            expose=True,
            jaws=self.jaws,
            realism=self.realism,
            accel_limit=math.inf if accel_limit is None else accel_limit,
        )
        if self.sim.render_worker and self.camera.enabled:
            from regrasp_sim.render_worker import RenderWorker

            scene = self.scene
            scene.render_in_worker(RenderWorker(scene.scene_kwargs))
        # in lockstep the simulator waits for the tracker, whose time is then free: add it here
        self.camera_imperfections = CameraImperfections(
            spec, self.sim.seed, tracker_time=self.sim.lockstep
        )
        self.injection = self._declare_injection()
        self._declare_jaw_safe_torque()
        # --inject toss_scale acts in the scene at each release, frame_drop / frame_freeze on the
        # camera's frames (camera_faults.py); frame_freeze listens to the supervisor's phase
        self.scene.release_scale = self.injection.toss_scale
        self.camera_faults = CameraFaults(self.injection, self.sim.seed)
        if self.injection.frame_freeze:
            self.create_subscription(
                SupervisorStatus, topics.SUPERVISOR_STATUS, self._on_status, qos.CONTROL
            )

        self.pub_clock = self.create_publisher(ClockMsg, topics.CLOCK, qos.CONTROL)
        self.pub_joints = self.create_publisher(JointState, topics.JOINT_STATES, qos.CONTROL)
        self.pub_truth = self.create_publisher(BarGroundTruth, topics.GROUND_TRUTH, qos.CONTROL)
        self.pub_image = self.create_publisher(Image, topics.CAMERA_IMAGE, qos.SENSOR_PUBLISHER)
        self.pub_info = self.create_publisher(CameraInfo, topics.CAMERA_INFO, qos.SENSOR_PUBLISHER)
        self.create_subscription(Float64MultiArray, topics.ARM_COMMANDS, self._on_arm, qos.CONTROL)
        self.create_subscription(
            Float64MultiArray, topics.GRIPPER_COMMANDS, self._on_gripper, qos.CONTROL
        )
        self.create_service(ResetSim, topics.SIM_RESET, self._on_reset)

        # Sim time stays monotonic across resets (a reset restarts the scene's own clock at 0).
        self._time_base = 0.0
        self._periods = 0
        self._stepped = 0  # periods stepped since the start (no reset sets it back)
        self._last_in_jaws: bool | None = None  # of the last ground truth sent (None: none yet)
        rate = self.sim.ground_truth_rate  # periods per ground truth message (0 Hz: every one)
        self._truth_every = max(1, round(1.0 / (rate * self.sim.control_period))) if rate else 1
        self._pending_images: deque = deque()
        self._camera_info: CameraInfo | None = None
        # Lockstep on the tracker: the newest frame sent (ns) until its object state is in, and
        # the period's joint states held back meanwhile.
        self._awaiting: int | None = None
        self._awaiting_since = 0.0
        self._held_stamp: Time | None = None
        self._tracker_dead = False
        self._newest_answer = -1  # ns: the newest frame the tracker answered
        self._waits_for_tracker = self.sim.lockstep and self.camera.enabled
        if self._waits_for_tracker:
            self.create_subscription(
                ObjectState, topics.OBJECT_STATE, self._on_object_state, qos.CONTROL
            )
        self._arm_new = self._gripper_new = False
        # Wall time of the last message on each command topic (None: not heard yet, so not dead).
        self._heard = {"arm": None, "gripper": None}
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)  # not sim time: it is stalled here
        self._last_step_wall = time.monotonic()
        if self.sim.lockstep:
            self.create_timer(
                min(self.sim.lockstep_timeout / 4.0, LOCKSTEP_TICK_S),
                self._on_lockstep_timer,
                clock=self._wall,
            )
        else:
            self._free_start_wall = time.monotonic()
            self._free_start_sim = 0.0
            if self.sim.wall_clock:  # sim time = the system clock, from now on
                self._time_base = time.time() - self.scene.time
            # On the wall clock, a tick per control period: the joint states leave on time.
            tick = self.sim.control_period if self.sim.wall_clock else FREE_RUN_TICK
            self.create_timer(tick, self._on_free_run_timer, clock=self._wall)
        self._skip_reports = Repeats(1.0)
        self.max_lag = 0.0  # s: how far sim time fell behind the wall clock since the reset
        self.skipped = 0.0  # s of wall time skipped because the host could not keep up
        self.diagnostics = NodeDiagnostics(self)
        self.diagnostics.add("simulation", self.status)
        self._publish_state()
        self.get_logger().info(
            f"sim: arm {self.sim.arm} ({self.sim.arm_command_interface}), bar L={bar.length} m, "
            f"{'lockstep' if self.sim.lockstep else f'free-running x{self.sim.real_time_factor}'}, "
            f"control period {self.sim.control_period} s, camera "
            f"{self.camera.width}x{self.camera.height} at {self.camera.rate:g} Hz, latency "
            f"{self.camera.latency:g} s"
            f"{'' if self.camera.enabled else ' (disabled)'}"
        )

    def _declare_jaw_safe_torque(self) -> None:
        """The jaws' hold on command silence: at least the catch force (catch.normal_force of the
        params file, as the gripper driver's safe_force), as the torque of each jaw."""
        catch = declare_key(self, CATCH_FORCE_KEY)
        self.scene.set_jaw_safe_torque(jaw_torque(catch or 0.0, self.jaws.lever_arm))

    def _declare_injection(self) -> SimInjection:
        """The plant/sensor faults of `--inject` (regrasp_common.inject): node parameters that only
        the demo and the sweep set; the defaults inject nothing. Read them from `self.injection`."""
        injection = declare_parameters(self, SimInjection, SIM_PREFIX)
        if injection.active:
            self.get_logger().warning(f"fault injection: {injection}")
        return injection

    def _on_status(self, msg: SupervisorStatus) -> None:
        self.camera_faults.on_phase(msg.phase_name, self.sim_time)

    # -- time ----------------------------------------------------------------------------------
    @property
    def sim_time(self) -> float:
        return self._time_base + self.scene.time

    # -- commands ------------------------------------------------------------------------------
    def _on_arm(self, msg: Float64MultiArray) -> None:
        try:
            self.scene.set_arm_command(msg.data)
        except CommandError as exc:
            self.get_logger().error(
                f"{topics.ARM_COMMANDS} rejected, last good command stands: {exc}"
            )
        self._arm_new = True
        self._heard["arm"] = time.monotonic()
        self._maybe_lockstep()

    def _on_gripper(self, msg: Float64MultiArray) -> None:
        try:
            self.scene.set_jaw_efforts(msg.data)
        except CommandError as exc:
            self.get_logger().error(
                f"{topics.GRIPPER_COMMANDS} rejected, last good command stands: {exc}"
            )
        self._gripper_new = True
        self._heard["gripper"] = time.monotonic()
        self._maybe_lockstep()

    def _dead(self, topic: str, now: float) -> bool:
        heard = self._heard[topic]
        return heard is not None and now - heard >= self.sim.lockstep_timeout

    def _maybe_lockstep(self) -> None:
        if not self.sim.lockstep or self._held_stamp is not None:
            return
        now = time.monotonic()
        waited = [
            new
            for topic, new in (("arm", self._arm_new), ("gripper", self._gripper_new))
            if not self._dead(topic, now)
        ]
        if waited and all(waited):
            if len(waited) < 2:
                dead = "arm" if self._dead("arm", now) else "gripper"
                self.get_logger().warning(
                    f"lockstep: no {dead} command for {now - self._heard[dead]:.1f} "
                    "s: taken as dead, "
                    f"stepping on the other commands alone",
                    throttle_duration_sec=5.0,
                )
            self.step()

    def _on_lockstep_timer(self) -> None:
        now = time.monotonic()
        if self._held_stamp is not None:
            if now - self._awaiting_since >= self.sim.lockstep_timeout:
                self.get_logger().warning(
                    f"lockstep: no object state from the tracker for {self.sim.lockstep_timeout} "
                    "s: taken as dead, not waiting for it until it speaks again",
                    throttle_duration_sec=5.0,
                )
                self._tracker_dead = True
                self._release_held()
            return
        heard = [t for t, h in self._heard.items() if h is not None]
        if heard and all(self._dead(t, now) for t in heard):
            self.step()  # nobody left to wait for
            return
        if now - self._last_step_wall >= self.sim.lockstep_timeout:
            self.get_logger().warning(
                f"lockstep: no commands on both topics for {self.sim.lockstep_timeout} s; stepping "
                f"(arm {'ok' if self._arm_new else 'missing'}, gripper "
                f"{'ok' if self._gripper_new else 'missing'})",
                throttle_duration_sec=5.0,
            )
            self.step()

    def _on_free_run_timer(self) -> None:
        rtf = self.sim.real_time_factor
        if self.sim.wall_clock:
            period = self.sim.control_period
            lag = time.time() - self.sim_time
            self.max_lag = max(self.max_lag, lag - period)
            n = int(lag / period)
            if n > WALL_CLOCK_MAX_BATCH:
                skip = (n - WALL_CLOCK_MAX_BATCH) * period
                self.skipped += skip
                self._time_base += skip
                if self._skip_reports.count(time.monotonic()):
                    self.get_logger().warning(
                        f"free-running: {lag * 1e3:.0f} ms behind the wall clock: the host cannot "
                        f"keep up, skipping ahead ({self._skip_reports.since_report} times since "
                        f"the last report, {self.skipped * 1e3:.0f} ms since the reset)"
                    )
                n = WALL_CLOCK_MAX_BATCH
        elif rtf <= 0.0:
            n = FREE_RUN_MAX_BATCH
        else:
            target = self._free_start_sim + (time.monotonic() - self._free_start_wall) * rtf
            n = min(int((target - self.sim_time) / self.sim.control_period), FREE_RUN_MAX_BATCH)
        for _ in range(max(n, 0)):
            self.step()

    def status(self) -> Status:
        """WARN while the lockstep takes a command topic for dead (its node stopped)."""
        now = time.monotonic()
        dead = [t for t in ("arm", "gripper") if self._dead(t, now)] if self.sim.lockstep else []
        values = {
            "sim_time_s": self.sim_time,
            "periods_since_reset": self._periods,
            # sim time stepped since the start, skipped lag not counted (the real-time factor)
            "stepped_s": self._stepped * self.sim.control_period,
            "lockstep": self.sim.lockstep,
            "dead_command_topics": ", ".join(dead),
            "skipped_s": self.skipped,
            "max_lag_s": self.max_lag,
        }
        if dead:
            return Status(WARN, f"no {' and '.join(dead)} commands: stepping without them", values)
        return Status(OK, "stepping", values)

    # -- stepping ------------------------------------------------------------------------------
    def step(self) -> None:
        """Step one control period, then publish what the drivers would (watchdog inside the
        scene)."""
        self._arm_new = self._gripper_new = False
        self.scene.step_period()
        self._periods += 1
        self._stepped += 1
        self._last_step_wall = time.monotonic()
        self._publish_state()

    def _publish_state(self) -> None:
        t = self.sim_time
        stamp = stamp_from_seconds(t)
        if not self.sim.wall_clock:  # on the wall clock every node has the time already
            self.pub_clock.publish(ClockMsg(clock=stamp))
        self._publish_frames(t)
        if self._awaiting is not None:  # lockstep: the tracker's answer first
            self._held_stamp = stamp
            return
        self._publish_joints(stamp)

    def _publish_joints(self, stamp: Time) -> None:
        js = self.scene.joint_state()
        msg = JointState()
        msg.header.stamp = stamp
        msg.name = js.names
        msg.position, msg.velocity, msg.effort = js.position, js.velocity, js.effort
        self.pub_joints.publish(msg)
        self._publish_truth(stamp)

    def _on_object_state(self, msg: ObjectState) -> None:
        stamp = stamp_nanoseconds(msg.header.stamp)
        if stamp > self._newest_answer:  # a new frame's answer: the tracker speaks (a repeat not)
            self._newest_answer = stamp
            self._tracker_dead = False
        if self._awaiting is not None and stamp >= self._awaiting:
            self._release_held()

    def _release_held(self) -> None:
        self._awaiting = None
        held, self._held_stamp = self._held_stamp, None
        if held is not None:
            self._last_step_wall = time.monotonic()
            self._publish_joints(held)

    def _publish_frames(self, t: float) -> None:
        # Frames exposed during the period (camera schedule: any rate), delivered after the latency
        # with their exposure stamp; --inject frame_drop / frame_freeze act on each exposure.
        # The camera's own drops, jitter and false detections (realism) act likewise; in order.
        imperfect = self.camera_imperfections
        for frame in self.scene.take_frames():
            exposed = self._time_base + frame.stamp
            if self.camera_faults.active:
                frame = self.camera_faults.frame(exposed, lambda f=frame: f)
                if frame is None:
                    continue
            ready = self.scene.schedule.delivery_time(exposed)
            if imperfect.active:
                if imperfect.lost():
                    continue
                ready = imperfect.tracked(ready + imperfect.extra_latency())
                frame = imperfect.falsified(
                    frame, self.scene.bar_cfg.length, self.scene.bar_cfg.radius
                )
                if self._pending_images:
                    ready = max(ready, self._pending_images[-1][0])
            self._pending_images.append((ready, stamp_from_seconds(exposed), frame))
        while self._pending_images and self._pending_images[0][0] <= t + 1e-9:
            _, img_stamp, frame = self._pending_images.popleft()
            self._publish_image(img_stamp, frame.image)

    def _publish_truth(self, stamp: Time) -> None:
        """Ground truth at sim.ground_truth_rate (every period for 0), and at once on a change of
        in_jaws or the first period after a reset; a skipped period builds no message."""
        gt = self.scene.ground_truth()
        if self._periods % self._truth_every and gt.in_jaws == self._last_in_jaws:
            return
        self._last_in_jaws = gt.in_jaws
        self.pub_truth.publish(self._truth_msg(stamp, gt))

    def _truth_msg(self, stamp: Time, gt) -> BarGroundTruth:
        msg = BarGroundTruth()
        msg.header.stamp = stamp
        msg.header.frame_id = "world"
        msg.y, msg.y_dot = gt.y, gt.y_dot
        msg.gripper_height, msg.gripper_velocity = gt.gripper_height, gt.gripper_velocity
        p, q = gt.bar_position, gt.bar_orientation
        msg.bar_pose.position.x, msg.bar_pose.position.y, msg.bar_pose.position.z = map(float, p)
        (
            msg.bar_pose.orientation.x,
            msg.bar_pose.orientation.y,
            msg.bar_pose.orientation.z,
            msg.bar_pose.orientation.w,
        ) = map(float, q)
        msg.in_jaws = gt.in_jaws
        return msg

    def camera_info(self, stamp: Time) -> CameraInfo:
        """The camera's intrinsics with this stamp: built once (a CameraInfo's constructor
        checks every field, several times a publish's cost), restamped per frame."""
        info = self._camera_info
        if info is None:
            info = self._camera_info = self._make_camera_info()
        info.header.stamp = stamp
        return info

    def _make_camera_info(self) -> CameraInfo:
        cam = self.scene.cam
        info = CameraInfo()
        info.header.frame_id = CAMERA_FRAME
        info.width, info.height = cam.width, cam.height
        info.distortion_model = "plumb_bob"
        info.d = [0.0] * 5
        info.k = cam.K
        info.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        info.p = cam.P
        return info

    def _publish_image(self, stamp: Time, image) -> None:
        if self._waits_for_tracker and not self._tracker_dead:
            self._awaiting = stamp_nanoseconds(stamp)
            self._awaiting_since = time.monotonic()
        msg = Image()
        msg.header.stamp = stamp
        msg.header.frame_id = CAMERA_FRAME
        msg.height, msg.width = image.shape[0], image.shape[1]
        msg.encoding = "rgb8"
        msg.is_bigendian = 0
        msg.step = image.shape[1] * 3
        msg.data = array.array("B", image.tobytes())  # buffer copy: per-element fill costs ~13 ms
        self.pub_image.publish(msg)
        self.pub_info.publish(self.camera_info(stamp))

    # -- reset ---------------------------------------------------------------------------------
    def _on_reset(
        self, request: ResetSim.Request, response: ResetSim.Response
    ) -> ResetSim.Response:
        try:
            base = self.sim_time + self.sim.control_period
            self.scene.reset(request.y)
            # the camera's streams from their start: what a run sees does not depend on how
            # long the graph ran before it
            self.camera_faults.restart()
            self.camera_imperfections.restart()
        except ValueError as exc:
            response.success, response.message = False, str(exc)
            self.get_logger().error(f"reset refused: {exc}")
            return response
        self._time_base = base
        self._periods = 0
        self._last_in_jaws = None
        self._pending_images.clear()
        self._awaiting, self._held_stamp = None, None
        self._arm_new = self._gripper_new = False
        self._last_step_wall = time.monotonic()
        if self.sim.wall_clock:
            if self.max_lag > 0.0:
                self.get_logger().info(
                    f"free-running: sim time lagged the wall clock by up to "
                    f"{self.max_lag * 1e3:.1f} ms since the last reset, skipped "
                    f"{self.skipped * 1e3:.0f} ms"
                )
            self._time_base = time.time()
            self.max_lag = self.skipped = 0.0
        if not self.sim.lockstep:
            self._free_start_wall, self._free_start_sim = time.monotonic(), self.sim_time
        self._publish_state()
        response.success = True
        response.message = f"bar at y = {request.y} m in the closed jaws, arm at its start pose"
        self.get_logger().info(response.message)
        return response

    def close(self) -> None:
        self.scene.close()


def main(args=None) -> int:
    return run_node(SimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

"""The sim node's ROS face: lockstep repeatability, camera stream, command checks, reset service."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import Float64MultiArray

from regrasp_common import qos, topics
from regrasp_interfaces.msg import BarGroundTruth
from regrasp_interfaces.srv import ResetSim
from regrasp_sim.sim_node import SimNode

pytestmark = pytest.mark.ros

PARAMS = {
    "bar.length": 0.4,
    "bar.mass": 0.156,
    "bar.radius": 0.01,
    "friction.mu": 0.85,
    "friction.nu": 0.8,
    "friction.epsilon": 0.005,
}


def _sim(ctx, **extra):
    overrides = [Parameter(k, value=v) for k, v in {**PARAMS, **extra}.items()]
    return SimNode(context=ctx, parameter_overrides=overrides)


class Driver(Node):
    """Stands in for the controllers: answers every /joint_states with both commands (the jaws'
    as their joints' efforts, N: each pad's force, `jaw_effort(t)`)."""

    def __init__(self, ctx, jaw_effort, arm_cmd=(0.0, 0.0, 0.0), arm_len=3):
        super().__init__("fake_controllers", context=ctx)
        self.jaw_effort, self.arm_cmd, self.arm_len = jaw_effort, list(arm_cmd), arm_len
        self.pub_arm = self.create_publisher(Float64MultiArray, topics.ARM_COMMANDS, qos.CONTROL)
        self.pub_grip = self.create_publisher(
            Float64MultiArray, topics.GRIPPER_COMMANDS, qos.CONTROL
        )
        self.truth, self.images, self.infos, self.joints = [], [], [], []
        self.create_subscription(JointState, topics.JOINT_STATES, self._on_joints, qos.CONTROL)
        self.create_subscription(
            BarGroundTruth, topics.GROUND_TRUTH, self.truth.append, qos.CONTROL
        )
        self.create_subscription(Image, topics.CAMERA_IMAGE, self.images.append, qos.SENSOR_DATA)
        self.create_subscription(CameraInfo, topics.CAMERA_INFO, self.infos.append, qos.SENSOR_DATA)
        self.active = True

    def _on_joints(self, msg):
        self.joints.append(msg)
        if not self.active:
            return
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        force = self.jaw_effort(t)
        self.pub_arm.publish(Float64MultiArray(data=self.arm_cmd))
        self.pub_grip.publish(Float64MultiArray(data=[force, force]))


def _close(ex, *nodes) -> None:
    """Shut the executor down, close the simulator and destroy every node: a node left undestroyed
    stays on the domain while the process lives, and the lockstep simulator listens to
    /regrasp/object_state (another test's publisher would count it as its subscriber)."""
    ex.shutdown()
    for n in nodes:
        close = getattr(n, "close", None)
        if callable(close):
            close()
        n.destroy_node()


def _wait_matched(ex, sim, driver, timeout=10.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if (
            sim.pub_joints.get_subscription_count()
            and driver.pub_arm.get_subscription_count()
            and driver.pub_grip.get_subscription_count()
        ):
            return
        ex.spin_once(timeout_sec=0.01)
    raise AssertionError("publishers and subscriptions did not match")


def _run(ctx, periods, jaw_effort, **extra):
    sim = _sim(ctx, **extra)
    driver = Driver(ctx, jaw_effort)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(sim)
    ex.add_node(driver)
    try:
        _wait_matched(ex, sim, driver)
        sim.step()  # first state after matching (the one at start was published to nobody)
        end = time.monotonic() + 60.0
        while sim._periods < periods and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        for _ in range(20):
            ex.spin_once(timeout_sec=0.005)
        return sim, driver, ex
    except Exception:
        _close(ex, sim, driver)
        raise


def _slide_effort(t):
    # Clamp, then a weak clamp (N per pad: 0.5 N m, then 0.02 N m at the default 5 cm lever arm):
    # the bar slides; the trace depends on every step.
    return 10.0 if t < 0.05 else 0.4


def _trace(ctx, seed):
    sim, driver, ex = _run(ctx, 300, _slide_effort, **{"sim.seed": seed, "camera.pixel_noise": 2.0})
    try:
        truth = [
            (m.header.stamp.sec, m.header.stamp.nanosec, m.y, m.y_dot, m.gripper_height)
            for m in driver.truth
        ]
        images = [bytes(m.data) for m in driver.images]
        return truth, images, sim, driver
    finally:
        _close(ex, sim, driver)


def test_lockstep_runs_with_the_same_seed_are_identical(ros_context):
    truth_a, images_a, sim, driver = _trace(ros_context, seed=7)
    truth_b, images_b, _, _ = _trace(ros_context, seed=7)
    assert len(truth_a) >= 300 and truth_a[:300] == truth_b[:300]
    assert truth_a[0][2] > truth_a[299][2] + 0.01, "the weak clamp must let the bar slide down"
    n = min(len(images_a), len(images_b))
    assert n >= 55 and images_a[:n] == images_b[:n]
    # Camera every 5th period of 1 ms: 200 Hz of sim time; intrinsics as rendered.
    stamps = [m.header.stamp.nanosec * 1e-9 + m.header.stamp.sec for m in driver.images]
    assert np.allclose(np.diff(stamps), 0.005, atol=1e-6)
    info = driver.infos[-1]
    assert (info.width, info.height) == (320, 240) and driver.images[-1].encoding == "rgb8"
    assert list(info.k) == pytest.approx(sim.scene.cam.K)
    js = driver.joints[-1]
    assert list(js.name) == [
        "shoulder_joint",
        "elbow_joint",
        "wrist_pitch_joint",
        "jaw_left_joint",
        "jaw_right_joint",
    ]
    assert len(js.position) == len(js.velocity) == len(js.effort) == 5
    # prismatic jaws: effort is the pad force in N, the unit of their command (regrasp_common.jaws)
    assert js.effort[3:] == pytest.approx([0.4] * 2)
    assert list(sim.scene._jaw_tau) == pytest.approx([0.4 * sim.jaws.lever_arm] * 2)


def test_the_jaw_command_is_the_joints_effort_in_newtons_and_the_servo_applies_lever_arm_torque(
    ros_context,
):
    # /gripper_controller/commands carries each jaw joint's effort, N: its pad's force along the
    # prismatic joint (issue #29). With a 4 cm lever arm, 5 N is 0.2 N m on each simulated servo,
    # and /joint_states gives the 5 N back; taken as torques (the old unit) it would be 5 N m and
    # 125 N.
    sim, driver, ex = _run(ros_context, 20, lambda t: 5.0, **{"jaws.lever_arm": 0.04})
    try:
        assert list(sim.scene._jaw_tau) == pytest.approx([0.2, 0.2])
        assert list(driver.joints[-1].effort[3:]) == pytest.approx([5.0, 5.0])
        # beyond the servo's torque limit (8.4 N m): clamped, 8.4 / 0.04 = 210 N per pad
        driver.active = False
        driver.pub_grip.publish(Float64MultiArray(data=[1000.0, -1000.0]))
        for _ in range(20):
            ex.spin_once(timeout_sec=0.01)
        assert list(sim.scene._jaw_tau) == pytest.approx([8.4, -8.4])
        assert sim.scene.joint_state().effort[3:] == pytest.approx([210.0, -210.0])
    finally:
        _close(ex, sim, driver)


def test_bad_command_rejected_last_good_stands_and_reset(ros_context):
    sim, driver, ex = _run(ros_context, 20, lambda t: 6.0)
    try:
        driver.active = False
        driver.pub_grip.publish(Float64MultiArray(data=[0.1, float("inf")]))
        driver.pub_arm.publish(Float64MultiArray(data=[1.0, 2.0]))
        for _ in range(20):
            ex.spin_once(timeout_sec=0.01)
        assert sim.scene.joint_state().effort[3:] == pytest.approx([6.0] * 2)
        client = driver.create_client(ResetSim, topics.SIM_RESET)
        assert client.wait_for_service(timeout_sec=5.0)
        before = sim.sim_time
        future = client.call_async(ResetSim.Request(y=0.25))
        ex.spin_until_future_complete(future, timeout_sec=5.0)
        assert future.result().success, future.result().message
        assert sim.scene.ground_truth().y == pytest.approx(0.25, abs=1e-6)
        assert sim.sim_time > before, "sim time stays monotonic across a reset"
        future = client.call_async(ResetSim.Request(y=-0.1))
        ex.spin_until_future_complete(future, timeout_sec=5.0)
        assert not future.result().success and "outside the bar" in future.result().message
    finally:
        _close(ex, sim, driver)


def test_lockstep_timeout_steps_without_commands(ros_context):
    sim = _sim(ros_context, **{"sim.lockstep_timeout": 0.05, "camera.enabled": False})
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(sim)
    try:
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.01)
        assert 3 <= sim._periods <= 25
    finally:
        _close(ex, sim)


def test_bad_parameters_refused(ros_context):
    from regrasp_common.config import ConfigError

    with pytest.raises(ConfigError, match="sim.arm_command_interface"):
        _sim(ros_context, **{"sim.arm_command_interface": "position"})
    # Any camera rate up to one frame per physics step (1 kHz here); faster is refused.
    with pytest.raises(ConfigError, match=r"camera.rate = 2000.0 Hz .* physics step"):
        _sim(ros_context, **{"camera.rate": 2000.0})
    with pytest.raises(ConfigError, match="sim.wall_clock needs sim.lockstep false"):
        _sim(ros_context, **{"sim.wall_clock": True})


def test_ground_truth_at_its_rate_and_a_change_of_in_jaws_at_once(ros_context):
    # 200 Hz of ground truth on a 1 kHz control period: every 5th period, and the period on which
    # the bar leaves the jaws (the judge must see a drop when it happens, not up to 4 periods on).
    sim = _sim(ros_context, **{"sim.ground_truth_rate": 200.0, "camera.enabled": False})
    try:
        sent = []
        publish, truth = sim.pub_truth.publish, sim.scene.ground_truth

        def record(msg):
            sent.append((sim._periods, msg.in_jaws))
            publish(msg)

        def left_on_13():
            return dataclasses.replace(truth(), in_jaws=sim._periods < 13)

        sim.pub_truth.publish, sim.scene.ground_truth = record, left_on_13
        assert sim._periods == 0
        for _ in range(30):
            sim.step()
        # the first period, every 5th, and period 13 (in_jaws false from then on: on its change)
        every_5th = {(k, k < 13) for k in (5, 10, 15, 20, 25, 30)}
        assert sent == sorted(every_5th | {(1, True), (13, False)})
    finally:
        sim.close()
        sim.destroy_node()


class Tracker(Node):
    """Stands in for the tracker: answers the images it got with their object states when told."""

    def __init__(self, ctx):
        super().__init__("fake_tracker", context=ctx)
        from regrasp_interfaces.msg import ObjectState

        self.msg = ObjectState
        self.pub = self.create_publisher(ObjectState, topics.OBJECT_STATE, qos.CONTROL)
        self.pending = []
        self.create_subscription(
            Image, topics.CAMERA_IMAGE, lambda m: self.pending.append(m.header), qos.SENSOR_DATA
        )

    def answer(self) -> None:
        for header in self.pending:
            self.pub.publish(self.msg(header=header, valid=True, y=0.05))
        self.pending.clear()


def _spin(ex, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.005)


def test_lockstep_waits_for_the_trackers_answer_to_each_frame(ros_context):
    # The supervisor's step must see the frames a period delivered whatever order the executor
    # runs the callbacks in: the period's joint states wait for the tracker's answer; a tracker
    # silent for a whole lockstep_timeout is taken as dead until it speaks again.
    sim = _sim(ros_context, **{"sim.lockstep_timeout": 0.5})
    driver, tracker = Driver(ros_context, lambda t: 6.0), Tracker(ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (sim, driver, tracker):
        ex.add_node(n)
    try:
        _wait_matched(ex, sim, driver)
        end = time.monotonic() + 10.0
        while not tracker.pub.get_subscription_count() and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.01)
        # frames sent before it was up timed out (taken as dead): it answers one, and is waited for
        sim.step()
        end = time.monotonic() + 10.0
        while not tracker.pending and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.005)
        answered = tracker.pending[-1]
        tracker.answer()
        _spin(ex, 0.02)
        end = time.monotonic() + 10.0
        while not tracker.pending and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.005)
        assert tracker.pending, "no frame"
        frame = tracker.pending[-1].stamp
        _spin(ex, 0.05)  # what was under way arrives
        periods, joints = sim._periods, len(driver.joints)
        _spin(ex, 0.2)  # less than half the timeout: held
        assert (sim._periods, len(driver.joints)) == (periods, joints)
        tracker.answer()
        _spin(ex, 0.05)
        assert len(driver.joints) > joints and sim._periods > periods
        stamps = [m.header.stamp for m in driver.joints[joints:]]
        assert (stamps[0].sec, stamps[0].nanosec) >= (frame.sec, frame.nanosec)
        # Silent for longer than the timeout: taken as dead, the loop goes on without it.
        _spin(ex, 0.8)
        moving = sim._periods
        _spin(ex, 0.3)  # less than the timeout: a held frame would stop it at one frame
        assert sim._periods > moving + 20, "a dead tracker must not hold the loop"
        # A repeat of an old state is not an answer; a new frame's answer is: waited for again.
        tracker.pub.publish(tracker.msg(header=answered, valid=True, y=0.05))
        _spin(ex, 0.02)
        assert sim._tracker_dead
        tracker.answer()
        _spin(ex, 0.05)
        periods = sim._periods
        _spin(ex, 0.1)
        assert sim._periods - periods <= 6, "after it spoke, a frame waits for its answer"
    finally:
        _close(ex, sim, driver, tracker)


def test_a_late_wall_clock_simulator_skips_ahead_instead_of_bursting(ros_context):
    # On the wall clock the simulator is the hardware: a period it missed is not made up for by a
    # burst of periods that would run the plant open-loop, the controller's callbacks queued
    # behind it. At most WALL_CLOCK_MAX_BATCH periods per tick; the rest of the lag is skipped.
    from regrasp_sim.sim_node import WALL_CLOCK_MAX_BATCH

    sim = _sim(
        ros_context,
        **{"sim.lockstep": False, "sim.wall_clock": True, "sim.control_period": 0.004},
    )
    try:
        sim._time_base -= 0.5  # half a second behind the wall clock
        before, lag = sim._periods, time.time() - sim.sim_time
        sim._on_free_run_timer()
        assert sim._periods - before == WALL_CLOCK_MAX_BATCH
        # the lag less the periods stepped is skipped (whole periods), and sim time is back at
        # the wall clock
        assert sim.skipped == pytest.approx(lag - WALL_CLOCK_MAX_BATCH * 0.004, abs=0.0045)
        assert sim.sim_time == pytest.approx(time.time(), abs=0.01)
        assert sim.status().values["skipped_s"] == sim.skipped
    finally:
        sim.destroy_node()

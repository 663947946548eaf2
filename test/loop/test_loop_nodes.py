"""The arm controller and the gripper torque driver, each spun in-process against a test rig that
plays the simulator (sim time on /clock, joint states, a kinematic arm that does what it is
told)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import AccelStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from regrasp_common import node_main, qos, topics
from regrasp_control.arm import ArmKinematics
from regrasp_control.arm_controller_node import ArmControllerNode
from regrasp_control.gripper_driver_node import GripperDriverNode
from regrasp_description import ARM_JOINTS, JAW_JOINTS, START_POSE, urdf_path
from regrasp_interfaces.msg import GripperDriverStatus, GripperState, NormalForceCommand

pytestmark = pytest.mark.ros
DT = 0.001
SIM_TIME = [Parameter("use_sim_time", value=True)]


def to_msg(t: float) -> TimeMsg:
    sec = int(math.floor(t))
    return TimeMsg(sec=sec, nanosec=int(round((t - sec) * 1e9)))


class Rig:
    """A node with the simulator's side of the topics and an executor with the node under test."""

    def __init__(self, ctx, node_under_test):
        self.node = Node("rig", context=ctx)
        self.dut = node_under_test
        self.ex = SingleThreadedExecutor(context=ctx)
        self.ex.add_node(self.node)
        self.ex.add_node(node_under_test)
        self.inbox: dict[str, list] = {}
        self.t = 1.0
        self.clock_pub = self.node.create_publisher(Clock, topics.CLOCK, 10)

    def listen(self, msg_type, topic):
        self.inbox[topic] = []
        self.node.create_subscription(msg_type, topic, self.inbox[topic].append, qos.CONTROL)

    def publisher(self, msg_type, topic):
        return self.node.create_publisher(msg_type, topic, qos.CONTROL)

    def tick(self, dt=DT):
        self.t += dt
        self.clock_pub.publish(Clock(clock=to_msg(self.t)))

    def spin_until(self, predicate, timeout=3.0):
        return node_main.spin_until(self.ex, predicate, timeout)

    def wait_matched(self, *pubs):
        assert self.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs)), (
            "no match"
        )

    def close(self):
        self.ex.shutdown()
        self.dut.destroy_node()
        self.node.destroy_node()


def test_arm_controller_closes_the_loop_on_planar3(ros_context):
    arm = "planar3"
    dut = ArmControllerNode(
        context=ros_context,
        parameter_overrides=SIM_TIME
        + [
            Parameter("arm", value=arm),
            Parameter("command_timeout", value=0.02),
            Parameter("stop_deceleration", value=20.0),
        ],
    )
    rig = Rig(ros_context, dut)
    kin = ArmKinematics.from_file(urdf_path(arm), ARM_JOINTS[arm])
    rig.listen(GripperState, topics.GRIPPER_STATE)
    rig.listen(Float64MultiArray, topics.ARM_COMMANDS)
    js_pub = rig.publisher(JointState, topics.JOINT_STATES)
    accel_pub = rig.publisher(AccelStamped, topics.GRIPPER_ACCEL_CMD)
    rig.wait_matched(js_pub, accel_pub)
    states, cmds = rig.inbox[topics.GRIPPER_STATE], rig.inbox[topics.ARM_COMMANDS]
    q = np.array(START_POSE[arm], dtype=float)
    dq = np.zeros_like(q)
    start = kin.state(q)

    def step(accel: float | None):
        """One lockstep period: clock, joint states (arm and, separately, jaws), command,
        integrate."""
        nonlocal q, dq
        rig.tick()
        n_states, n_cmds = len(states), len(cmds)
        js = JointState(name=list(ARM_JOINTS[arm]), position=q.tolist(), velocity=dq.tolist())
        js.header.stamp = to_msg(rig.t)
        js_pub.publish(js)
        jaws = JointState(name=list(JAW_JOINTS), position=[0.01, 0.01], velocity=[0.0, 0.0])
        jaws.header.stamp = js.header.stamp
        js_pub.publish(jaws)  # merged by name: it must not disturb the arm's state
        assert rig.spin_until(lambda: len(states) >= n_states + 2)
        if accel is not None:
            cmd = AccelStamped()
            cmd.header.stamp = js.header.stamp
            cmd.accel.linear.z = accel
            accel_pub.publish(cmd)
        got = rig.spin_until(lambda: len(cmds) > n_cmds, timeout=0.05 if accel is None else 3.0)
        if got:
            dq = np.array(cmds[-1].data)
            assert dq.shape == (kin.n,)
            q = q + dq * DT
        return got

    for _ in range(3):  # the supervisor holds still first
        assert step(0.0)
    start = kin.state(q)
    profile = [6.0] * 100 + [-6.0] * 100  # up and stop again: 0.2 s, 6 cm
    heights = []
    for a in profile:
        assert step(a), "no arm command for an accel command"
        heights.append(kin.state(q).height)
    # The gripper state tells the height and velocity of the contact frame from the joint states.
    last = states[-1]
    assert last.valid and last.header.frame_id == "world"
    assert last.height == pytest.approx(kin.state(q - dq * DT).height, abs=1e-9)
    v_ref = np.cumsum(profile) * DT
    z_ref = start.height + np.cumsum(v_ref) * DT
    assert np.max(np.abs(np.array(heights) - z_ref)) < 1e-3
    assert heights[99] - start.height > 0.02
    st = kin.state(q)
    assert abs(st.position[0] - start.position[0]) < 1e-3 and abs(st.pitch - start.pitch) < 2e-3

    # Silence on the accel topic: after the timeout every joint state brings a stopping command.
    for _ in range(50):
        step(6.0)  # moving up at 0.3 m/s
    assert kin.state(q, dq).vertical_velocity > 0.25
    n_before = len(cmds)
    for _ in range(120):
        step(None)
    assert len(cmds) - n_before > 80, "the controller must keep commanding the stop"
    assert abs(kin.state(q, dq).vertical_velocity) < 1e-3
    assert np.max(np.abs(dq)) < 1e-2
    rig.close()


def test_gripper_driver_forces_saturation_rejection_and_hold(ros_context):
    # /gripper_controller/commands carries the jaw joints' efforts: each pad's force along its
    # prismatic joint, N (f_N / 2 each), not the actuators' torques (issue #29). A lever arm of
    # 4 cm tells the two apart (9 N: 4.5 N per pad, 0.18 N m per actuator).
    dut = GripperDriverNode(
        context=ros_context,
        parameter_overrides=SIM_TIME
        + [
            Parameter("jaws.lever_arm", value=0.04),
            Parameter("jaws.torque_limit", value=2.0),
            Parameter("silence_timeout", value=0.05),
            Parameter("hold_period", value=0.01),
        ],
    )
    rig = Rig(ros_context, dut)
    rig.listen(Float64MultiArray, topics.GRIPPER_COMMANDS)
    rig.listen(GripperDriverStatus, topics.GRIPPER_DRIVER_STATUS)
    pub = rig.publisher(NormalForceCommand, topics.NORMAL_FORCE_CMD)
    rig.wait_matched(pub)
    forces, status = rig.inbox[topics.GRIPPER_COMMANDS], rig.inbox[topics.GRIPPER_DRIVER_STATUS]

    # Before any command: nothing, even after a long time (no force is invented).
    for _ in range(20):
        rig.tick(0.01)
        rig.ex.spin_once(timeout_sec=0.01)
    assert forces == []

    def command(f):
        n = len(forces)
        rig.tick()
        pub.publish(NormalForceCommand(normal_force=f))
        assert rig.spin_until(lambda: len(forces) > n and len(status) > n)
        return forces[-1].data.tolist(), status[-1]

    jaw, st = command(9.0)
    assert jaw == pytest.approx([4.5, 4.5]) and not st.saturated and not st.holding_on_silence
    assert list(st.jaw_torque) == pytest.approx([0.18, 0.18])  # the torques: 4.5 N x 4 cm
    # The torque limit is a force limit of 2.0 N m / 0.04 m = 50 N per pad: f_N up to 100 N.
    jaw, st = command(200.0)
    assert jaw == pytest.approx([50.0, 50.0]) and st.saturated
    assert st.applied_force == pytest.approx(100.0)
    assert list(st.jaw_torque) == pytest.approx([2.0, 2.0])
    jaw, st = command(12.0)
    jaw, st = command(float("nan"))  # refused: the last good clamp goes out again
    assert jaw == pytest.approx([6.0, 6.0]) and math.isnan(st.commanded_force)
    jaw, st = command(-3.0)
    assert jaw == pytest.approx([6.0, 6.0]) and st.applied_force == pytest.approx(12.0)

    # Silence: after the timeout the timer keeps sending the same clamp, flagged.
    n = len(forces)
    for _ in range(30):  # 0.3 s of sim time
        rig.tick(0.01)
        rig.spin_until(lambda: False, timeout=0.02)
    held = [s for s in status[n:] if s.holding_on_silence]
    assert len(held) >= 15
    assert all(list(t.data) == pytest.approx([6.0, 6.0]) for t in forces[n:])
    # A new command ends the hold.
    jaw, st = command(0.0)
    assert jaw == [0.0, 0.0] and not st.holding_on_silence
    rig.close()


def test_real_time_slows_the_gripper_drivers_hold_stream_only_on_the_wall_clock():
    # In lockstep the simulator waits for the hold stream every period; on the wall clock nothing
    # waits, so it only has to notice the silence in time (each tick is a wake-up).
    from regrasp_bringup.graph import REAL_TIME_HOLD_PERIOD_S, node_parameters
    from regrasp_control.gripper_driver_node import HOLD_PERIOD_S, SILENCE_TIMEOUT_S

    lockstep = node_parameters("gripper_driver", "planar3", None)
    real_time = node_parameters("gripper_driver", "planar3", None, real_time=True)
    assert "hold_period" not in lockstep
    assert real_time["hold_period"] == REAL_TIME_HOLD_PERIOD_S
    assert HOLD_PERIOD_S < REAL_TIME_HOLD_PERIOD_S <= SILENCE_TIMEOUT_S / 2
    # A user's override still wins.
    mine = node_parameters(
        "gripper_driver", "planar3", {"gripper_driver": {"hold_period": 0.002}}, real_time=True
    )
    assert mine["hold_period"] == 0.002

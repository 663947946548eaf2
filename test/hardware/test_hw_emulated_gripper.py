"""The emulated-gripper path of `--hardware-gripper emulated`: the controller's jaw efforts (N) ->
Dynamixel driver -> emulated bus -> bridge -> the simulator's remapped jaw command topic (N), and
the simulator's jaw joint states -> emulated Present Position/Velocity -> the driver's jaw
JointState on the side topic."""

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from regrasp_common import node_main, topics
from regrasp_common.qos import CONTROL
from regrasp_hardware.dynamixel import bus as dxl_bus
from regrasp_hardware.emulated_gripper import (
    HARDWARE_JOINT_STATES,
    SIM_GRIPPER_COMMANDS,
    SIM_REMAP_ARGS,
)

pytestmark = pytest.mark.ros


def spin_until(executor, cond, timeout=5.0):
    return node_main.spin_until(executor, cond, timeout, step_s=0.005)


def test_the_remap_moves_a_node_s_jaw_command_subscription_to_the_sim_topic(ros_context):
    """What the simulator node gets: its /gripper_controller/commands subscription listens on
    /sim/gripper_controller/commands, so only the bridge's commands reach it."""
    sim_like = Node("sim_like", context=ros_context, cli_args=SIM_REMAP_ARGS)
    got = []
    sim_like.create_subscription(Float64MultiArray, topics.GRIPPER_COMMANDS, got.append, CONTROL)
    probe = Node("remap_probe", context=ros_context)
    to_sim = probe.create_publisher(Float64MultiArray, SIM_GRIPPER_COMMANDS, CONTROL)
    direct = probe.create_publisher(Float64MultiArray, topics.GRIPPER_COMMANDS, CONTROL)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(sim_like)
    ex.add_node(probe)
    try:
        assert spin_until(ex, lambda: to_sim.get_subscription_count() > 0)
        assert direct.get_subscription_count() == 0
        to_sim.publish(Float64MultiArray(data=[1.0, 2.0]))
        assert spin_until(ex, lambda: got) and list(got[0].data) == [1.0, 2.0]
    finally:
        ex.shutdown()
        sim_like.destroy_node()
        probe.destroy_node()


def test_jaw_efforts_and_jaw_states_travel_through_the_bus(ros_context):
    from regrasp_hardware.emulated_gripper_rig import EmulatedGripperRig

    old = dxl_bus.dynamixel_sdk.port_handler.LATENCY_TIMER
    rig = EmulatedGripperRig(
        ros_context,
        parameter_overrides=[Parameter("hardware.packet_latency", Parameter.Type.DOUBLE, 0.01)],
    )
    emu, driver, bridge = rig.emulated, rig.driver, rig.bridge
    fake_sim = Node("fake_sim", context=ros_context)
    sim_cmds, hw_js = [], []
    fake_sim.create_subscription(Float64MultiArray, SIM_GRIPPER_COMMANDS, sim_cmds.append, CONTROL)
    fake_sim.create_subscription(JointState, HARDWARE_JOINT_STATES, hw_js.append, CONTROL)
    ctl = fake_sim.create_publisher(Float64MultiArray, topics.GRIPPER_COMMANDS, CONTROL)
    sim_js = fake_sim.create_publisher(JointState, topics.JOINT_STATES, CONTROL)
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (driver, bridge, fake_sim):
        ex.add_node(n)
    try:
        assert spin_until(
            ex,
            lambda: (
                ctl.get_subscription_count() > 0
                and sim_js.get_subscription_count() > 0
                and bridge.sim_pub.get_subscription_count() > 0
            ),
        )
        # the simulator's jaws are 8 mm closed, closing at 1 cm/s; the arm joints are ignored
        sim_js.publish(
            JointState(
                name=["shoulder_joint", "jaw_left_joint", "jaw_right_joint"],
                position=[0.3, 0.008, 0.008],
                velocity=[0.0, 0.01, 0.01],
            )
        )
        spin_until(ex, lambda: False, timeout=0.05)
        # both jaw command topics carry the joints' efforts, N: the 9 N catch clamp is 4.5 N per
        # pad, 0.225 N m on each servo with the 5 cm lever, and the simulator gets 4.5 N back
        ctl.publish(Float64MultiArray(data=[4.5, 4.5]))
        assert spin_until(ex, lambda: sim_cmds and sim_cmds[-1].data[0] > 4.0)
        # 3.36 mA steps: about 0.003 N m, 0.06 N on the pad
        assert list(sim_cmds[-1].data) == pytest.approx([4.5, 4.5], abs=0.06)
        assert emu.jaw_torques() == pytest.approx([0.225, 0.225], abs=0.003)
        # the driver's jaw effort is the pad force, N: 0.225 N m / 0.05 m = 4.5 N
        assert spin_until(ex, lambda: hw_js and hw_js[-1].effort[0] > 4.0)
        js = hw_js[-1]
        assert list(js.position) == pytest.approx([0.008, 0.008], abs=0.0001)  # 4096 ticks/rev
        assert list(js.velocity) == pytest.approx([0.01, 0.01], abs=0.0015)  # 0.229 rpm steps
        # a servo in overload shuts itself down (its jaw goes limp); the driver keeps the other's
        # grip (the cycle that found the alert had written 6 N, 0.3 N m) and refuses new commands
        emu.bus.inject_hardware_error(2, 0x20)
        ctl.publish(Float64MultiArray(data=[6.0, 6.0]))
        assert spin_until(ex, lambda: driver.core.state.value == "fault")
        spin_until(ex, lambda: False, timeout=0.1)
        left, right = sim_cmds[-1].data
        assert left == pytest.approx(6.0, abs=0.06) and right == 0.0
        ctl.publish(Float64MultiArray(data=[0.0, 0.0]))  # refused in the fault: no letting go
        spin_until(ex, lambda: False, timeout=0.1)
        assert sim_cmds[-1].data[0] == pytest.approx(6.0, abs=0.06)
    finally:
        ex.shutdown()
        fake_sim.destroy_node()
        rig.close()
        dxl_bus.dynamixel_sdk.port_handler.LATENCY_TIMER = old

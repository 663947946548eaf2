"""In-process bringup: the graph's nodes from the config file in one executor.

`loop_graph(ctx, ...)` is the helper for the full-loop regrasp tests, which need the simulator and
the supervisor (written by others): they build the whole graph with it and spin until the Regrasp
action or /regrasp/status says done.
"""

from __future__ import annotations

import importlib.util
import math
import os

import pytest
from builtin_interfaces.msg import Time as TimeMsg
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from regrasp_bringup.graph import NODES, build_graph
from regrasp_common import qos, topics
from regrasp_common.config import ConfigError
from regrasp_interfaces.msg import GripperDriverStatus, NormalForceCommand

pytestmark = pytest.mark.ros
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIM_CONFIG = os.path.join(REPO, "config", "sim_paper.yaml")
OURS = ("arm_motion", "gripper_driver")


def loop_graph(
    ctx, config=SIM_CONFIG, arm="planar3", executor="single", nodes=None, overrides=None
):
    """The graph on the test's context (the `ros_context` fixture); shut it down in a finally."""
    return build_graph(
        config, arm=arm, overrides=overrides, executor=executor, context=ctx, nodes=nodes
    )


def exists(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def test_graph_builds_what_exists_from_the_config(ros_context):
    graph = loop_graph(
        ros_context,
        arm="iiwa",
        overrides={"gripper_driver": {"jaws.torque_limit": 1.5}, "*": {"use_sim_time": False}},
    )
    try:
        for spec in NODES:
            assert exists(spec.module), spec.module  # every node of the graph is written
        for name in OURS:
            assert name in graph.nodes
        arm = graph.nodes["arm_motion"]
        assert arm.get_parameter("arm").value == "iiwa" and arm.kin.n == 7
        gd = graph.nodes["gripper_driver"]
        assert gd.get_parameter("jaws.torque_limit").value == 1.5  # the override wins
        from regrasp_common.config import load_config

        # the file's jaws section, the one the simulator reads too
        lever = load_config(SIM_CONFIG, sections=("jaws",)).jaws.lever_arm
        assert gd.get_parameter("jaws.lever_arm").value == lever
        assert graph.nodes["sim"].jaws.lever_arm == lever
        assert gd.get_parameter("use_sim_time").value is False
    finally:
        graph.shutdown()
    graph.shutdown()  # idempotent


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(config="/nonexistent.yaml"), "does not exist"),
        (dict(arm="scara"), "arm = 'scara'"),
        (dict(executor="multi"), "executor = 'multi'"),
        (dict(nodes=["planner"]), "unknown node 'planner'"),
        (dict(overrides={"armcontroller": {"x": 1}}), "unknown node 'armcontroller'"),
    ],
)
def test_bad_input_is_refused_before_any_node(ros_context, kwargs, match):
    with pytest.raises(ConfigError, match=match):
        loop_graph(ros_context, **kwargs)


@pytest.mark.parametrize("executor", ["single", "events"])
def test_gripper_driver_holds_on_silence_under_either_executor(ros_context, executor):
    graph = loop_graph(
        ros_context,
        executor=executor,
        nodes=["gripper_driver"],
        overrides={"gripper_driver": {"silence_timeout": 0.02, "hold_period": 0.005}},
    )
    rig = Node("rig", context=ros_context)
    graph.executor.add_node(rig)
    try:
        clock = rig.create_publisher(Clock, topics.CLOCK, 10)
        force = rig.create_publisher(NormalForceCommand, topics.NORMAL_FORCE_CMD, qos.CONTROL)
        torques, status = [], []
        rig.create_subscription(
            Float64MultiArray, topics.GRIPPER_COMMANDS, torques.append, qos.CONTROL
        )
        rig.create_subscription(
            GripperDriverStatus, topics.GRIPPER_DRIVER_STATUS, status.append, qos.CONTROL
        )
        assert graph.spin_until(lambda: force.get_subscription_count() > 0, 5.0)
        t = 10.0
        clock.publish(Clock(clock=TimeMsg(sec=10)))
        force.publish(NormalForceCommand(normal_force=9.0))
        assert graph.spin_until(lambda: len(torques) == 1, 5.0)
        # Sim time runs on (a busy loop at 1 kHz of sim time), commands have stopped.
        for _ in range(200):
            t += 0.001
            sec = math.floor(t)
            clock.publish(Clock(clock=TimeMsg(sec=sec, nanosec=int((t - sec) * 1e9))))
            graph.spin_once(0.001)
        graph.spin_for(0.1)
        held = [s for s in status if s.holding_on_silence]
        assert len(held) >= 10, f"{executor}: {len(held)} hold messages in 0.2 s of sim time"
        # each jaw's pad force, N (f_N / 2), as long as the hold lasts
        assert all(list(m.data) == pytest.approx([4.5, 4.5]) for m in torques)
    finally:
        graph.executor.remove_node(rig)
        rig.destroy_node()
        graph.shutdown()


@pytest.mark.parametrize("executor", ["single", "events"])
def test_an_in_process_graph_takes_sim_time_from_one_clock_subscription(ros_context, executor):
    # One /clock callback per period for the process, not one per node: every node's clock still
    # follows the simulator's, a node added later (the session's recorder) joins it, and a node on
    # the wall clock is left alone.
    graph = loop_graph(
        ros_context, executor=executor, nodes=["sim", "gripper_driver", "robot_state"]
    )
    later = Node("later", context=ros_context, parameter_overrides=[_sim_time()])
    wall = Node("wall", context=ros_context)
    graph.executor.add_node(later)
    try:
        assert graph.share_clock(later, wall) == 1
        sim = graph.nodes["sim"]
        assert sim.count_subscribers(topics.CLOCK) == 1
        # The lockstep simulator steps on its own after its timeout while no commands come.
        assert graph.spin_until(lambda: sim.sim_time > 0.01, 20.0)
        graph.spin_for(0.05)
        t = sim.sim_time
        for node in [*graph.nodes.values(), later]:
            assert node.get_clock().ros_time_is_active, node.get_name()
            seen = node.get_clock().now().nanoseconds * 1e-9
            assert 0.0 < seen <= t + 1e-9 and seen > t - 0.05, (node.get_name(), seen, t)
        assert not wall.get_clock().ros_time_is_active
    finally:
        graph.executor.remove_node(later)
        later.destroy_node()
        wall.destroy_node()
        graph.shutdown()


def _sim_time():
    from rclpy.parameter import Parameter

    return Parameter("use_sim_time", value=True)

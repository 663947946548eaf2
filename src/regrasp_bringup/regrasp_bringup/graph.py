"""In-process bringup: the whole node graph in one process and one executor (tests, determinism).

    graph = build_graph("config/sim_paper.yaml", arm="planar3")
    try:
        graph.spin_until(lambda: graph.nodes["supervisor"].done, timeout=30.0)
    finally:
        graph.shutdown()

Every node reads the same config file exactly as a separate process would (`--ros-args
--params-file <config> -p use_sim_time:=true`, given to the node as its `cli_args`), plus
per-node overrides. The arm chosen here wins over the file's `sim.arm` for both the simulator and
the arm controller, so they load the same URDF. A node class must accept Node's
keyword arguments (context, cli_args, parameter_overrides) and may have `close()`, called at
shutdown.

Executors: "single" (rclpy SingleThreadedExecutor, about 400 lockstep cycles/s here) or "events"
(rclpy.experimental.EventsExecutor, several times faster; its timers fire only under spin calls with
a timeout, which is all this module uses, and it keeps calling callbacks of nodes destroyed while it
still holds them, so `shutdown` stops the executor before it destroys any node). See
docs/real_time.md.

Real time (`real_time=True` of `node_parameters`): every node on the system clock (use_sim_time
false, as on a robot), the simulator free-running at real-time factor 1 with stamps on the system
clock (sim.wall_clock), the tracker taking the newest image (best effort) instead of every one.
"""

from __future__ import annotations

import importlib
import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

from regrasp_common.config import ConfigError, read_yaml, ros_params_file
from regrasp_common.ros_env import ensure_ros_environment

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph: its name, where its class is, and how `regrasp run` finds it."""

    name: str
    module: str
    cls: str
    package: str
    executable: str


# In start order: the simulator first (it owns /clock), the supervisor last.
NODES: tuple[NodeSpec, ...] = (
    NodeSpec("sim", "regrasp_sim.sim_node", "SimNode", "regrasp_sim", "sim_node"),
    NodeSpec(
        "tracker",
        "regrasp_perception.tracker_node",
        "TrackerNode",
        "regrasp_perception",
        "tracker_node",
    ),
    NodeSpec(
        "arm_motion",
        "regrasp_control.arm_controller_node",
        "ArmControllerNode",
        "regrasp_control",
        "arm_motion_node",
    ),
    NodeSpec(
        "gripper_driver",
        "regrasp_control.gripper_driver_node",
        "GripperDriverNode",
        "regrasp_control",
        "gripper_driver_node",
    ),
    NodeSpec(
        "robot_state",
        "regrasp_description.robot_state_node",
        "RobotStateNode",
        "regrasp_description",
        "robot_state_node",
    ),
    NodeSpec(
        "supervisor",
        "regrasp_control.supervisor_node",
        "SupervisorNode",
        "regrasp_control",
        "supervisor_node",
    ),
)
NODE_NAMES = tuple(s.name for s in NODES)
# Nodes a run may add to the graph's processes: the recorder, composed with the loop's nodes in
# real time (launcher.LOOP_NODES: a topic recorded from another process costs its publisher a
# cross-process delivery per message, docs/real_time.md).
RECORDER = "recorder"
EXTRA_NODES: tuple[NodeSpec, ...] = (
    NodeSpec(
        RECORDER,
        "regrasp_bringup.recorder_node",
        "RecorderNode",
        "regrasp_bringup",
        "recorder_node",
    ),
)
EXECUTORS = ("single", "events")
ALL_NODES = "*"  # key of `overrides` that applies to every node


def spec_of(name: str) -> NodeSpec:
    for s in NODES + EXTRA_NODES:
        if s.name == name:
            return s
    raise ConfigError(f"unknown node '{name}'; the graph's nodes: {', '.join(NODE_NAMES)}")


def check_config(config_path: str | Path) -> Path:
    """The params file the nodes are given for a config file, which must exist and be a params
    file (its sections are checked by the nodes): the file, or an overlay's flattened form."""
    p = Path(config_path)
    read_yaml(p)  # raises ConfigError naming the file
    return ros_params_file(p.resolve())


def arm_of(config_path: str | Path, arm: str | None) -> str:
    """The arm to bring up: the argument, else the config's sim.arm, else planar3."""
    if arm is None:
        arm = (read_yaml(config_path).get("sim") or {}).get("arm", "planar3")
    from regrasp_description import ARMS

    if arm not in ARMS:
        raise ConfigError(f"arm = {arm!r} is not one of {', '.join(ARMS)}")
    return arm


# Ground truth is for the observer and the recorder only: in real time 100 Hz of it (a drop, a
# change of in_jaws, goes out at once), not one message per control period.
REAL_TIME_GROUND_TRUTH_RATE = 100.0
# The gripper driver's hold stream: in lockstep it must send every period (the simulator waits for
# it), on the wall clock nothing waits and the jaws keep their last command, so it need only notice
# the silence; every timer tick costs a wake-up (benchmarks/loop_timing.py prints its CPU).
REAL_TIME_HOLD_PERIOD_S = 0.01


def real_time_parameters(name: str) -> dict[str, Any]:
    """What real time changes for one node: the system clock instead of sim time for everyone,
    the simulator free-running on it, the tracker on the newest image."""
    params: dict[str, Any] = {"use_sim_time": False}
    if name == "sim":
        params.update(
            {
                "sim.lockstep": False,
                "sim.wall_clock": True,
                "sim.real_time_factor": 1.0,
                "sim.ground_truth_rate": REAL_TIME_GROUND_TRUTH_RATE,
                "sim.render_worker": True,
            }
        )
    if name == "tracker":
        params["tracker.reliable_images"] = False
    if name == "gripper_driver":
        params["hold_period"] = REAL_TIME_HOLD_PERIOD_S
    return params


def node_parameters(
    name: str,
    arm: str,
    overrides: Mapping[str, Mapping[str, Any]] | None,
    real_time: bool = False,
) -> dict[str, Any]:
    """The parameters set on top of the config file for one node (sim time, arm, overrides); the
    jaws come from the file's `jaws` section, which every node that needs them reads."""
    params: dict[str, Any] = {"use_sim_time": True}
    if real_time:
        params.update(real_time_parameters(name))
    if name == "sim":
        params["sim.arm"] = arm
    if name in ("arm_motion", "robot_state"):
        params["arm"] = arm
    for key in (ALL_NODES, name):
        params.update(dict((overrides or {}).get(key, {})))
    return params


def namespace_arguments(namespace: str | None) -> list[str]:
    """`-r __ns:=/NS` for a node's --ros-args ([] for none); ConfigError naming a bad namespace."""
    from regrasp_common.topics import check_namespace

    try:
        ns = check_namespace(namespace or "")
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc
    return ["-r", f"__ns:={ns}"] if ns else []


def check_overrides(overrides) -> None:
    for key in overrides or {}:
        if key != ALL_NODES:
            spec_of(key)


def load_class(spec: NodeSpec):
    """The node class of a spec (an import error is an error: every node of the graph exists)."""
    return getattr(importlib.import_module(spec.module), spec.cls)


# Graph.serve checks for a stop this often (callbacks), and waits at most this long for one (s).
SERVE_CHECK_EVERY = 25
SERVE_IDLE_S = 0.02

# The node whose /clock subscription feeds every sim-time clock of an in-process graph: the
# simulator publishes /clock, so when it is gone the clock stops anyway.
CLOCK_SOURCE = "sim"


def share_sim_clock(source, nodes) -> int:
    """Every node of `nodes` on sim time takes its clock from `source`'s /clock subscription and
    drops its own: one /clock callback per period for the process instead of one per node.
    Returns how many nodes were moved.

    rclpy has no public way to share a node's TimeSource, hence its private attributes (rclpy is
    pinned in requirements.lock; test_loop_graph's clock test guards this)."""
    shared = source._time_source
    if not shared.ros_time_is_active:
        return 0
    moved = 0
    for node in nodes:
        own = node._time_source
        if node is source or own is shared or not own.ros_time_is_active:
            continue
        own.detach_node()  # destroys the node's own /clock subscription
        own._associated_clocks.discard(node.get_clock())
        shared.attach_clock(node.get_clock())
        node._time_source = shared
        moved += 1
    return moved


@dataclass
class Graph:
    """The node set in one executor."""

    nodes: dict[str, Any]
    executor: Any
    context: Any
    owns_context: bool = False
    _closed: bool = False

    def share_clock(self, *nodes) -> int:
        """Give `nodes` (added to this process after the graph: recorder, client, rigs) the
        graph's one /clock subscription (share_sim_clock); 0 without a simulator on sim time."""
        source = self.nodes.get(CLOCK_SOURCE)
        return share_sim_clock(source, nodes) if source is not None else 0

    def spin_once(self, timeout: float = 0.01) -> None:
        from regrasp_common.node_main import INTERRUPT

        INTERRUPT.spin_once(self.executor, timeout)

    def spin_until(self, predicate: Callable[[], bool], timeout: float) -> bool:
        """Spin until predicate() is true (True) or `timeout` wall seconds passed (False)."""
        from regrasp_common.node_main import spin_until

        return spin_until(self.executor, predicate, timeout, context=self.context)

    def serve(self, stopped: Callable[[], bool], seconds: float = math.inf) -> None:
        """Spin until stopped() (checked every SERVE_CHECK_EVERY callbacks and at every idle
        timeout), the context ends, or `seconds` of wall time pass: a process that only serves
        its nodes (a composed loop, bringup). Cheaper per callback than spin_until, whose
        predicate and context check run around every callback: at a few thousand callbacks a
        second they cost a composed loop several percent of a core."""
        end = time.monotonic() + seconds
        ex, ctx = self.executor, self.context
        while not stopped() and ctx.ok() and time.monotonic() < end:
            for _ in range(SERVE_CHECK_EVERY):
                ex.spin_once(timeout_sec=SERVE_IDLE_S)

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, seconds)

    def shutdown(self) -> None:
        """Close and destroy every node, then the executor (and the context if the graph made
        it)."""
        if self._closed:
            return
        self._closed = True
        try:
            for name in reversed(list(self.nodes)):
                close = getattr(self.nodes[name], "close", None)
                if callable(close):
                    close()
        finally:
            # The EventsExecutor calls callbacks of nodes destroyed while it holds them: stop it and
            # let go of every node first, destroy them after.
            for node in self.nodes.values():
                self.executor.remove_node(node)
            self.executor.shutdown(timeout_sec=1.0)
            for name in reversed(list(self.nodes)):
                self.nodes[name].destroy_node()
        if self.owns_context:
            import rclpy

            rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> "Graph":
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()


def make_executor(kind: str, context):
    if kind == "single":
        from rclpy.executors import SingleThreadedExecutor

        return SingleThreadedExecutor(context=context)
    if kind == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=context)
    raise ConfigError(f"executor = {kind!r} is not one of {', '.join(EXECUTORS)}")


def build_graph(
    config_path: str | Path,
    arm: str | None = "planar3",
    overrides: Mapping[str, Mapping[str, Any]] | None = None,
    executor: str = "single",
    context=None,
    nodes: tuple[str, ...] | list[str] | None = None,
    remaps: Mapping[str, list[str]] | None = None,
    namespace: str = "",
    real_time: bool = False,
) -> Graph:
    """Create the graph's nodes (all, or those named in `nodes`) in one executor.

    overrides: {node name or "*": {parameter: value}}, applied after the config file.
    context: an initialised rclpy Context to use; None makes (and later shuts down) one.
    remaps: {node name: ["from:=to", ...]}, remapping rules as after `--ros-args -r`.
    namespace: every node's namespace ('' none, 'robot1' or '/robot1'); topics are relative.
    Raises ConfigError, before any node exists, for a bad file, arm, executor or node name.
    """
    cfg = check_config(config_path)
    arm = arm_of(cfg, arm)
    check_overrides(overrides)
    ns_args = namespace_arguments(namespace)
    wanted = [spec_of(n) for n in (nodes if nodes is not None else NODE_NAMES)]
    if executor not in EXECUTORS:
        raise ConfigError(f"executor = {executor!r} is not one of {', '.join(EXECUTORS)}")
    ensure_ros_environment()
    import rclpy
    from rclpy.parameter import Parameter

    from regrasp_common.params import check_undeclared_overrides

    owns = context is None
    if owns:
        context = rclpy.Context()
        rclpy.init(context=context)
    built: dict[str, Any] = {}
    ex = None
    try:
        ex = make_executor(executor, context)
        for spec in wanted:
            cls = load_class(spec)
            params = [
                Parameter(k, value=v)
                for k, v in node_parameters(spec.name, arm, overrides, real_time).items()
            ]
            cli = ["--ros-args", "--params-file", str(cfg), *ns_args]
            for rule in (remaps or {}).get(spec.name, []):
                cli += ["-r", rule]
            node = cls(context=context, cli_args=cli, parameter_overrides=params)
            built[spec.name] = node
            check_undeclared_overrides(node)
            ex.add_node(node)
    except BaseException:
        for node in reversed(list(built.values())):
            close = getattr(node, "close", None)
            if callable(close):
                close()
            node.destroy_node()
        if ex is not None:
            ex.shutdown(timeout_sec=1.0)
        if owns:
            rclpy.try_shutdown(context=context)
        raise
    graph = Graph(built, ex, context, owns_context=owns)
    graph.share_clock(*built.values())
    return graph

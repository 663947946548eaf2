"""`regrasp bringup`: start the whole graph, in one process (one executor) or one process per node.

    regrasp bringup --config config/sim_paper.yaml                 # one process per node
    regrasp bringup --config config/sim_paper.yaml --in-process --executor events
    regrasp bringup --nodes arm_motion gripper_driver -p arm_motion.command_timeout=0.1
    regrasp bringup --real-time                                    # free-running on the wall clock
    regrasp bringup --real-time --layout per-node --control-rate 125

Runs until Ctrl-C (or SIGTERM, or --duration seconds), then stops every node; in the multi-process
mode a node that exits stops the others too, and the exit status is 1 if any node failed.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys

from regrasp_common.config import ConfigError

DEFAULT_CONFIG = "config/sim_paper.yaml"
# Bounds of the durations (issue #28): --duration up to a week, a node's --grace up to 10 min.
MAX_DURATION_S = 7 * 86400.0
MAX_GRACE_S = 600.0


def add_arguments(parser) -> None:
    from regrasp_bringup.graph import EXECUTORS, NODE_NAMES
    from regrasp_bringup.launcher import LAYOUTS
    from regrasp_bringup.rates import REAL_TIME_CONTROL_RATE_HZ

    parser.add_argument(
        "--config",
        default=DEFAULT_CONFIG,
        help="params file every node reads (default: %(default)s)",
    )
    parser.add_argument(
        "--arm", default=None, help="planar3 or iiwa (default: the config's sim.arm)"
    )
    parser.add_argument(
        "--in-process", action="store_true", help="all nodes in this process, one executor"
    )
    parser.add_argument(
        "--layout",
        choices=LAYOUTS,
        default=None,
        help="which process each node runs in: per-node, or composed (the loop's nodes in one "
        "process, the tracker in its own); default: composed in real time, per-node otherwise",
    )
    parser.add_argument(
        "--control-rate",
        type=float,
        default=None,
        metavar="HZ",
        help=f"the control loop's rate (default: {REAL_TIME_CONTROL_RATE_HZ:g} Hz in real time, "
        "the config's loop.control_rate otherwise); at least the camera's rate",
    )
    parser.add_argument(
        "--hardware-gripper",
        choices=("none", "emulated"),
        default="none",
        help="emulated: the jaw commands go through the Dynamixel driver on an emulated MX-106 "
        "bus, with its bridge to the simulator (multi-process: in a process of their own; the "
        "simulator's jaw topic remapped to the bridge's)",
    )
    parser.add_argument("--remap", action="append", default=[], help=argparse.SUPPRESS)
    parser.add_argument(
        "--executor",
        choices=EXECUTORS,
        default=None,
        help="executor of every node (default: single in-process, events one process per node)",
    )
    parser.add_argument(
        "--real-time",
        action="store_true",
        help="simulator free-running at real-time factor 1 on the system clock, every node on it",
    )
    parser.add_argument(
        "--nodes",
        nargs="*",
        metavar="NODE",
        default=None,
        help=f"a subset of: {' '.join(NODE_NAMES)}",
    )
    parser.add_argument(
        "-p",
        "--param",
        action="append",
        default=[],
        metavar="NODE.NAME=VALUE",
        help="a parameter on top of the config ('*.NAME' for every node); repeatable",
    )
    parser.add_argument(
        "--rt-priority",
        type=int,
        default=0,
        help="SCHED_FIFO priority of the loop's processes (0: none), as on a robot; the tracker "
        "and the camera's render one below it (launcher.process_priority, docs/real_time.md)",
    )
    parser.add_argument(
        "--nice", type=int, default=0, help="nice value of every node's process (-20..19)"
    )
    parser.add_argument(
        "--duration", type=float, default=0.0, help="stop after this many seconds (0: on Ctrl-C)"
    )
    parser.add_argument(
        "--grace", type=float, default=5.0, help="seconds a node gets to stop before it is killed"
    )
    parser.add_argument("--log-dir", default=None, help="multi-process: one log file per node here")
    parser.add_argument(
        "--namespace",
        default="",
        help="put every node and topic (all but /clock) under this namespace, e.g. robot1",
    )


def parse_overrides(items: list[str]) -> dict[str, dict]:
    out: dict[str, dict] = {}
    for item in items:
        key, sep, value = item.partition("=")
        node, dot, name = key.partition(".")
        if not sep or not dot or not node or not name:
            raise ConfigError(f"--param {item!r} must look like NODE.NAME=VALUE")
        from regrasp_common.config import load_yaml_text
        from regrasp_common.spec import show

        out.setdefault(node, {})[name] = load_yaml_text(value, f"--param {show(item)}: the value")
    return out


def run(args) -> int:
    if not 0 <= args.duration <= MAX_DURATION_S:
        raise ConfigError(f"--duration = {args.duration} must be in [0, {MAX_DURATION_S:g}] s")
    if not 0 < args.grace <= MAX_GRACE_S:
        raise ConfigError(f"--grace = {args.grace} must be in (0, {MAX_GRACE_S:g}] s")
    # The config is checked once here, before any node starts (issue #28: with a misspelled key
    # every node of the multi-process graph started and several refused on their own).
    from regrasp_common.config import load_config

    load_config(args.config, sections=())
    from regrasp_common.domains import hold_run_domain

    # one regrasp run per ROS domain on this host (issue #28): a held one is exit 2 naming its
    # holder; without ROS_DOMAIN_ID a free one is taken. The nodes inherit it.
    domain_lock = hold_run_domain("regrasp bringup")  # noqa: F841
    from regrasp_bringup.rates import add_rate_overrides, run_rate

    overrides = parse_overrides(args.param)
    if args.in_process and args.layout is not None:
        raise ConfigError("--in-process and --layout exclude each other")
    # a rate set on every node (-p '*.loop.control_rate=...', as a launcher's composed process
    # gets it) counts as asked for
    asked = args.control_rate
    if asked is None:
        asked = overrides.get("*", {}).get("loop.control_rate")
    rate = run_rate(args.config, asked, args.real_time)
    add_rate_overrides(overrides, rate)
    if args.in_process:
        return _run_in_process(args, overrides)
    from regrasp_bringup.launcher import Launcher

    layout = args.layout or default_layout(args.real_time)
    launcher = Launcher(
        args.config,
        arm=args.arm,
        nodes=args.nodes,
        overrides=overrides,
        grace=args.grace,
        log_dir=args.log_dir,
        namespace=args.namespace,
        real_time=args.real_time,
        executor=args.executor,
        rt_priority=args.rt_priority,
        nice=args.nice,
        layout=layout,
        hardware_gripper=args.hardware_gripper,
    )
    launcher.start()
    print(
        "regrasp bringup: started "
        f"{', '.join(f'{p.name} (pid {p.pid})' for p in launcher.processes)}",
        file=sys.stderr,
    )
    codes = launcher.wait(timeout=args.duration or None)
    interrupted = {0, -signal.SIGINT, -signal.SIGTERM, 130, 143}
    failed = {n: c for n, c in codes.items() if c not in interrupted}
    if failed and launcher.signalled is not None:
        # the same Ctrl-C reached the nodes' process groups: one still starting (importing
        # rclpy's C extension) exits 1 on it, which is the interruption, not a failure
        print(f"regrasp bringup: interrupted; nodes' exit codes: {failed}", file=sys.stderr)
        return 128 + int(launcher.signalled)
    if failed:
        print(f"regrasp bringup: nodes failed: {failed}", file=sys.stderr)
        return 1
    return 0


def default_layout(real_time: bool) -> str:
    """Composed in real time (the measured budget: docs/real_time.md), per-node otherwise."""
    from regrasp_bringup.launcher import DEFAULT_REAL_TIME_LAYOUT

    return DEFAULT_REAL_TIME_LAYOUT if real_time else "per-node"


def parse_remaps(items: list[str]) -> dict[str, list[str]]:
    """--remap NODE=FROM:=TO (the launcher's, for a node of a composed process)."""
    out: dict[str, list[str]] = {}
    for item in items:
        node, sep, rule = item.partition("=")
        if not sep or ":=" not in rule:
            raise ConfigError(f"--remap {item!r} must look like NODE=FROM:=TO")
        out.setdefault(node, []).append(rule)
    return out


def _run_in_process(args, overrides) -> int:
    from regrasp_bringup.graph import build_graph
    from regrasp_common.node_main import (
        nice_from_env,
        rt_priority_from_env,
        set_nice,
        set_rt_priority,
    )

    # as run_node: a launcher's composed process gets its priority through the environment
    why = set_nice(args.nice or nice_from_env()) or set_rt_priority(
        args.rt_priority or rt_priority_from_env()
    )
    if why:
        print(f"regrasp bringup: warning: {why}", file=sys.stderr)
    remaps = parse_remaps(args.remap)
    emulated = args.hardware_gripper == "emulated"
    if emulated:
        from regrasp_hardware.emulated_gripper import SIM_REMAP_RULE

        sim = remaps.setdefault("sim", [])
        if SIM_REMAP_RULE not in sim:
            sim.append(SIM_REMAP_RULE)
    graph = build_graph(
        args.config,
        arm=args.arm,
        overrides=overrides,
        executor=args.executor or ("events" if args.real_time else "single"),
        nodes=args.nodes,
        namespace=args.namespace,
        real_time=args.real_time,
        remaps=remaps,
    )
    rig = None
    if emulated:  # the driver and the bridge beside this process's nodes, in its executor
        from regrasp_bringup.session import emulated_gripper_rig

        try:
            rig = emulated_gripper_rig(args.config, graph.context, args.namespace, args.real_time)
        except BaseException:
            graph.shutdown()
            raise
        for node in rig.nodes:
            graph.executor.add_node(node)
        graph.share_clock(*rig.nodes)
    stop = {"signal": None}

    def handler(signum, _frame):
        stop["signal"] = signum

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        graph.serve(lambda: stop["signal"] is not None, args.duration or math.inf)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if rig is not None:
            for node in rig.nodes:
                graph.executor.remove_node(node)
            rig.close()
        graph.shutdown()
    return 0

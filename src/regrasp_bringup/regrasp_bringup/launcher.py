"""Multi-process bringup: the graph's nodes in processes over DDS on this host, as `ros2 launch`
would; which process each node runs in is the layout (LAYOUTS).

    with Launcher("config/sim_paper.yaml", arm="planar3") as launcher:
        launcher.start()
        launcher.wait()          # until Ctrl-C / SIGTERM, or a node exits

A node alone in its process runs as `python -m regrasp_bringup.cli run <package> <executable>
--ros-args --params-file <config> -p use_sim_time:=true -p ...` (the same resolution as `regrasp
run`); several nodes composed in one process run as `python -m regrasp_bringup.cli bringup
--in-process --nodes ...` (one executor, still separate nodes over topics). Every process gets the
environment of regrasp_common.ros_env.child_environment() (DDS on loopback).

Layouts:
- `per-node`: every node in a process of its own.
- `composed`: the loop's nodes (LOOP_NODES: the simulator or the hardware drivers, the arm
  controller, the gripper driver, robot_state and the supervisor, and the recorder when one is
  launched) share one process and one executor; the tracker has its own (the camera's work must
  not delay a control period). Real time's default: docs/real_time.md says why.

No orphan is ever left:
- every child is the leader of its own process group (a terminal's Ctrl-C reaches only the launcher,
  which forwards it), and is killed with its group;
- stop() sends SIGINT to each group (run_node ends the spin between callbacks on it), waits
  `grace` seconds, then SIGTERM, then SIGKILL, and reaps every child;
- stop() also runs at interpreter exit (atexit) and on SIGTERM/SIGINT while wait() runs;
- on Linux each child asks the kernel for SIGTERM when the launcher dies (PR_SET_PDEATHSIG), so even
  a SIGKILLed launcher leaves nothing behind.
Every child carries REGRASP_LAUNCH_ID in its environment; `processes_of(launch_id)` finds any
process that has it by scanning /proc (used by the tests to prove none survived).
"""

from __future__ import annotations

import atexit
import ctypes
import os
import signal
import subprocess
import sys
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

from regrasp_bringup.graph import (
    ALL_NODES,
    NODE_NAMES,
    arm_of,
    check_config,
    check_overrides,
    namespace_arguments,
    node_parameters,
    spec_of,
)
from regrasp_common.node_main import EXECUTOR_VAR, NICE_VAR, RT_PRIORITY_VAR, priority_below
from regrasp_common.ros_env import child_environment

LAUNCH_ID_VAR = "REGRASP_LAUNCH_ID"
LAYOUTS = ("per-node", "composed")
# The nodes that one control period passes through: composed, they share a process. A recorder
# launched with them joins them (a topic recorded from another process costs its publisher a
# cross-process delivery per message: docs/real_time.md), as rosbag2's composable recorder does.
LOOP_NODES = ("sim", "arm_motion", "gripper_driver", "robot_state", "supervisor", "recorder")
LOOP_PROCESS = "loop"  # the name of the composed loop's process (and of its log file)
# --hardware-gripper: the gripper's driver and what stands in for its servos, in a process of
# their own (HARDWARE_PROCESS) in every layout
HARDWARE_GRIPPERS = ("none", "emulated")
HARDWARE_PROCESS = "gripper_hardware"
# Real time's layout (`regrasp demo/bringup --real-time`): docs/real_time.md gives the budget.
DEFAULT_REAL_TIME_LAYOUT = "composed"
DEFAULT_GRACE = 5.0  # s between SIGINT and SIGTERM, and again before SIGKILL
_PR_SET_PDEATHSIG = 1


_STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def _die_with_parent() -> None:  # runs in the child between fork and exec
    os.setpgid(0, 0)
    # Ctrl-C in the first moments (issue #28): the child starts with SIGINT ignored, so a stop
    # during its imports cannot end in a KeyboardInterrupt traceback; `regrasp` (cli.main) takes
    # SIGINT back as its first act, and a child still starting is ended by stop()'s SIGTERM.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # blocked by the parent around the fork (Launcher.start): a SIGINT that came meanwhile is
    # now ignored, a SIGTERM ends the child before it runs anything
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass


def ros_value(value: Any) -> str:
    """A parameter value as `-p name:=value` text (YAML, as ros2 parses it)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(ros_value(v) for v in value) + "]"
    if isinstance(value, str):
        return value if value and all(c.isalnum() or c in "._/-" for c in value) else repr(value)
    return repr(value)


def node_command(
    name: str,
    config: Path,
    params: Mapping[str, Any],
    python: str = sys.executable,
    namespace: str = "",
    remaps: Sequence[str] = (),
) -> list[str]:
    spec = spec_of(name)
    cmd = [
        python,
        "-m",
        "regrasp_bringup.cli",
        "run",
        spec.package,
        spec.executable,
        "--ros-args",
        "--params-file",
        str(config),
        *namespace_arguments(namespace),
    ]
    for key, value in params.items():
        cmd += ["-p", f"{key}:={ros_value(value)}"]
    for rule in remaps:
        cmd += ["-r", rule]
    return cmd


def is_loop_process(name: str) -> bool:
    """A process that one control period passes through: the composed loop's, the gripper's
    hardware, or a loop node's own (per-node)."""
    return name in (LOOP_PROCESS, HARDWARE_PROCESS) or name in LOOP_NODES


def process_priority(name: str, rt_priority: int) -> int:
    """SCHED_FIFO priority of a process (0: the host's normal scheduling): `rt_priority` for the
    loop's processes; one below it for the tracker, the camera pipeline that feeds the loop (an
    object state late by a host's hiccup ends a regrasp in the safe hold), so that the loop still
    preempts it; none for the rest (a camera source of its own; the simulator's render worker
    sets its own, render_worker.worker_scheduling)."""
    if rt_priority <= 0:
        return 0
    if is_loop_process(name):
        return rt_priority
    return priority_below(rt_priority) if name == "tracker" else 0


def process_groups(layout: str, names: Sequence[str]) -> list[tuple[str, list[str]]]:
    """[(process name, [node names])] of a layout, in start order (the loop's process where its
    first node would start)."""
    from regrasp_common.config import ConfigError

    if layout not in LAYOUTS:
        raise ConfigError(f"--layout = {layout!r} is not one of {', '.join(LAYOUTS)}")
    if layout == "per-node":
        return [(n, [n]) for n in names]
    loop = [n for n in names if n in LOOP_NODES]
    groups: list[tuple[str, list[str]]] = []
    for n in names:
        if n not in LOOP_NODES:
            groups.append((n, [n]))
        elif n == loop[0]:
            groups.append((LOOP_PROCESS, loop) if len(loop) > 1 else (n, [n]))
    return groups


def group_command(
    nodes: Sequence[str],
    config: Path,
    arm: str,
    overrides: Mapping[str, Mapping[str, Any]],
    real_time: bool,
    executor: str,
    python: str = sys.executable,
    namespace: str = "",
    remaps: Mapping[str, Sequence[str]] | None = None,
) -> list[str]:
    """The command of one process holding several nodes in one executor (regrasp bringup
    --in-process): the same parameters as each would get alone (graph.node_parameters)."""
    cmd = [python, "-m", "regrasp_bringup.cli", "bringup", "--in-process", "--config", str(config)]
    cmd += ["--arm", arm, "--executor", executor, "--nodes", *nodes]
    if namespace:
        cmd += ["--namespace", namespace]
    if real_time:
        cmd.append("--real-time")
    for key, value in (overrides or {}).get(ALL_NODES, {}).items():
        cmd += ["-p", f"{ALL_NODES}.{key}={ros_value(value)}"]
    for node in nodes:
        for key, value in (overrides or {}).get(node, {}).items():
            cmd += ["-p", f"{node}.{key}={ros_value(value)}"]
        for rule in (remaps or {}).get(node, ()):
            cmd += ["--remap", f"{node}={rule}"]
    return cmd


def processes_of(launch_id: str) -> list[int]:
    """Pids of live processes whose environment carries this launch id (Linux /proc scan)."""
    marker = f"{LAUNCH_ID_VAR}={launch_id}".encode()
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/environ", "rb") as f:
                env = f.read()
            with open(f"/proc/{entry}/stat", "rb") as f:
                state = f.read().rsplit(b")", 1)[1].split()[0]
        except OSError:
            continue
        if marker in env.split(b"\0") and state != b"Z":
            found.append(int(entry))
    return found


@dataclass
class NodeProcess:
    name: str
    argv: list[str]
    popen: subprocess.Popen

    @property
    def pid(self) -> int:
        return self.popen.pid

    @property
    def returncode(self) -> int | None:
        return self.popen.poll()


class Launcher:
    def __init__(
        self,
        config_path: str | Path,
        arm: str | None = None,
        nodes: Sequence[str] | None = None,
        overrides: Mapping[str, Mapping[str, Any]] | None = None,
        grace: float = DEFAULT_GRACE,
        log_dir: str | Path | None = None,
        python: str = sys.executable,
        domain_id: int | None = None,
        namespace: str = "",
        real_time: bool = False,
        executor: str | None = None,
        remaps: Mapping[str, Sequence[str]] | None = None,
        rt_priority: int = 0,
        nice: int = 0,
        layout: str = "per-node",
        hardware_gripper: str = "none",
    ):
        """real_time: the nodes on the system clock, the simulator free-running on it
        (graph.real_time_parameters). executor: REGRASP_EXECUTOR of every node (single | events;
        default: events, the cheaper one). remaps: {node: ["from:=to", ...]}. rt_priority:
        nice: the nice value of every node's process (REGRASP_NICE). rt_priority:
        SCHED_FIFO priority of the loop's processes (is_loop_process; 0: none;
        REGRASP_RT_PRIORITY); the others run at the normal priority. layout: which
        process each node runs in (LAYOUTS). hardware_gripper: emulated adds the Dynamixel driver
        on an emulated bus and its bridge to the simulator, in a process of their own
        (HARDWARE_PROCESS), the simulator's jaw topic remapped."""
        self.config = check_config(config_path)
        namespace_arguments(namespace)  # a bad namespace is refused before anything starts
        self.namespace = namespace
        self.arm = arm_of(self.config, arm)
        check_overrides(overrides)
        self.names = [spec_of(n).name for n in (nodes if nodes is not None else NODE_NAMES)]
        self.layout = layout
        self.groups = process_groups(layout, self.names)
        self.overrides = overrides or {}
        self.grace = float(grace)
        self.log_dir = Path(log_dir) if log_dir else None
        self.python = python
        self.domain_id = domain_id
        self.real_time = bool(real_time)
        from regrasp_common.config import ConfigError
        from regrasp_common.node_main import EXECUTORS

        self.executor = executor or "events"
        if self.executor not in EXECUTORS:
            raise ConfigError(f"executor = {executor!r} is not one of {', '.join(EXECUTORS)}")
        self.remaps = {k: list(v) for k, v in (remaps or {}).items()}
        if hardware_gripper not in HARDWARE_GRIPPERS:
            raise ConfigError(
                f"hardware gripper {hardware_gripper!r} is not one of "
                f"{', '.join(HARDWARE_GRIPPERS)}"
            )
        self.hardware_gripper = hardware_gripper
        if hardware_gripper == "emulated":
            from regrasp_hardware.emulated_gripper import SIM_REMAP_RULE

            sim = self.remaps.setdefault("sim", [])
            if SIM_REMAP_RULE not in sim:
                sim.append(SIM_REMAP_RULE)
        if not 0 <= int(rt_priority) <= 99:
            raise ConfigError(f"rt_priority = {rt_priority!r} is not a priority 0..99")
        self.rt_priority = int(rt_priority)
        # the signal (SIGINT, SIGTERM) that ended wait(), or None
        self.signalled: int | None = None
        if not -20 <= int(nice) <= 19:
            raise ConfigError(f"nice = {nice!r} is not a nice value -20..19")
        self.nice = int(nice)
        self.launch_id = uuid.uuid4().hex
        self.processes: list[NodeProcess] = []
        self._logs: list[Any] = []
        self._stopping = False
        atexit.register(self.stop)

    def commands(self) -> dict[str, list[str]]:
        """{process name: argv}: a node alone by `regrasp run`, a group by `bringup
        --in-process`."""
        out = {}
        for process, nodes in self.groups:
            if len(nodes) == 1:
                n = nodes[0]
                out[process] = node_command(
                    n,
                    self.config,
                    node_parameters(n, self.arm, self.overrides, self.real_time),
                    self.python,
                    namespace=self.namespace,
                    remaps=self.remaps.get(n, ()),
                )
            else:
                out[process] = group_command(
                    nodes,
                    self.config,
                    self.arm,
                    self.overrides,
                    self.real_time,
                    self.executor,
                    self.python,
                    namespace=self.namespace,
                    remaps=self.remaps,
                )
        if self.hardware_gripper != "none":
            # A process of its own in every layout: a bus cycle waits for the servos' answers,
            # which would stall every node of a shared executor for each cycle.
            out[HARDWARE_PROCESS] = group_command(
                [],
                self.config,
                self.arm,
                self.overrides,
                self.real_time,
                self.executor,
                self.python,
                namespace=self.namespace,
            ) + ["--hardware-gripper", self.hardware_gripper]
        return out

    def start(self) -> list[NodeProcess]:
        env = child_environment(self.domain_id)
        env[LAUNCH_ID_VAR] = self.launch_id
        env[EXECUTOR_VAR] = self.executor
        env[NICE_VAR] = str(self.nice)
        env.setdefault("PYTHONUNBUFFERED", "1")
        if self.log_dir:
            self.log_dir.mkdir(parents=True, exist_ok=True)
        for name, argv in self.commands().items():
            out = None
            if self.log_dir:
                out = open(self.log_dir / f"{name}.log", "wb")
                self._logs.append(out)
            prio = process_priority(name, self.rt_priority)
            # A Ctrl-C between fork and exec reached the child while it was still a copy of
            # this interpreter, which printed a KeyboardInterrupt traceback from threading's
            # after-fork hook (issue #28): the signals wait, blocked, until the child is its own
            # process group with SIGINT ignored (_die_with_parent), and here until it started.
            blocked = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
            try:
                popen = subprocess.Popen(
                    argv,
                    env={**env, RT_PRIORITY_VAR: str(prio)},
                    stdin=subprocess.DEVNULL,
                    stdout=out,
                    stderr=subprocess.STDOUT if out else None,
                    preexec_fn=_die_with_parent,
                    close_fds=True,
                )
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
            self.processes.append(NodeProcess(name, argv, popen))
        return self.processes

    def exited(self) -> dict[str, int]:
        """Nodes that have exited, with their exit codes."""
        return {p.name: p.returncode for p in self.processes if p.returncode is not None}

    def wait(self, timeout: float | None = None, stop_on_exit: bool = True) -> dict[str, int]:
        """Until SIGINT/SIGTERM, a node exits (then all are stopped), or `timeout`; returns exit
        codes."""
        stop = {"signal": None}

        def handler(signum, _frame):
            stop["signal"] = signum

        old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            end = None if timeout is None else time.monotonic() + timeout
            while stop["signal"] is None and (end is None or time.monotonic() < end):
                if stop_on_exit and self.exited():
                    break
                time.sleep(0.05)
        finally:
            for s, h in old.items():
                signal.signal(s, h)
            self.signalled = stop["signal"]
        return self.stop()

    def _signal_all(self, sig) -> None:
        for p in self.processes:
            if p.returncode is None:
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    pass

    def _wait_all(self, seconds: float) -> bool:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if all(p.returncode is not None for p in self.processes):
                return True
            time.sleep(0.02)
        return all(p.returncode is not None for p in self.processes)

    def stop(self) -> dict[str, int]:
        """SIGINT, then SIGTERM, then SIGKILL to every node's process group; reaps all.
        Idempotent."""
        if not self._stopping:
            self._stopping = True
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._signal_all(sig)
                if self._wait_all(self.grace):
                    break
            self._signal_all(signal.SIGKILL)
            for p in self.processes:
                p.popen.wait()
                try:  # anything the node started in its group goes with it
                    os.killpg(p.pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
            for f in self._logs:
                f.close()
            atexit.unregister(self.stop)
        return {p.name: p.returncode for p in self.processes}

    def __enter__(self) -> "Launcher":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

"""`regrasp run` and the multi-process launcher, with real node processes over DDS on loopback.
No child may survive: every check ends by scanning /proc for the launch's marker."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from regrasp_bringup.commands import run as run_cmd
from regrasp_bringup.launcher import LAUNCH_ID_VAR, Launcher, node_command, processes_of
from regrasp_common import node_main, qos, topics
from regrasp_common.ros_env import child_environment
from regrasp_interfaces.msg import NormalForceCommand

pytestmark = pytest.mark.ros
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIM_CONFIG = os.path.join(REPO, "config", "sim_paper.yaml")
OURS = ["arm_motion", "gripper_driver"]


def spin_until(ctx_node, predicate, timeout):
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=ctx_node.context)
    ex.add_node(ctx_node)
    try:
        return node_main.spin_until(ex, predicate, timeout, step_s=0.05)
    finally:
        ex.remove_node(ctx_node)
        ex.shutdown()


def gone(pids, timeout=10.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        alive = []
        for pid in pids:
            try:
                os.kill(pid, 0)
                alive.append(pid)
            except ProcessLookupError:
                pass
        if not alive:
            return True
        time.sleep(0.05)
    return False


def test_run_resolves_like_ros2_run():
    from regrasp_control.gripper_driver_node import main

    assert run_cmd.resolve("regrasp_control", "gripper_driver_node") is main
    with pytest.raises(LookupError, match="package 'nope'"):
        run_cmd.resolve("nope", "x")
    with pytest.raises(LookupError, match="no executable 'x'"):
        run_cmd.resolve("regrasp_control", "x")
    assert run_cmd.main(["regrasp_control", "x"]) == 2
    assert run_cmd.main(["--ros-args"]) == 2


def test_run_passes_ros_args_remap_and_params(ros_context):
    """`regrasp run` with a remapping and a -p: the node listens where it was told to."""
    env = child_environment()
    argv = [
        sys.executable,
        "-m",
        "regrasp_bringup.cli",
        "run",
        "regrasp_control",
        "gripper_driver_node",
        "--ros-args",
        "-r",
        f"{topics.NORMAL_FORCE_CMD}:=/loop_test/force",
        "-p",
        "jaws.torque_limit:=0.1",
        "-p",
        "jaws.lever_arm:=0.05",
    ]
    proc = subprocess.Popen(
        argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True
    )
    node = Node("remap_probe", context=ros_context)
    try:
        pub = node.create_publisher(NormalForceCommand, "/loop_test/force", qos.CONTROL)
        got = []
        node.create_subscription(
            Float64MultiArray, topics.GRIPPER_COMMANDS, got.append, qos.CONTROL
        )
        assert spin_until(node, lambda: pub.get_subscription_count() > 0, 30.0), (
            "remapped topic not served"
        )
        # 4.5 N per pad asked (0.225 N m at 5 cm); the 0.1 N m limit is 2 N per pad
        pub.publish(NormalForceCommand(normal_force=9.0))
        assert spin_until(node, lambda: bool(got), 10.0)
        assert list(got[-1].data) == pytest.approx([2.0, 2.0])  # the jaws' efforts, N
    finally:
        node.destroy_node()
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=15)
    assert proc.returncode == 0, out.decode(errors="replace")[-2000:]


def test_run_refuses_a_bad_parameter_with_exit_2():
    argv = [
        sys.executable,
        "-m",
        "regrasp_bringup.cli",
        "run",
        "regrasp_control",
        "arm_motion_node",
        "--ros-args",
        "-p",
        "arm:=scara",
    ]
    proc = subprocess.run(argv, env=child_environment(), capture_output=True, timeout=60)
    assert proc.returncode == 2
    assert b"scara" in proc.stderr


def test_node_command_is_the_regrasp_run_line():
    from pathlib import Path

    argv = node_command("arm_motion", Path(SIM_CONFIG), {"use_sim_time": True, "arm": "iiwa"})
    assert argv[1:7] == [
        "-m",
        "regrasp_bringup.cli",
        "run",
        "regrasp_control",
        "arm_motion_node",
        "--ros-args",
    ]
    assert argv[7:] == ["--params-file", SIM_CONFIG, "-p", "use_sim_time:=true", "-p", "arm:=iiwa"]


@pytest.mark.slow
def test_launcher_starts_nodes_and_stops_them_with_no_orphan(ros_context, tmp_path):
    launcher = Launcher(SIM_CONFIG, arm="planar3", nodes=OURS, grace=5.0, log_dir=tmp_path)
    probe = Node("launch_probe", context=ros_context)
    try:
        procs = launcher.start()
        assert len(procs) == 2 and len(set(p.pid for p in procs)) == 2
        for p in procs:  # each its own process group leader
            assert os.getpgid(p.pid) == p.pid
        assert spin_until(probe, lambda: set(OURS) <= set(probe.get_node_names()), 30.0), (
            f"nodes not seen: {probe.get_node_names()}"
        )
        assert sorted(processes_of(launcher.launch_id)) == sorted(p.pid for p in procs)
    finally:
        probe.destroy_node()
        codes = launcher.stop()
    assert codes == {"arm_motion": 0, "gripper_driver": 0}, {
        n: (tmp_path / f"{n}.log").read_text()[-1500:] for n in OURS
    }
    assert processes_of(launcher.launch_id) == []


@pytest.mark.slow
def test_a_killed_launcher_takes_its_nodes_with_it(tmp_path):
    script = textwrap.dedent(f"""
        import sys, time
        from regrasp_bringup.launcher import Launcher
        l = Launcher({SIM_CONFIG!r}, nodes=["gripper_driver"], grace=1.0)
        l.start()
        print(l.launch_id, flush=True)
        time.sleep(120)
    """)
    proc = subprocess.Popen(
        [sys.executable, "-c", script],
        env=child_environment(),
        stdout=subprocess.PIPE,
        start_new_session=True,
    )
    launch_id = proc.stdout.readline().decode().strip()
    try:
        assert launch_id
        end = time.monotonic() + 20
        while not processes_of(launch_id) and time.monotonic() < end:
            time.sleep(0.05)
        children = processes_of(launch_id)
        assert children, "the node never started"
        time.sleep(1.0)  # let the node get going
        proc.kill()  # SIGKILL: no atexit, no handler runs in the launcher
        proc.wait(timeout=10)
        assert gone(children), f"orphans left: {processes_of(launch_id)}"
    finally:
        for pid in processes_of(launch_id):
            os.kill(pid, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()


@pytest.mark.slow
def test_bringup_command_stops_all_on_sigint(tmp_path):
    argv = [
        sys.executable,
        "-m",
        "regrasp_bringup.cli",
        "bringup",
        "--config",
        SIM_CONFIG,
        "--nodes",
        *OURS,
        "--grace",
        "5",
        "--log-dir",
        str(tmp_path),
    ]
    proc = subprocess.Popen(
        argv, env=child_environment(), stderr=subprocess.PIPE, start_new_session=True
    )
    line = proc.stderr.readline().decode()
    assert "started" in line, line
    pids = [int(tok.rstrip("),")) for tok in line.split() if tok.rstrip("),").isdigit()]
    assert len(pids) == 2
    time.sleep(3.0)  # the nodes are up (or still starting: both must end either way)
    proc.send_signal(signal.SIGINT)
    rc = proc.wait(timeout=30)
    assert rc == 0, proc.stderr.read().decode()[-2000:]
    assert gone(pids, timeout=1.0)
    assert LAUNCH_ID_VAR not in os.environ


def test_layouts_put_the_loops_nodes_in_one_process_and_the_tracker_in_its_own():
    from regrasp_bringup.graph import NODE_NAMES
    from regrasp_bringup.launcher import LOOP_PROCESS, process_groups

    per_node = process_groups("per-node", NODE_NAMES)
    assert per_node == [(n, [n]) for n in NODE_NAMES]
    composed = dict(process_groups("composed", NODE_NAMES))
    assert composed == {
        LOOP_PROCESS: ["sim", "arm_motion", "gripper_driver", "robot_state", "supervisor"],
        "tracker": ["tracker"],
    }
    # a subset with one loop node is that node alone
    assert process_groups("composed", ["tracker", "supervisor"]) == [
        ("tracker", ["tracker"]),
        ("supervisor", ["supervisor"]),
    ]
    from regrasp_common.config import ConfigError

    with pytest.raises(ConfigError, match="--layout = 'star'"):
        process_groups("star", NODE_NAMES)


def test_a_composed_process_gets_each_nodes_parameters_and_remaps():
    launcher = Launcher(
        SIM_CONFIG,
        arm="iiwa",
        nodes=OURS,
        overrides={"*": {"loop.control_rate": 250.0}, "arm_motion": {"command_timeout": 0.1}},
        remaps={"gripper_driver": ["a:=b"]},
        layout="composed",
        real_time=True,
    )
    cmds = launcher.commands()
    assert list(cmds) == ["loop"]
    cmd = cmds["loop"]
    assert cmd[2:6] == ["regrasp_bringup.cli", "bringup", "--in-process", "--config"]
    assert cmd[cmd.index("--nodes") + 1 :][:2] == OURS and "--real-time" in cmd
    assert ["--arm", "iiwa"] == cmd[cmd.index("--arm") : cmd.index("--arm") + 2]
    assert "*.loop.control_rate=250.0" in cmd and "arm_motion.command_timeout=0.1" in cmd
    assert "gripper_driver=a:=b" in cmd


@pytest.mark.parametrize("layout", ["composed", "per-node"])
def test_the_hardware_gripper_has_a_process_of_its_own_in_every_layout(layout):
    """A bus cycle waits for the servos' answers: in a shared executor it would stall every
    node for each cycle."""
    from regrasp_bringup.launcher import HARDWARE_PROCESS
    from regrasp_hardware.emulated_gripper import SIM_REMAP_RULE

    launcher = Launcher(
        SIM_CONFIG, nodes=["sim", *OURS], layout=layout, real_time=True, hardware_gripper="emulated"
    )
    cmds = launcher.commands()
    hw = cmds[HARDWARE_PROCESS]
    assert hw[-2:] == ["--hardware-gripper", "emulated"] and "--in-process" in hw
    assert hw[hw.index("--nodes") + 1].startswith("--")  # no node of the graph in it
    sim = cmds["loop" if layout == "composed" else "sim"]
    assert any(SIM_REMAP_RULE in arg for arg in sim), sim  # the sim's jaws hear the bridge
    assert not any(
        "--hardware-gripper" in a for n, c in cmds.items() if n != HARDWARE_PROCESS for a in c
    )
    from regrasp_common.config import ConfigError

    with pytest.raises(ConfigError, match="hardware gripper 'real'"):
        Launcher(SIM_CONFIG, nodes=OURS, hardware_gripper="real")


@pytest.mark.slow
def test_a_composed_launch_runs_its_nodes_in_one_process(ros_context, tmp_path):
    launcher = Launcher(
        SIM_CONFIG, arm="planar3", nodes=OURS, grace=5.0, log_dir=tmp_path, layout="composed"
    )
    probe = Node("launch_probe", context=ros_context)
    pub = probe.create_publisher(NormalForceCommand, topics.NORMAL_FORCE_CMD, qos.CONTROL)
    got = []
    probe.create_subscription(Float64MultiArray, topics.GRIPPER_COMMANDS, got.append, qos.CONTROL)
    try:
        procs = launcher.start()
        assert [p.name for p in procs] == ["loop"]
        assert spin_until(probe, lambda: set(OURS) <= set(probe.get_node_names()), 30.0), (
            f"nodes not seen: {probe.get_node_names()}"
        )
        assert processes_of(launcher.launch_id) == [procs[0].pid]
        # a node's name shows as soon as it is made, before the process serves (its stop handler
        # comes then; a SIGINT during bring-up is an interrupted start, exit 130): wait for the
        # gripper driver to answer
        assert spin_until(probe, lambda: pub.get_subscription_count() > 0, 30.0)
        pub.publish(NormalForceCommand(normal_force=9.0))
        assert spin_until(probe, lambda: bool(got), 10.0), "the composed process does not serve"
    finally:
        probe.destroy_node()
        codes = launcher.stop()
    assert codes == {"loop": 0}, (tmp_path / "loop.log").read_text()[-1500:]
    assert processes_of(launcher.launch_id) == []


def test_the_loops_processes_take_the_real_time_priority_and_the_tracker_one_below():
    from regrasp_bringup.launcher import (
        HARDWARE_PROCESS,
        LOOP_NODES,
        LOOP_PROCESS,
        is_loop_process,
        process_priority,
    )

    assert is_loop_process(LOOP_PROCESS) and is_loop_process(HARDWARE_PROCESS)
    assert all(is_loop_process(n) for n in LOOP_NODES)  # per-node, each its own
    assert not is_loop_process("tracker") and not is_loop_process("camera")
    assert process_priority(LOOP_PROCESS, 20) == process_priority(HARDWARE_PROCESS, 20) == 20
    assert process_priority("tracker", 20) == 19  # the camera pipeline: below the loop
    assert process_priority("tracker", 1) == 1
    assert process_priority("camera", 20) == 0  # a camera source of its own: a driver's
    assert all(process_priority(n, 0) == 0 for n in (LOOP_PROCESS, "tracker", "camera"))

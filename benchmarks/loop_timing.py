"""Real-time loop timing: CPU per control cycle of each node and the graph's latency chain, as
ratios against a plain rclpy publisher/subscriber pair measured in the same run.

    .venv/bin/python benchmarks/loop_timing.py [--config config/sim_paper.yaml] [--arm planar3]

1. Baseline: two processes, a publisher of a small message at the control rate and a subscriber,
   EventsExecutor each (as the graph's nodes in real time): CPU per message of each process, and
   the hop's latency on the wall clock (the publisher's system time carried in the message); and a
   third process with a bare timer at that rate (the CPU of one wake-up).
   From these, the loop's floor: the cores that the control loop's own messages need at the rate
   (LOOP_MESSAGES, each a publish in one process and a delivery in another, plus the arm driver's
   tick), before any physics, rendering, tracking or recording.
2. The graph in real time (`regrasp demo --real-time`'s way: one process per node on the system
   clock, the simulator free-running at real-time factor 1), one regrasp of the config's task with
   the recorder and the client in this process. CPU of each node's process over the regrasp (from
   /proc), per control cycle; the latency chain from the bag (reporting.timing_summary).

Prints a table and, as its last line, a JSON object. Timing on a shared machine is noisy: the
load average is printed beside the figures; compare ratios, not absolute numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TOPIC = "/loop_timing/baseline"
# The messages of one control period that no real-time graph of this design can do without:
# joint states -> arm controller, gripper state -> supervisor, acceleration -> arm controller,
# normal force -> gripper driver, joint commands -> arm driver, jaw torques -> gripper.
LOOP_MESSAGES = 6
CLK_TCK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int | str = "self") -> float:
    """utime + stime of a process (s), from /proc."""
    with open(f"/proc/{pid}/stat", "rb") as f:
        fields = f.read().rsplit(b")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


# --- the baseline pair -----------------------------------------------------------------------
def _role(role: str, rate: float, seconds: float) -> None:
    from regrasp_common.ros_env import ensure_ros_environment

    ensure_ros_environment()
    import rclpy
    from rclpy.clock import Clock, ClockType
    from rclpy.experimental import EventsExecutor
    from std_msgs.msg import Float64MultiArray

    from regrasp_common import qos

    rclpy.init()
    node = rclpy.create_node(f"loop_timing_{role}")
    ex = EventsExecutor()
    ex.add_node(node)
    lat: list[float] = []
    if role == "tick":
        node.create_timer(1.0 / rate, lambda: None, clock=Clock(clock_type=ClockType.STEADY_TIME))
    elif role == "pub":
        pub = node.create_publisher(Float64MultiArray, TOPIC, qos.CONTROL)
        node.create_timer(
            1.0 / rate,
            lambda: pub.publish(Float64MultiArray(data=[time.time(), 0.0, 0.0])),
            clock=Clock(clock_type=ClockType.STEADY_TIME),
        )
    else:
        node.create_subscription(
            Float64MultiArray, TOPIC, lambda m: lat.append(time.time() - m.data[0]), qos.CONTROL
        )
    print("ready", flush=True)
    end = time.monotonic() + seconds
    cpu0 = None
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
        if cpu0 is None and (role != "sub" or lat):
            cpu0, t0, n0 = cpu_seconds(), time.monotonic(), len(lat)
    cpu = cpu_seconds() - cpu0
    wall = time.monotonic() - t0
    msgs = (len(lat) - n0) if role == "sub" else wall * rate
    out = {"cpu_s": cpu, "wall_s": wall, "messages": msgs}
    if lat:
        import numpy as np

        a = np.asarray(lat[n0:])
        out.update(hop_p50_ms=1e3 * float(np.percentile(a, 50)))
        out.update(hop_p99_ms=1e3 * float(np.percentile(a, 99)))
    print(json.dumps(out), flush=True)
    ex.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()


def baseline(rate: float, seconds: float) -> dict:
    from regrasp_common.ros_env import child_environment

    env = child_environment()
    me = [sys.executable, __file__, "--role"]
    sub = subprocess.Popen(
        me + ["sub", "--rate", str(rate), "--seconds", str(seconds + 1.0)],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
    )
    sub.stdout.readline()
    pub = subprocess.Popen(
        me + ["pub", "--rate", str(rate), "--seconds", str(seconds)],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
    )
    pub_out = json.loads(pub.communicate(timeout=seconds + 60)[0].splitlines()[-1])
    sub_out = json.loads(sub.communicate(timeout=seconds + 60)[0].splitlines()[-1])
    tick = subprocess.run(
        me + ["tick", "--rate", str(rate), "--seconds", str(seconds)],
        env=env,
        capture_output=True,
        text=True,
        timeout=seconds + 60,
    )
    tick_out = json.loads(tick.stdout.splitlines()[-1])
    out = {
        "pub_cpu_per_msg_us": 1e6 * pub_out["cpu_s"] / max(pub_out["messages"], 1),
        "sub_cpu_per_msg_us": 1e6 * sub_out["cpu_s"] / max(sub_out["messages"], 1),
        "tick_cpu_us": 1e6 * tick_out["cpu_s"] / max(tick_out["messages"], 1),
        "hop_p50_ms": sub_out.get("hop_p50_ms"),
        "hop_p99_ms": sub_out.get("hop_p99_ms"),
        "messages": sub_out["messages"],
    }
    out["loop_floor_cores"] = loop_floor_cores(out, rate)
    return out


def loop_floor_cores(base: dict, rate: float) -> float:
    """Cores the loop's own messages need at `rate`: LOOP_MESSAGES publishes (the publisher's CPU
    per message less its timer's wake-up: in the loop a callback publishes) and deliveries, plus
    one tick of the arm driver per period."""
    publish = max(base["pub_cpu_per_msg_us"] - base["tick_cpu_us"], 0.0)
    per_period_us = LOOP_MESSAGES * (publish + base["sub_cpu_per_msg_us"]) + base["tick_cpu_us"]
    return rate * per_period_us * 1e-6


# --- the graph in real time ------------------------------------------------------------------
def graph_run(config: str, arm: str | None) -> dict:
    from regrasp_bringup.launcher import Launcher
    from regrasp_bringup.reporting import series_from_bag, timing_summary
    from regrasp_bringup.session import RECORDED_LOOP_TOPICS, RegraspSession
    from regrasp_common.config import load_config

    cfg = load_config(config)
    period = 1.0 / cfg.loop.control_rate
    tmp = Path(tempfile.mkdtemp(prefix="loop_timing_"))
    launcher = Launcher(config, arm=arm, real_time=True, executor="events", log_dir=tmp / "logs")
    launcher.start()
    cpu = {}
    try:
        with RegraspSession(
            config,
            arm=arm,
            executor="events",
            record_dir=tmp / "bag",
            real_time=True,
            nodes=(),
            wait_topics=RECORDED_LOOP_TOPICS,
        ) as s:
            s.reset(cfg.task.y0, timeout_s=120.0)
            s.spin_sim(0.05, timeout_s=60.0)
            s.wait_tracking()
            before = {p.name: cpu_seconds(p.pid) for p in launcher.processes}
            before["recorder+client"] = cpu_seconds()
            wall0, t0 = time.monotonic(), s.sim_time()
            rf = s.send_goal(cfg.task.yd)
            s.spin_until(rf.done, 120.0)
            wall, sim = time.monotonic() - wall0, s.sim_time() - t0
            after = {p.name: cpu_seconds(p.pid) for p in launcher.processes}
            after["recorder+client"] = cpu_seconds()
            result = rf.result().result if rf.done() else None
            s.spin_sim(0.2, timeout_s=30.0)
        cycles = sim / period
        cpu = {n: {"cpu_s": after[n] - before[n]} for n in before}
        for v in cpu.values():
            v["cpu_per_cycle_us"] = 1e6 * v["cpu_s"] / max(cycles, 1.0)
            v["cores"] = v["cpu_s"] / wall if wall > 0 else None
    finally:
        launcher.stop()
    timing = timing_summary(series_from_bag(tmp / "bag"), period)
    timing["real_time_factor"] = sim / wall if wall > 0 else None
    return {
        "success": bool(result and result.success),
        "reason": result.reason if result else "no result",
        "sim_s": sim,
        "wall_s": wall,
        "cycles": cycles,
        "nodes": cpu,
        "timing": timing,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(REPO / "config" / "sim_paper.yaml"))
    ap.add_argument("--arm", default=None)
    ap.add_argument("--baseline-s", type=float, default=3.0)
    ap.add_argument(
        "--floor-only", action="store_true", help="the baseline and the loop's floor, no regrasp"
    )
    ap.add_argument(
        "--rate",
        type=float,
        default=None,
        help="rate of the baseline and the floor, Hz (default: the config's loop.control_rate)",
    )
    ap.add_argument("--role", choices=("pub", "sub", "tick"), help=argparse.SUPPRESS)
    ap.add_argument("--seconds", type=float, default=3.0, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.role:
        _role(args.role, args.rate or 1000.0, args.seconds)
        return 0
    from regrasp_common.config import load_config

    rate = args.rate or load_config(args.config).loop.control_rate
    print(f"load average before: {load()}", flush=True)
    base = baseline(rate, args.baseline_s)
    print(
        f"baseline rclpy pair at {rate:g} Hz: publisher {base['pub_cpu_per_msg_us']:.1f} us CPU "
        f"per message, subscriber {base['sub_cpu_per_msg_us']:.1f} us, a bare timer "
        f"{base['tick_cpu_us']:.1f} us per tick, hop p50 {base['hop_p50_ms']:.3f} ms p99 "
        f"{base['hop_p99_ms']:.3f} ms (load {load()})",
        flush=True,
    )
    print(
        f"the loop's floor at {rate:g} Hz: {LOOP_MESSAGES} messages per period across processes "
        f"and the driver's tick need {base['loop_floor_cores']:.2f} cores of this host's "
        f"{os.cpu_count()}, before physics, rendering, tracking and recording",
        flush=True,
    )
    if args.floor_only:
        print(json.dumps({"load": load(), "rate": rate, "baseline": base}, default=float))
        return 0
    run = graph_run(args.config, args.arm)
    ref = base["sub_cpu_per_msg_us"]
    print(
        f"real-time regrasp: {'success' if run['success'] else 'FAILED: ' + run['reason']}, "
        f"{run['sim_s']:.3f} s of sim time in {run['wall_s']:.3f} s of wall time (load {load()})"
    )
    print(f"{'node':<18}{'CPU/cycle us':>14}{'x baseline sub':>16}{'cores':>8}")
    for name, v in run["nodes"].items():
        v["ratio"] = v["cpu_per_cycle_us"] / ref if ref > 0 else None
        print(f"{name:<18}{v['cpu_per_cycle_us']:>14.1f}{v['ratio']:>16.2f}{v['cores']:>8.2f}")
    t = run["timing"]
    chain = {}
    for key, base_key in (
        ("graph_latency_p50_ms", "hop_p50_ms"),
        ("graph_latency_p99_ms", "hop_p99_ms"),
        ("exposure_to_command_p99_ms", "hop_p99_ms"),
    ):
        v = t.get(key)
        chain[key] = {"ms": v, "x_hop": (v / base[base_key]) if v and base[base_key] else None}
        ratio = chain[key]["x_hop"]
        print(
            f"{key:<28} {'n/a' if v is None else f'{v:.3f} ms':>12}"
            f"{'' if ratio is None else f'  = {ratio:.1f} x the baseline hop'}"
        )
    print(
        f"control period p50 {t['control_period_p50_ms']} ms p99 {t['control_period_p99_ms']} ms, "
        f"missed {t['missed_periods']}, stale object states {t['stale_object_states']}, "
        f"real-time factor {t['real_time_factor']:.3f}"
    )
    print(
        json.dumps(
            {"load": load(), "baseline": base, "graph": run, "latency_chain": chain}, default=float
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

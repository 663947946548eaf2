"""Real-time loop timing: CPU per control cycle of each node and the graph's latency chain, as
ratios against a plain rclpy publisher/subscriber pair measured in the same run.

    .venv/bin/python benchmarks/loop_timing.py [--config config/sim_paper.yaml] [--arm planar3]
        [--rate 200] [--layouts per-node,composed] [--floor-only]

1. Baseline: two processes, a publisher of a small message at the control rate and a subscriber,
   EventsExecutor each (as the graph's nodes in real time): CPU per message of each process, and
   the hop's latency on the wall clock (the publisher's system time carried in the message); and a
   third process with a bare timer at that rate (the CPU of one wake-up).
   From these, the loop's floor: the cores that the control loop's own messages need at the rate
   (LOOP_MESSAGES, each a publish in one process and a delivery in another, plus the arm driver's
   tick), before any physics, rendering, tracking or recording.
2. The graph in real time in each layout (`--layouts per-node,composed`, launcher.LAYOUTS):
   `regrasp demo --real-time --layout L --control-rate R` of the config's task. Each process's
   CPU per control period and its cores, idle (the bar held, no goal) and over the regrasp
   (summary.json's `cpu`), against the baseline subscriber's CPU per message; the timing of the
   run (reporting.timing_summary).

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

from regrasp_bringup.cpu_budget import cpu_seconds

REPO = Path(__file__).resolve().parents[1]
TOPIC = "/loop_timing/baseline"
# The messages of one control period that no real-time graph of this design can do without:
# joint states -> arm controller, gripper state -> supervisor, acceleration -> arm controller,
# normal force -> gripper driver, joint commands -> arm driver, jaw efforts -> gripper.
LOOP_MESSAGES = 6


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


# --- the graph in real time, per layout -------------------------------------------------------
def graph_run(config: str, arm: str | None, layout: str, rate: float) -> dict:
    """One `regrasp demo --real-time` of the config's task in `layout` at `rate`: its summary's
    timing and each process's CPU (summary.json's cpu: idle with the bar held, and over the
    regrasp)."""
    out = Path(tempfile.mkdtemp(prefix=f"loop_timing_{layout}_"))
    cmd = [sys.executable, "-m", "regrasp_bringup.cli", "demo", "--real-time", "--config", config]
    cmd += ["--layout", layout, "--control-rate", f"{rate:g}", "--no-record", "--out", str(out)]
    if arm:
        cmd += ["--arm", arm]
    subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    s = json.loads((out / "summary.json").read_text())
    return {
        "layout": layout,
        "success": bool(s.get("success")),
        "reason": s.get("reason") or "",
        "error_m": s.get("error_m"),
        "timing": s.get("timing") or {},
        "cpu": s.get("cpu") or {},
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
        help="the control rate of the baseline, the floor and the graph, Hz (default: real "
        "time's, regrasp_bringup.rates.REAL_TIME_CONTROL_RATE_HZ)",
    )
    ap.add_argument(
        "--layouts",
        default="per-node,composed",
        help="comma list of the layouts to run the graph in (launcher.LAYOUTS)",
    )
    ap.add_argument("--role", choices=("pub", "sub", "tick"), help=argparse.SUPPRESS)
    ap.add_argument("--seconds", type=float, default=3.0, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.role:
        _role(args.role, args.rate or 1000.0, args.seconds)
        return 0
    from regrasp_bringup.rates import REAL_TIME_CONTROL_RATE_HZ

    rate = args.rate or REAL_TIME_CONTROL_RATE_HZ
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
    from regrasp_bringup.launcher import LAYOUTS

    ref = base["sub_cpu_per_msg_us"]
    runs = {}
    for layout in args.layouts.split(","):
        if layout not in LAYOUTS:
            ap.error(f"--layouts: {layout!r} is not one of {', '.join(LAYOUTS)}")
        run = runs[layout] = graph_run(args.config, args.arm, layout, rate)
        t = run["timing"]
        print(
            f"\n{layout} layout at {rate:g} Hz: "
            f"{'success' if run['success'] else 'FAILED: ' + run['reason'][:120]} (load {load()})"
        )
        print(
            f"{'process':<12}{'idle us/period':>16}{'x sub':>7}{'cores':>7}"
            f"{'regrasp us/period':>19}{'x sub':>7}{'cores':>7}"
        )
        idle, busy = run["cpu"].get("idle", {}), run["cpu"].get("regrasp", {})
        for proc in sorted(set(idle) | set(busy), key=lambda p: (p == "total", p)):
            i, b = idle.get(proc, {}), busy.get(proc, {})

            def cells(v):
                us = v.get("cpu_per_period_us")
                if us is None:
                    return f"{'n/a':>16}{'':>7}{'':>7}"
                return f"{us:>16.0f}{us / ref if ref else 0:>7.1f}{v['cores']:>7.2f}"

            print(f"{proc:<12}{cells(i)}  {cells(b)}")
        print(
            f"the floor: {base['loop_floor_cores']:.2f} cores; real-time factor "
            f"{t.get('real_time_factor')}, control period p50 {t.get('control_period_p50_ms')} "
            f"ms p99 {t.get('control_period_p99_ms')} ms, missed {t.get('missed_periods')}, "
            f"graph latency p99 {t.get('graph_latency_p99_ms')} ms"
        )
    print(
        json.dumps({"load": load(), "rate": rate, "baseline": base, "layouts": runs}, default=float)
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

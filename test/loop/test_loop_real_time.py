"""Real time end to end: `regrasp demo --real-time` (the default layout: the loop's nodes and the
recorder composed in one process, the tracker in its own, on the system clock at the real-time
control rate, the simulator free-running at real-time factor 1), once on the host as it is and
once with both cores loaded by busy processes.

Timing is never a pass/fail criterion here (the host is shared): a run must end either in a
regrasp within tolerance or in the safe hold with the reason named, and never with the bar dropped;
summary.json must carry the timing it measured.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CONFIG_DIR = REPO / "config"
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.wall_clock]
TIMING_KEYS = (
    "real_time_factor",
    "control_period_p50_ms",
    "control_period_p99_ms",
    "missed_periods",
    "graph_latency_p50_ms",
    "graph_latency_p99_ms",
    "exposure_to_command_p99_ms",
    "stale_object_states",
)
# The reasons a real-time run may end in the safe hold when the host cannot keep up.
DEADLINE_REASONS = (
    "old on arrival",
    "no gripper state",
    "object state invalid or stale",
    "no valid object state",
    "status",  # the gripper driver's status went stale
)
# The reasons a run may end before any regrasp began: the host too busy to bring the graph up.
BRINGUP_REASONS = ("did not find the topics", "did not come up", "was not answered")


def _demo(out: Path, *extra: str, timeout: float = 240.0) -> tuple[int, dict]:
    env = dict(os.environ)  # the conftest's ROS_DOMAIN_ID and loopback discovery
    cmd = [sys.executable, "-m", "regrasp_bringup.cli", "demo", "--real-time", "--no-record"]
    cmd += ["--config", str(CONFIG_DIR / "sim_paper.yaml"), "--out", str(out), *extra]
    proc = subprocess.run(cmd, cwd=REPO, env=env, timeout=timeout, capture_output=True, text=True)
    summary = json.loads((out / "summary.json").read_text())
    return proc.returncode, summary | {"_stdout": proc.stdout[-3000:] + proc.stderr[-3000:]}


def _check_outcome(code: int, s: dict) -> None:
    assert s["real_time"] is True and s["executor"] == "events"
    if s["dropped"] is None:  # no regrasp began: the graph did not come up; the jaws start clamped
        assert code == 1 and not s["phases"], s["_stdout"]
        assert any(r in s["reason"] for r in BRINGUP_REASONS), s["reason"]
        return
    assert s["dropped"] is False, s["_stdout"]
    t = s["timing"]
    assert set(TIMING_KEYS) <= set(t)
    if code == 0:
        assert s["success"] and abs(s["error_m"]) <= s["tolerance_m"]
        # A run that worked measured its own loop and its latency chain.
        assert t["control_steps"] > 100 and t["control_period_p50_ms"] > 0
        assert t["graph_latency_p99_ms"] is not None and t["exposure_to_command_p99_ms"] is not None
        assert t["real_time_factor"] > 0
    else:
        assert code == 1, s["_stdout"]
        assert not s["success"] and s["reason"], s["_stdout"]
        assert any(r in s["reason"] for r in DEADLINE_REASONS), s["reason"]
        assert s["final_phase"] is None or s["final_phase"].lower() == "abort", s["final_phase"]


def test_real_time_regrasp_end_to_end(tmp_path):
    code, s = _demo(tmp_path / "out")
    _check_outcome(code, s)
    assert (tmp_path / "out" / "plots" / "timing.png").is_file()
    from regrasp_bringup.launcher import DEFAULT_REAL_TIME_LAYOUT, LOOP_PROCESS
    from regrasp_bringup.rates import REAL_TIME_CONTROL_RATE_HZ

    assert s["layout"] == DEFAULT_REAL_TIME_LAYOUT == "composed"
    assert s["control_rate_hz"] == REAL_TIME_CONTROL_RATE_HZ
    logs = sorted(p.name for p in (tmp_path / "out" / "logs").iterdir())
    assert logs == sorted([f"{LOOP_PROCESS}.log", "tracker.log"])
    # each process's CPU, idle and over the regrasp, was measured
    for window in ("idle", "regrasp"):
        cpu = s["cpu"][window]
        assert {LOOP_PROCESS, "tracker", "demo", "total"} <= set(cpu), cpu
        assert cpu[LOOP_PROCESS]["cores"] > 0.0 and cpu[LOOP_PROCESS]["cpu_per_period_us"] > 0.0
    # the recorder, composed with the loop's nodes, kept the supervisor's steps for the report
    assert s["timing"]["control_steps"] > 0


def test_a_host_that_cannot_keep_up_ends_in_the_safe_hold(tmp_path):
    # Both cores loaded while the real-time regrasp runs: one busy process more than there are
    # cores, at the graph's priority (at nice -10 the graph took about a minute to come up at all,
    # a minute of the suite's two cores for the same verdict).
    code_busy = "import time\nend = time.monotonic() + 120\nwhile time.monotonic() < end: pass\n"
    loaders = [
        subprocess.Popen([sys.executable, "-c", code_busy])
        for _ in range((os.cpu_count() or 2) + 1)
    ]
    try:
        time.sleep(0.5)
        # at the normal priority: under SCHED_FIFO (the default) the loop takes its core from
        # busy processes of normal priority, and this load would not overload it
        code, s = _demo(tmp_path / "out", "--rt-priority", "0", timeout=300.0)
    finally:
        for p in loaders:
            p.kill()
            p.wait()
    _check_outcome(code, s)
    # Loaded like this the graph misses its deadlines: the regrasp ends in the safe hold, named.
    assert code == 1, f"the graph kept up under load: {s['timing']}"

"""summary.json's `cpu` (regrasp_bringup.cpu_budget): each process's CPU from /proc over marked
windows, helpers beside their parent named (the simulator's render worker)."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from regrasp_bringup.cpu_budget import CpuBudget, child_processes, cpu_seconds

PARENT = (
    "import subprocess, sys, time\n"
    "a = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)',"
    " 'regrasp_sim.render_worker'])\n"
    "b = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)'])\n"
    "print(a.pid, b.pid, flush=True)\n"
    "time.sleep(30)\n"
)


def test_the_render_worker_is_found_beside_its_parent_and_named():
    parent = subprocess.Popen([sys.executable, "-c", PARENT], stdout=subprocess.PIPE, text=True)
    try:
        render, other = (int(x) for x in parent.stdout.readline().split())
        assert child_processes(parent.pid) == {"render": render, str(other): other}
        assert child_processes(os.getpid()).get("render") is None
    finally:
        for pid in (render, other):
            os.kill(pid, 9)
        parent.kill()
        parent.wait()


def test_a_window_gives_cores_and_cpu_per_period():
    busy = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import time\nend = time.monotonic() + 5\nwhile time.monotonic() < end: pass",
        ]
    )
    try:
        b = CpuBudget({"busy": busy.pid, "self": os.getpid()})
        b.mark("a")
        time.sleep(1.0)
        b.mark("b")
        w = b.window("a", "b", period_s=0.005)
        assert w["busy"]["cores"] > 0.05  # a busy loop: some of a core, however loaded the host
        assert w["busy"]["cpu_per_period_us"] == pytest.approx(w["busy"]["cores"] * 5000.0)
        assert w["self"]["cores"] < w["busy"]["cores"]
        assert b.window("a", "missing", 0.005) == {}
    finally:
        busy.kill()
        busy.wait()
    assert cpu_seconds(busy.pid) is None  # gone

"""Lockstep results do not depend on the host's load (issue #30): the same simulated regrasp run
alone and beside processes that keep both cores busy ends the same to the last digit. Lockstep
waits for every node's answer each period; only its `sim.lockstep_timeout` (wall time) could let
load in, and a loaded host here answers in milliseconds, not in half a second. What the simulator
exposed before the run's reset (a number the wall clock sets while the nodes start) no longer
reaches the run either: the camera's streams start again at each reset (test_sim_reset_noise.py).
Twice as many busy processes as cores: CI's two test workers ran beside the first version."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.ros, pytest.mark.slow]
BUSY = "import time\nend = time.monotonic() + 300\nwhile time.monotonic() < end: pass\n"


def _demo(out: Path) -> dict:
    cmd = [sys.executable, "-m", "regrasp_bringup.cli", "demo", "--no-record", "--out", str(out)]
    cmd += ["--config", "config/manipulator_h_real.yaml", "--seed", "7"]
    proc = subprocess.run(
        cmd, cwd=REPO, env=dict(os.environ), capture_output=True, text=True, timeout=600
    )
    assert proc.returncode in (0, 1), proc.stdout[-2000:] + proc.stderr[-2000:]
    return json.loads((out / "summary.json").read_text())


def test_a_lockstep_run_ends_the_same_idle_and_on_a_loaded_host(tmp_path):
    idle = _demo(tmp_path / "idle")
    loaders = [
        subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(2 * (os.cpu_count() or 2))
    ]
    try:
        time.sleep(0.5)
        loaded = _demo(tmp_path / "loaded")
    finally:
        for p in loaders:
            p.kill()
            p.wait()
    assert loaded["wall_time_s"] > 0 and idle["y_final"] is not None
    for key in ("success", "y_final", "error_m", "dropped", "at_rest", "reason", "phases"):
        assert loaded[key] == idle[key], key

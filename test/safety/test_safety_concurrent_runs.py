"""Issue #28: runs of the project side by side on one host end as they would alone. Two lockstep
demos started at once and a simulated sweep beside them, none given a ROS_DOMAIN_ID: each holds a
domain of its own (regrasp_common.domains), and a lockstep demo is deterministic, so each of them
ends exactly as the same demo alone (no cross-talk: a second supervisor or simulator on one domain
would answer the other's goals, "another regrasp goal is running")."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from regrasp_common import domains

REPO = Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.ros, pytest.mark.slow]
DEMO = ["demo", "--config", "config/sim_paper.yaml", "--no-record"]
SWEEP = ["sweep", "--config", "config/sim_paper.yaml", "--plant", "sim", "--n", "2", "--seed", "3"]
SWEEP += ["--controllers", "regrasp", "--workers", "1", "--quiet", "--no-plots"]


def _env() -> dict:
    """Without a domain of its own: the run takes a free one, as a user's would."""
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    env.pop(domains.HOLDER_VAR, None)
    return env


def _start(args: list[str], out: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "regrasp_bringup.cli", *args, "--out", str(out)],
        cwd=REPO,
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def _finish(p: subprocess.Popen, timeout: float = 400.0) -> str:
    out, _ = p.communicate(timeout=timeout)
    assert p.returncode == 0, out[-3000:]
    return out


def _summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def test_two_demos_at_once_and_a_sweep_beside_them_end_as_alone(tmp_path):
    _finish(_start(DEMO, tmp_path / "alone"))
    alone = _summary(tmp_path / "alone")
    assert alone["success"], alone["reason"]
    runs = {
        "a": _start(DEMO, tmp_path / "a"),
        "b": _start(DEMO, tmp_path / "b"),
        "sweep": _start(SWEEP, tmp_path / "sweep"),
    }
    logs = {name: _finish(p) for name, p in runs.items()}
    for name in ("a", "b"):
        s = _summary(tmp_path / name)
        assert "another regrasp goal" not in logs[name], logs[name][-2000:]
        # the same run as alone, to the last digit: nothing of another run reached it
        assert s["success"] and s["error_m"] == alone["error_m"], (name, s["reason"])
        assert s["phases"] == alone["phases"]
    rows = list(csv.DictReader((tmp_path / "sweep" / "results.csv").open()))
    assert len(rows) == 2 and all(r["success"] == "True" for r in rows), rows

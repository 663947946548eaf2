"""Issue #28: Ctrl-C at any moment of a command ends it with exit 130 (or 0: a node's requested
stop), no traceback from it or from any process it started, and no process left.

Exit -SIGINT is accepted too: a process the signal ends before the interpreter has installed its
handler (its first few hundred ms) is killed by it, which a shell reports as 130 as well; nothing is
printed then. Each case is the command in a session of its own; Ctrl-C is SIGINT to its process
group, as a terminal sends it, at a given moment after the start (during imports, the nodes'
start-up, the run). What is left is looked for by environment: every process that still carries
this case's REGRASP_CTRL_C_CASE marker (the launcher's nodes are in process groups of their own).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MARK = "REGRASP_CTRL_C_CASE"


def _left(marker: str) -> list[int]:
    pids = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit() or int(d.name) == os.getpid():
            continue
        try:
            env = (d / "environ").read_bytes()
        except OSError:
            continue
        if f"{MARK}={marker}".encode() in env.split(b"\0"):
            pids.append(int(d.name))
    return pids


def _ctrl_c(argv: list[str], after_s: float, tmp_path) -> tuple[int, str]:
    marker = uuid.uuid4().hex
    env = {**os.environ, MARK: marker, "PYTHONUNBUFFERED": "1"}
    p = subprocess.Popen(
        [sys.executable, "-m", "regrasp_bringup.cli", *argv],
        cwd=ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    time.sleep(after_s)
    try:
        os.killpg(p.pid, signal.SIGINT)
    except ProcessLookupError:
        pass
    try:
        _, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        _, err = p.communicate()
        pytest.fail(f"{argv[0]} did not end within 60 s of Ctrl-C:\n{err[-3000:]}")
    end = time.monotonic() + 10.0
    while _left(marker) and time.monotonic() < end:
        time.sleep(0.1)
    left = _left(marker)
    for pid in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    assert not left, f"{argv[0]}: processes left after Ctrl-C: {left}"
    return p.returncode, err


SLOW = pytest.mark.slow
SIM = pytest.mark.sim  # the graph's simulator node (PyBullet)
BRINGUP = ["bringup", "--duration", "30"]
DEMO = ["demo", "--no-record", "--out", "{tmp}/demo"]
CASES = [
    pytest.param(BRINGUP, 0.3, id="bringup-multi@0.3s", marks=SIM),
    pytest.param(BRINGUP, 1.5, id="bringup-multi@1.5s", marks=(SLOW, SIM)),
    pytest.param(BRINGUP, 4.0, id="bringup-multi@4s", marks=(SLOW, SIM)),
    pytest.param(["bringup", "--in-process", "--duration", "30"], 1.0, id="bringup-in-process@1s",
                 marks=(SLOW, SIM)),
    pytest.param(DEMO, 0.5, id="demo@0.5s", marks=SIM),
    pytest.param(DEMO, 4.0, id="demo@4s", marks=(SLOW, SIM)),
    pytest.param(["sweep", "--config", "config/sim_paper.yaml", "--n", "200", "--workers", "2",
                  "--quiet", "--no-plots", "--out", "{tmp}/sweep"], 2.0, id="sweep-pool@2s"),
    pytest.param(["model", "--config", "config/sim_paper.yaml", "--out", "{tmp}/model"], 0.6,
                 id="model@0.6s", marks=pytest.mark.slow),
]  # fmt: skip


@pytest.mark.parametrize("argv, after_s", CASES)
def test_ctrl_c_is_130_without_a_traceback_and_leaves_nothing(tmp_path, argv, after_s):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    code, err = _ctrl_c(argv, after_s, tmp_path)
    # -SIGINT: killed by the signal itself, before the interpreter had set up its handler (its
    # first few hundred ms on a loaded host); a shell reports that as 130 too
    assert code in (0, 130, -signal.SIGINT), f"exit {code}:\n{err[-3000:]}"
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err[-5000:]

"""`regrasp demo` processes run PARALLEL at a time, each on a ROS domain of its own.

A lockstep demo is one single-threaded process, so on a 2-core machine two at once take about the
time of one. A test module builds one pool for the cases the pytest run selected (`selected`), so a
`-k` or `-m` selection starts only those, and each test waits for its own case's result.
"""

from __future__ import annotations

import json
import os
import queue
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Demos run at once (2 cores: each demo process keeps one busy).
PARALLEL = 2


@dataclass
class DemoRun:
    returncode: int
    stdout: str
    stderr: str
    summary: dict | None  # summary.json, None when the demo wrote none


def run_demo(args: list[str], domain_id: int, out_root: str, timeout_s: float = 600.0) -> DemoRun:
    """`regrasp demo --out <a new folder under out_root> ARGS` on `domain_id`."""
    from regrasp_common.ros_env import child_environment

    out = os.path.join(tempfile.mkdtemp(prefix="demo_", dir=out_root), "demo")
    argv = [sys.executable, "-m", "regrasp_bringup.cli", "demo", "--out", out, *args]
    env = child_environment()
    env["ROS_DOMAIN_ID"] = str(domain_id)
    proc = subprocess.run(
        argv, env=env, capture_output=True, text=True, timeout=timeout_s, cwd=REPO
    )
    path = os.path.join(out, "summary.json")
    summary = None
    if os.path.exists(path):
        with open(path) as f:
            summary = json.load(f)
    return DemoRun(proc.returncode, proc.stdout, proc.stderr, summary)


class DemoPool:
    """One demo per key, PARALLEL at a time, each slot on its own ROS domain (the test's own, then
    one 50 further on within the 1..101 the tests use)."""

    def __init__(self, cases: dict[str, list[str]], out_root, timeout_s: float = 600.0):
        base = int(os.environ["ROS_DOMAIN_ID"])
        self._domains: queue.Queue = queue.Queue()
        for k in range(PARALLEL):
            self._domains.put(1 + (base - 1 + 50 * k) % 101)
        self._timeout = timeout_s
        self._out_root = str(out_root)  # pytest's tmp_path_factory: cleaned as pytest cleans
        self._pool = ThreadPoolExecutor(max_workers=PARALLEL)
        self._cases = dict(cases)
        self._runs = {key: self._pool.submit(self._run, args) for key, args in cases.items()}

    def _run(self, args: list[str]) -> DemoRun:
        domain = self._domains.get()
        try:
            return run_demo(args, domain, self._out_root, self._timeout)
        finally:
            self._domains.put(domain)

    def result(self, key: str) -> DemoRun:
        return self._runs[key].result()

    def rerun(self, key: str) -> DemoRun:
        """Run the case `key` again (after its first run ended) and return the new run."""
        self._runs[key].result()
        self._runs[key] = self._pool.submit(self._run, self._cases[key])
        return self._runs[key].result()

    def close(self) -> None:
        for f in self._runs.values():
            f.cancel()
        self._pool.shutdown(wait=True)


def selected(request, key_of) -> list:
    """The keys `key_of(item)` of this module's items the run selected (None: not a case)."""
    here = request.module.__file__
    keys = []
    for item in request.session.items:
        if str(item.path) == here:
            key = key_of(item)
            if key is not None and key not in keys:
                keys.append(key)
    return keys

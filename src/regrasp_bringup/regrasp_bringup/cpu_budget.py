"""The CPU each process of a run takes (ROS-free): from /proc, over windows marked while it runs.

    budget = CpuBudget({"loop": 1234, "tracker": 1235, "demo": os.getpid()})
    budget.mark("idle_start"); ...; budget.mark("idle_end")
    budget.window("idle_start", "idle_end", period_s=0.004)
    # {"loop": {"cores": 0.61, "cpu_per_period_us": 2440.0}, ...}

A process that is gone by a mark counts what it had used until then. The figures are the
kernel's utime + stime (whole threads included: DDS's too), in clock ticks: a window of a few
seconds is needed for a figure to the percent.
"""

from __future__ import annotations

import os
import time
from typing import Mapping

CLK_TCK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int | str = "self") -> float | None:
    """utime + stime of a process, s (None: no such process)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def child_processes(pid: int) -> dict[str, int]:
    """The live children of `pid` by a short name ({"render": pid} for the simulator's render
    worker, the pid itself for any other): helpers whose CPU is not in their parent's figure."""
    out: dict[str, int] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", "rb") as f:
                ppid = int(f.read().rsplit(b")", 1)[1].split()[1])
            if ppid != pid:
                continue
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                cmd = f.read().split(b"\0")
        except (OSError, ValueError, IndexError):
            continue
        out["render" if b"regrasp_sim.render_worker" in cmd else entry] = int(entry)
    return out


class CpuBudget:
    def __init__(self, pids: Mapping[str, int]):
        self.pids = dict(pids)
        self.marks: dict[str, tuple[float, dict[str, float | None]]] = {}

    def mark(self, label: str) -> None:
        self.marks[label] = (
            time.monotonic(),
            {name: cpu_seconds(pid) for name, pid in self.pids.items()},
        )

    def window(self, start: str, end: str, period_s: float) -> dict[str, dict[str, float]]:
        """Per process: cores (CPU s per wall s) and CPU per control period (us) between two
        marks; {} when a mark is missing or the window is empty."""
        if start not in self.marks or end not in self.marks:
            return {}
        (t0, a), (t1, b) = self.marks[start], self.marks[end]
        wall = t1 - t0
        if wall <= 0.0:
            return {}
        out = {}
        for name in self.pids:
            if a.get(name) is None or b.get(name) is None:
                continue
            cpu = b[name] - a[name]
            out[name] = {
                "cores": cpu / wall,
                "cpu_per_period_us": 1e6 * cpu * period_s / wall,
            }
        out["total"] = {
            "cores": sum(v["cores"] for v in out.values()),
            "cpu_per_period_us": sum(v["cpu_per_period_us"] for v in out.values()),
        }
        return out

    def summary(self, period_s: float) -> dict:
        """The windows a demo marks: idle (the graph up, the bar held, no goal) and regrasp (goal
        to result)."""
        return {
            "idle": self.window("idle_start", "idle_end", period_s),
            "regrasp": self.window("goal", "result", period_s),
        }


__all__ = ["CLK_TCK", "CpuBudget", "cpu_seconds"]

"""The result producers of real time (docs/real_time.md, docs/evaluation.md; results_registry.py).

- `real_time`: `regrasp demo --real-time` on this host in the default layout for the six cases of
  issue #26, the paper's case five times in a row, the paper's case in the per-node layout and
  without the recorder; each run's timing and the CPU of each of its processes, idle and over the
  regrasp. Every run but one records its bag, as the demo does by default.
- `rate_accuracy`: the 1-D and the simulator campaigns of config/manipulator_h_real.yaml, in
  lockstep, at 1 kHz and at the real-time rate on the same draws: what the rate costs in accuracy.
"""

from __future__ import annotations

import json
from pathlib import Path

from regrasp_bringup.launcher import DEFAULT_REAL_TIME_LAYOUT, LAYOUTS
from regrasp_bringup.rates import REAL_TIME_CONTROL_RATE_HZ
from regrasp_bringup.results_registry import (
    REAL,
    REAL_MISMATCH,
    SEED,
    SIM_N,
    Producer,
    compact_sweep,
    mm,
    pct,
    register,
)

# ---- real time on this host ----------------------------------------------------------------------
PAPER = ("--config", "config/sim_paper.yaml")
REAL_TIME_CASES: dict[str, tuple[str, ...]] = {
    "paper": PAPER,
    "downward": (*PAPER, "--y0", "0.3", "--yd", "0.12"),
    "manipulator_h": ("--config", "config/manipulator_h.yaml"),
    "iiwa": (*PAPER, "--arm", "iiwa"),
    "camera60_latency30": ("--config", "config/sim_camera60_latency30.yaml"),
    "emulated_gripper": (*PAPER, "--hardware-gripper", "emulated"),
}
REPEATS = 5  # the paper's case in a row
OTHER_LAYOUTS = tuple(lay for lay in LAYOUTS if lay != DEFAULT_REAL_TIME_LAYOUT)


def _runs() -> dict[str, tuple[str, ...]]:
    runs = {case: args for case, args in REAL_TIME_CASES.items()}
    for k in range(2, REPEATS + 1):
        runs[f"paper_{k}"] = PAPER
    for layout in OTHER_LAYOUTS:
        runs[f"paper_{layout}"] = (*PAPER, "--layout", layout)
    runs["paper_no_record"] = (*PAPER, "--no-record")  # the loop without the recorder beside it
    return runs


RUNS = _runs()
TIMING = (
    "real_time_factor",
    "control_period_p50_ms",
    "control_period_p99_ms",
    "missed_periods",
    "graph_latency_p99_ms",
    "stale_object_states",
)


def _real_time_collect(out: Path) -> dict:
    rows = {}
    for name in RUNS:
        d = json.loads((out / name / "summary.json").read_text())
        t = d.get("timing") or {}
        rows[name] = {
            **{k: d.get(k) for k in ("success", "error_m", "dropped", "at_rest", "reason")},
            **{k: d.get(k) for k in ("layout", "control_rate_hz")},
            **{k: t.get(k) for k in TIMING},
            "cpu": d.get("cpu"),
        }
    return {"rows": rows, "repeats": REPEATS}


# Issue #26's targets for a run: within tolerance with the bar held at rest (success), the
# real-time factor, the graph's latency p99 and the control period's p50 (8 ms: the default is
# below 250 Hz, docs/real_time.md).
MIN_REAL_TIME_FACTOR = 0.97
MAX_LATENCY_P99_MS = 10.0
MAX_PERIOD_P50_MS = 8.0


def meets_targets(r: dict) -> bool:
    def le(key, bound):
        v = r.get(key)
        return v is not None and v <= bound

    rtf = r.get("real_time_factor")
    return bool(
        r.get("success")
        and rtf is not None
        and rtf >= MIN_REAL_TIME_FACTOR
        and le("graph_latency_p99_ms", MAX_LATENCY_P99_MS)
        and le("control_period_p50_ms", MAX_PERIOD_P50_MS)
    )


def _num(x, fmt="{:.2f}") -> str:
    return "–" if x is None else fmt.format(x)


def _real_time_table(s: dict) -> str:
    head = (
        "| run | layout, rate | result | error (mm) | real-time factor | control period p50 / p99 "
        "(ms) | missed periods | graph latency p99 (ms) | targets |\n"
        "|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for name, r in s["rows"].items():
        if r.get("success"):
            result = "**success**"
        elif r.get("dropped"):
            result = "DROPPED"
        else:
            result = f"failed: {(r.get('reason') or '')[:70]}"
        lines.append(
            f"| {name} | {r.get('layout')}, {_num(r.get('control_rate_hz'), '{:g}')} Hz | {result} "
            f"| {mm(r.get('error_m'))} | {_num(r.get('real_time_factor'), '{:.3f}')} | "
            f"{_num(r.get('control_period_p50_ms'))} / {_num(r.get('control_period_p99_ms'))} | "
            f"{_num(r.get('missed_periods'), '{}')} | {_num(r.get('graph_latency_p99_ms'))} | "
            f"{'met' if meets_targets(r) else 'missed'} |"
        )
    met = sum(meets_targets(r) for r in s["rows"].values())
    foot = (
        f"\n\n{met} of {len(s['rows'])} runs meet every target (success, real-time factor >= "
        f"{MIN_REAL_TIME_FACTOR}, graph latency p99 <= {MAX_LATENCY_P99_MS:g} ms, control period "
        f"p50 <= {MAX_PERIOD_P50_MS:g} ms)."
    )
    return head + "\n".join(lines) + foot


def _budget_table(s: dict) -> str:
    """Per layout (its paper's-case run): the cores of each process, idle and over the regrasp,
    and the CPU per control period."""
    head = (
        "| layout (paper's case) | process | idle: cores | idle: CPU per period (µs) | regrasp: "
        "cores | regrasp: CPU per period (µs) |\n|---|---|---|---|---|---|\n"
    )
    lines = []
    picks = {DEFAULT_REAL_TIME_LAYOUT: "paper"} | {lay: f"paper_{lay}" for lay in OTHER_LAYOUTS}
    for layout, name in picks.items():
        r = s["rows"].get(name) or {}
        cpu = r.get("cpu") or {}
        idle, busy = cpu.get("idle") or {}, cpu.get("regrasp") or {}
        for proc in sorted(set(idle) | set(busy), key=lambda p: (p == "total", p)):
            i, b = idle.get(proc, {}), busy.get(proc, {})
            lines.append(
                f"| {layout} | {'**total**' if proc == 'total' else proc} | "
                f"{_num(i.get('cores'))} | {_num(i.get('cpu_per_period_us'), '{:.0f}')} | "
                f"{_num(b.get('cores'))} | {_num(b.get('cpu_per_period_us'), '{:.0f}')} |"
            )
    return head + "\n".join(lines)


def _real_time_tables(s: dict) -> str:
    return (
        _real_time_table(s)
        + "\n\nThe CPU of each process in the paper's case (its runs above), by layout:\n\n"
        + _budget_table(s)
    )


register(
    Producer(
        name="real_time",
        description="`regrasp demo --real-time` on this host: the six cases in the default "
        f"layout ({DEFAULT_REAL_TIME_LAYOUT}, {REAL_TIME_CONTROL_RATE_HZ:g} Hz), the paper's "
        f"case {REPEATS} times in a row, in the other layouts, and without the bag recorded",
        commands=tuple(
            ("demo", "--real-time", *args, "--out", f"{{out}}/{name}")
            for name, args in RUNS.items()
        ),
        collect=_real_time_collect,
        table=_real_time_tables,
        heavy=True,
        tags=("timing",),
    )
)


# ---- what the rate costs in accuracy, in lockstep ------------------------------------------------
RATES = (1000.0, REAL_TIME_CONTROL_RATE_HZ)
MODEL_N = "1000"
SWEEP = ("--seed", SEED, "--mismatch", REAL_MISMATCH, "--controllers", "regrasp")


def _rate_sets(rate: float) -> tuple[str, ...]:
    return (
        "--set",
        f"loop.control_rate={rate:g}",
        "--set",
        f"sim.control_period={1.0 / rate:g}",
    )


def _rate_commands() -> tuple[tuple[str, ...], ...]:
    cmds = []
    for plant, n in (("model", MODEL_N), ("sim", SIM_N)):
        for rate in RATES:
            cmds.append(
                (
                    "sweep",
                    "--config",
                    REAL,
                    "--plant",
                    plant,
                    "--n",
                    n,
                    *SWEEP,
                    *_rate_sets(rate),
                    "--workers",
                    "2",
                    "--quiet",
                    "--no-plots",
                    "--out",
                    f"{{out}}/{plant}_{rate:g}",
                )
            )
    return tuple(cmds)


def _rate_collect(out: Path) -> dict:
    rows = {}
    for plant in ("model", "sim"):
        for rate in RATES:
            s = compact_sweep(json.loads((out / f"{plant}_{rate:g}" / "summary.json").read_text()))
            c = s["controllers"]["regrasp"]
            rows[f"{plant}_{rate:g}"] = {
                "plant": plant,
                "rate_hz": rate,
                **{k: c[k] for k in ("n", "within_1mm", "within_2mm", "dropped", "failures")},
                "error_p95_m": c["error_m"]["p95"],
            }
    return {"rows": rows}


def _rate_table(s: dict) -> str:
    head = (
        "| plant | control rate | within 2 mm | within 1 mm | \\|error\\| p95 (mm) | dropped | "
        "within 2 mm against 1 kHz |\n|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for r in s["rows"].values():
        ref = s["rows"][f"{r['plant']}_{RATES[0]:g}"]["within_2mm"]
        diff = 100.0 * (r["within_2mm"] - ref)
        plant = "1-D model" if r["plant"] == "model" else "simulator"
        lines.append(
            f"| {plant} ({r['n']} draws) | {r['rate_hz']:g} Hz | {pct(r['within_2mm'])} | "
            f"{pct(r['within_1mm'])} | {mm(r['error_p95_m'])} | {r['dropped']} | "
            f"{diff:+.1f} points |"
        )
    return head + "\n".join(lines)


register(
    Producer(
        name="rate_accuracy",
        description=f"{REAL} (regrasp controller, the draws of model_real and sim_real) in "
        f"lockstep at {RATES[0]:g} Hz and at the real-time rate {RATES[1]:g} Hz: "
        f"{MODEL_N} 1-D draws and {SIM_N} simulator draws per rate",
        commands=_rate_commands(),
        collect=_rate_collect,
        table=_rate_table,
        heavy=True,
    )
)

__all__ = ["REAL_TIME_CASES", "RUNS"]

"""The fast mode on the told-wrong draws (issue #30): config/manipulator_h_real.yaml's 1-D
campaign (REAL, SEED, REAL_MISMATCH, the parts' tolerances drawn) with controller.mode=fast,
`regrasp` and `open_loop` on the same draws. Registered by `regrasp results` itself
(commands/results.py), beside result_producers.py, so that adding it left the other results'
sources as they were."""

from __future__ import annotations

import json
from pathlib import Path

from regrasp_bringup.result_producers import real_sweep
from regrasp_bringup.results_registry import (
    REAL,
    Producer,
    compact_sweep,
    failures_text,
    mm,
    pct,
    register,
)

FAST_REAL_N = "1000"


def _collect(out: Path) -> dict:
    s = json.loads((out / "summary.json").read_text())
    compact = compact_sweep(s)
    for name, c in compact["controllers"].items():
        c["time_ratio"] = s["controllers"][name]["time_ratio"]
    return compact


def _table(s: dict) -> str:
    head = (
        "| controller | within 1 mm | within 2 mm | \\|error\\| p50 / p95 (mm) | "
        "time ratio p50 / p95 | dropped | failures |\n|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for name, c in s["controllers"].items():
        e, t = c["error_m"], c["time_ratio"]
        ratio = "–" if t.get("p50") is None else f"{t['p50']:.2f} / {t['p95']:.2f}"
        rows.append(
            f"| `{name}` (fast) | {pct(c['within_1mm'])} | **{pct(c['within_2mm'])}** "
            f"({round(c['within_2mm'] * c['n'])}/{c['n']}) | {mm(e['p50'])} / {mm(e['p95'])} | "
            f"{ratio} | {c['dropped']} | {failures_text(c['failures'])} |"
        )
    return head + "\n".join(rows)


register(
    Producer(
        name="model_fast_real",
        description=f"1-D plant, {REAL} in fast mode with the told-wrong draws (+-30 % mass, "
        "+-20 % mu and nu, +-33 % camera latency, +-2 % camera rate, the arm's and the jaws' "
        f"tolerances), {FAST_REAL_N} draws: regrasp and open_loop on the same draws",
        commands=(
            real_sweep(
                FAST_REAL_N,
                "--controllers",
                "regrasp,open_loop",
                "--set",
                "controller.mode=fast",
                "--workers",
                "2",
                "--quiet",
                "--no-plots",
                "--out",
                "{out}",
            ),
        ),
        collect=_collect,
        table=_table,
    )
)

"""Regrasp time against final error over lambda and mode on the 1-D plant (a Pareto front).

    python -m regrasp_bringup.sweep.pareto --config config/sim_paper.yaml --n 100 --seed 1 \\
        --mismatch mass=0.3,mu=0.2,nu=0.2 --noise-y 0.0005 --camera-rate 200 --latency 0.01 \\
        --out DIR

Every setting runs on the same draws (sweep/draws.py): the paper's mode (`regrasp` variant) with
energy.offset lambda in PAPER_OFFSETS, and the fast mode with a fixed lambda (fast.min_offset in
FAST_OFFSETS, fast.spread_sigmas 0) and with its own per-run lambda. Per setting: success rate
(within supervision.goal_tolerance), regrasp time p50 / p95 of the successes and |error| p50 / p95
of all runs with a finite error. Writes DIR/pareto.json, DIR/pareto.csv (one row per run) and
DIR/pareto.png (time p50 against |error| p95, the front marked). Exit 0, or 2 on bad input.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

from regrasp_common.config import ConfigError, load_config, with_overrides

PAPER_OFFSETS = (0.01, 0.03, 0.1)
FAST_OFFSETS = (0.001, 0.003, 0.01, 0.03)


def settings() -> list[tuple[str, dict]]:
    out = [(f"paper lambda={lam * 1e3:g} mm", {"energy.offset": lam}) for lam in PAPER_OFFSETS]
    out += [
        (
            f"fast lambda={lam * 1e3:g} mm",
            {"controller.mode": "fast", "fast.min_offset": lam, "fast.spread_sigmas": 0.0},
        )
        for lam in FAST_OFFSETS
    ]
    out.append(("fast lambda per run", {"controller.mode": "fast"}))
    return out


def pareto_front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point beats in both coordinates (smaller is better)."""
    front = []
    for i, (x, y) in enumerate(points):
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        beaten = any(
            (x2 <= x and y2 <= y) and (x2 < x or y2 < y)
            for j, (x2, y2) in enumerate(points)
            if j != i and math.isfinite(x2) and math.isfinite(y2)
        )
        if not beaten:
            front.append(i)
    return front


def main(argv=None) -> int:
    from regrasp_bringup.model_runner import SensorModel, run_regrasp
    from regrasp_bringup.sweep.draws import draw_runs, parse_mismatch
    from regrasp_bringup.sweep.results import percentiles

    ap = argparse.ArgumentParser(prog="python -m regrasp_bringup.sweep.pareto")
    ap.add_argument("--config", default="config/sim_paper.yaml")
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--mismatch", default="")
    ap.add_argument("--noise-y", type=float, default=0.0)
    ap.add_argument("--camera-rate", type=float, default=200.0)
    ap.add_argument("--latency", type=float, default=0.0)
    ap.add_argument("--velocity-window", type=int, default=3)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    try:
        base = load_config(args.config)
        draws = draw_runs(
            base,
            args.n,
            args.seed,
            parse_mismatch(args.mismatch),
            args.noise_y,
            args.camera_rate,
            args.latency,
        )
        sensor = SensorModel(args.camera_rate, args.latency, args.noise_y, args.velocity_window)
        cfgs = [(name, with_overrides(base, ov)) for name, ov in settings()]
    except (ConfigError, ValueError) as exc:
        print(f"pareto: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tol = base.supervision.goal_tolerance
    rows, summary = [], []
    for name, cfg in cfgs:
        runs = []
        for d in draws:
            r = run_regrasp(
                cfg,
                d.y0,
                d.y_goal,
                plant_overrides={"mass": d.mass, "mu": d.mu, "nu": d.nu},
                sensor=sensor,
                seed=d.seed,
                record=False,
            )
            ok = r.success and abs(r.error) <= tol
            runs.append((ok, r.error, r.regrasp_time, r.time_limit))
            rows.append(
                {
                    "setting": name,
                    "index": d.index,
                    "y0": d.y0,
                    "y_goal": d.y_goal,
                    "success": ok,
                    "error_m": r.error,
                    "regrasp_time_s": r.regrasp_time,
                    "time_limit_s": r.time_limit,
                }
            )
        t = percentiles(rt for ok, _, rt, _ in runs if ok)
        e = percentiles(abs(err) for _, err, _, _ in runs if math.isfinite(err))
        ratio = percentiles(rt / tl for ok, _, rt, tl in runs if ok and tl > 0.0)
        summary.append(
            {
                "setting": name,
                "n": len(runs),
                "success_rate": sum(1 for ok, *_ in runs if ok) / len(runs),
                "regrasp_time_s": t,
                "time_ratio": ratio,
                "abs_error_m": e,
            }
        )
        print(
            f"pareto: {name}: {summary[-1]['success_rate']:.1%} within {tol * 1e3:g} mm, time "
            f"p50 {t['p50']} s, |error| p95 {e['p95']} m",
            flush=True,
        )
    pts = [
        (s["regrasp_time_s"]["p50"] or math.inf, s["abs_error_m"]["p95"] or math.inf)
        for s in summary
    ]
    front = pareto_front(pts)
    for i, s in enumerate(summary):
        s["on_front"] = i in front
    meta = {"config": args.config, "draws": args.n, "seed": args.seed, "mismatch": args.mismatch}
    meta.update(noise_y=args.noise_y, camera_rate=args.camera_rate, latency=args.latency)
    (out / "pareto.json").write_text(json.dumps({"settings": summary, **meta}, indent=2) + "\n")
    with open(out / "pareto.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    _plot(summary, rows, out / "pareto.png", tol)
    print(f"pareto: wrote {out}/pareto.json, pareto.csv, pareto.png")
    return 0


def _plot(summary, rows, path: Path, tol: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for s in summary:
        runs = [r for r in rows if r["setting"] == s["setting"] and r["success"]]
        color = "tab:red" if s["setting"].startswith("fast") else "tab:blue"
        ax.scatter(
            [r["regrasp_time_s"] for r in runs],
            [abs(r["error_m"]) * 1e3 for r in runs],
            s=4,
            alpha=0.15,
            color=color,
        )
    xs = [s["regrasp_time_s"]["p50"] for s in summary]
    ys = [(s["abs_error_m"]["p95"] or math.nan) * 1e3 for s in summary]
    for s, x, y in zip(summary, xs, ys, strict=True):
        if x is None:
            continue
        color = "tab:red" if s["setting"].startswith("fast") else "tab:blue"
        ax.scatter([x], [y], s=60, color=color, edgecolor="k", marker="o" if s["on_front"] else "s")
        ax.annotate(
            f"{s['setting']} ({s['success_rate']:.0%})",
            (x, y),
            fontsize=7,
            xytext=(4, 3),
            textcoords="offset points",
        )
    front = sorted((x, y) for s, x, y in zip(summary, xs, ys, strict=True) if s["on_front"])
    if front:
        ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=1, label="Pareto front")
    ax.axhline(tol * 1e3, color="gray", lw=0.8, ls=":", label="goal tolerance")
    ax.set_xscale("log")
    ax.set_xlabel("regrasp time, s (p50 of the successes; dots: runs)")
    ax.set_ylabel("|final error|, mm (p95 of the runs; dots: runs)")
    ax.set_title("Regrasp time against final error: paper mode and fast mode over lambda")
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())

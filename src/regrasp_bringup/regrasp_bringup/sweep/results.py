"""results.csv (one row per run and controller) and summary.json (per controller: n, success rate,
error and regrasp-time percentiles, drops, failures by reason)."""

from __future__ import annotations

import csv
import json
import math
from collections import Counter
from pathlib import Path

# Columns first in results.csv (the rest follow in the rows' order).
LEAD_COLUMNS = (
    "index",
    "controller",
    "success",
    "error_m",
    "dropped",
    "failure",
    "y0",
    "y_goal",
    "mass",
    "mu",
    "nu",
    "noise_y",
    "camera_rate",
    "latency",
    "seed",
    "at_rest",
    "regrasp_time_s",
    "time_limit_s",
    "time_ratio",
    "outcome",
    "reason",
    "wall_s",
)


def percentiles(values) -> dict:
    """p50, p95 and max of the finite values (None each when there are none), nearest-rank."""
    v = sorted(x for x in values if x is not None and math.isfinite(x))
    if not v:
        return {"p50": None, "p95": None, "max": None}

    def rank(p):
        return v[min(len(v) - 1, max(0, math.ceil(p * len(v)) - 1))]

    return {"p50": rank(0.50), "p95": rank(0.95), "max": v[-1]}


def summarize(rows: list[dict], tolerance_m: float, meta: dict | None = None) -> dict:
    """The summary of a sweep. error_m is over |error| of the runs that ended with a finite
    error."""
    by: dict[str, list[dict]] = {}
    for r in rows:
        by.setdefault(r["controller"], []).append(r)
    controllers = {}
    for name, rs in by.items():
        n = len(rs)
        within = sum(
            1
            for r in rs
            if r["success"] and math.isfinite(r["error_m"]) and abs(r["error_m"]) <= tolerance_m
        )
        within_1mm = sum(
            1
            for r in rs
            if r["success"] and math.isfinite(r["error_m"]) and abs(r["error_m"]) <= 0.001
        )
        controllers[name] = {
            "n": n,
            "success_rate": within / n if n else 0.0,
            "within_1mm_rate": within_1mm / n if n else 0.0,
            "successes": within,
            "error_m": percentiles(abs(r["error_m"]) for r in rs if r["error_m"] is not None),
            "signed_error_m": {"mean": _mean(r["error_m"] for r in rs)},
            "regrasp_time_s": percentiles(r["regrasp_time_s"] for r in rs if r["success"]),
            # regrasp time over the time limit of its distance and direction (core/time_limit.py)
            "time_ratio": percentiles(r.get("time_ratio") for r in rs if r["success"]),
            "dropped": sum(1 for r in rs if r["dropped"]),
            "failures": dict(sorted(Counter(r["failure"] for r in rs if r["failure"]).items())),
        }
        controllers[name].update(_recovery_summary(rs, tolerance_m))
    out = {
        "tolerance_m": tolerance_m,
        "n_draws": len({r["index"] for r in rows}),
        "controllers": controllers,
    }
    out.update(meta or {})
    return out


def _recovery_summary(rs: list[dict], tolerance_m: float) -> dict:
    """Tosses per run, runs that ended off goal with tosses left, and how often the nu/m estimate
    after the first slide was within 10 % of the truth (of all runs, and of those with a slide)."""
    if not any("tosses" in r for r in rs):
        return {}
    n = len(rs)
    tosses = Counter(int(r.get("tosses") or 0) for r in rs)
    off_with_left = sum(
        1
        for r in rs
        if not r["success"] and r.get("tosses_left") not in (None, "") and int(r["tosses_left"]) > 0
    )
    out = {
        "tosses": {str(k): v for k, v in sorted(tosses.items())},
        "off_goal_with_tosses_left": off_with_left,
    }
    # the estimates against the plant's truth (its friction profile included: model_runner.py)
    for key, col in (("nu_m_first_slide", "nu_m_first"), ("nu_m", "nu_m"), ("mu_m", "mu_m")):
        estimated = [r for r in rs if _finite(r.get(f"{col}_rel_error"))]
        known = [abs(float(r[f"{col}_rel_error"])) for r in estimated]
        within = sum(1 for e in known if e <= 0.10)
        # what an estimate that echoed the controller's prior would score on the same runs
        priors = [
            abs(float(r[f"{col}_prior"]) / float(r[f"{col}_true"]) - 1.0)
            for r in estimated
            if _finite(r.get(f"{col}_prior")) and _finite(r.get(f"{col}_true"))
        ]
        out[key] = {
            "prior_within_10pct_of_estimated": (
                sum(1 for e in priors if e <= 0.10) / len(priors) if priors else None
            ),
            "runs_with_estimate": len(known),
            "estimated_of_all_runs": len(known) / n if n else 0.0,
            "within_10pct": within,
            "within_10pct_of_all_runs": within / n if n else 0.0,
            "within_10pct_of_estimated": within / len(known) if known else None,
            "abs_rel_error": percentiles(known),
        }
    return out


def _finite(x) -> bool:
    """A number (a CSV cell or a row's value) that is finite; None and '' are not."""
    try:
        return x not in (None, "") and math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def _mean(values):
    v = [x for x in values if x is not None and math.isfinite(x)]
    return sum(v) / len(v) if v else None


def _json_safe(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    return x


def write_csv(rows: list[dict], path: Path) -> None:
    cols = list(LEAD_COLUMNS)
    for r in rows:
        cols += [k for k in r if k not in cols]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(
                {k: ("" if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()}
            )


def write_summary(summary: dict, path: Path) -> None:
    path.write_text(json.dumps(_json_safe(summary), indent=2) + "\n")


def read_csv(path: Path) -> list[dict]:
    """The rows back, with the numeric and boolean columns typed again."""
    out = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for k in ("success", "dropped", "at_rest"):
                r[k] = r[k] == "True"
            for k in (
                "error_m",
                "y0",
                "y_goal",
                "mass",
                "mu",
                "nu",
                "noise_y",
                "camera_rate",
                "latency",
                "regrasp_time_s",
                "wall_s",
            ):
                r[k] = float(r[k]) if r[k] != "" else math.nan
            r["index"] = int(r["index"])
            out.append(r)
    return out


def one_line(summary: dict) -> str:
    parts = []
    for name, c in summary["controllers"].items():
        e = c["error_m"]["p95"]
        parts.append(
            f"{name}: {c['success_rate'] * 100:.1f}% within {summary['tolerance_m'] * 1e3:g} mm "
            f"(p95 |error| {e * 1e3:.2f} mm, dropped {c['dropped']})"
            if e is not None
            else f"{name}: {c['success_rate'] * 100:.1f}% "
            f"(no finite errors, dropped {c['dropped']})"
        )
    return "; ".join(parts)


__all__ = [
    "summarize",
    "percentiles",
    "write_csv",
    "write_summary",
    "read_csv",
    "one_line",
    "LEAD_COLUMNS",
]

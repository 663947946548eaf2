"""`regrasp sweep` on the 1-D plant: draws, rows per run and controller, summary schema, plots,
bad arguments, and the project's controller against the paper's on the same draws."""

import csv
import json
import math
import os
import subprocess
import sys

import pytest

from regrasp_bringup.sweep.draws import Mismatch, draw_runs, parse_mismatch
from regrasp_bringup.sweep.results import percentiles, summarize
from regrasp_bringup.sweep.workers import Job, run_draws
from regrasp_common.config import ConfigError, load_config
from regrasp_common.variants import VARIANTS

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")

CONFIG = os.path.join(CONFIG_DIR, "sim_paper.yaml")
CFG = load_config(CONFIG)


def sweep(tmp_path, *args, timeout=240):
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "regrasp_bringup.cli",
            "sweep",
            "--config",
            CONFIG,
            "--out",
            str(tmp_path / "out"),
            *args,
        ],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_parse_mismatch_and_refusals():
    assert parse_mismatch("mass=0.3,mu=0.2,nu=0.1") == Mismatch(mass=0.3, mu=0.2, nu=0.1)
    assert parse_mismatch("") == Mismatch()
    for bad, word in (
        ("mas=0.3", "mas"),
        ("mass=x", "not a number"),
        ("mass=1.5", "mass"),
        ("mu", "KEY=VALUE"),
    ):
        with pytest.raises(ConfigError, match=word):
            parse_mismatch(bad)


def test_draws_are_reproducible_inside_the_bar_and_within_the_mismatch():
    mm = Mismatch(mass=0.3, mu=0.2, nu=0.2)
    a = draw_runs(CFG, 200, 7, mm, 0.0005, 200.0, 0.0)
    assert a == draw_runs(CFG, 200, 7, mm, 0.0005, 200.0, 0.0)
    assert a != draw_runs(CFG, 200, 8, mm, 0.0005, 200.0, 0.0)
    L = CFG.bar.length
    for d in a:
        assert 0.0 < d.y0 < L and 0.0 < d.y_goal < L
        assert abs(d.mass / CFG.bar.mass - 1.0) <= 0.3 + 1e-12
        assert abs(d.mu / CFG.friction.mu - 1.0) <= 0.2 + 1e-12
        assert d.nu <= d.mu
    # the draws span the mismatch, not just its centre
    assert (
        max(d.mass for d in a) > 1.25 * CFG.bar.mass
        and min(d.mass for d in a) < 0.75 * CFG.bar.mass
    )
    assert {d.y_goal > d.y0 for d in a} == {True, False}  # tosses and downward slides both


def test_percentiles_nearest_rank():
    p = percentiles([float(i) for i in range(1, 101)] + [math.nan])
    assert p == {"p50": 50.0, "p95": 95.0, "max": 100.0}
    assert percentiles([]) == {"p50": None, "p95": None, "max": None}


def test_sweep_writes_rows_summary_and_plots(tmp_path):
    p = sweep(
        tmp_path,
        "--n",
        "6",
        "--seed",
        "2",
        "--mismatch",
        "mass=0.3,mu=0.2,nu=0.2",
        "--noise-y",
        "0.0005",
        "--camera-rate",
        "200",
        "--workers",
        "2",
    )
    assert p.returncode == 0, p.stderr
    assert p.stdout.count("\n") == 1 and "regrasp:" in p.stdout
    assert "6/6" in p.stderr  # the progress line (tqdm)
    out = tmp_path / "out"
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6 * len(VARIANTS)  # every variant by default
    assert {(int(r["index"]), r["controller"]) for r in rows} == {
        (i, c) for i in range(6) for c in VARIANTS
    }
    assert {"regrasp", "paper", "paper_fixed", "paper_fixed_dlqr", "open_loop"} == set(VARIANTS)
    for i in range(6):  # every controller ran on the same draw
        same = [r for r in rows if int(r["index"]) == i]
        assert (
            len({(r["y0"], r["y_goal"], r["mass"], r["mu"], r["nu"], r["seed"]) for r in same}) == 1
        )
    s = json.loads((out / "summary.json").read_text())
    assert s["tolerance_m"] == 0.002
    assert set(s["controllers"]) == set(VARIANTS)
    for name, c in s["controllers"].items():
        assert c["n"] == 6
        assert 0.0 <= c["success_rate"] <= 1.0
        for key in ("error_m", "regrasp_time_s"):
            assert set(c[key]) >= {"p50", "p95", "max"}
        assert isinstance(c["dropped"], int) and isinstance(c["failures"], dict)
        ok = sum(1 for r in rows if r["controller"] == name and r["success"] == "True")
        assert c["success_rate"] == pytest.approx(ok / 6)
        assert sum(c["failures"].values()) == 6 - ok
    for fig in ("error_vs_start_goal.png", "error_distribution.png"):
        assert (out / "plots" / fig).stat().st_size > 5000


@pytest.mark.parametrize(
    "args,word",
    [
        (["--n", "0"], "--n"),
        (["--n", "3", "--mismatch", "mass=2"], "mass"),
        (["--n", "3", "--noise-y", "-1"], "--noise-y"),
        (["--n", "3", "--camera-rate", "0"], "--camera-rate"),
        (["--n", "3", "--controllers", "regrasp,bogus"], "--controllers"),
        (["--n", "3", "--workers", "0"], "--workers"),
        (["--n", "3", "--set", "bar.mass=-1"], "bar.mass"),
        (["--n", "x"], "invalid int"),
    ],
)
def test_bad_arguments_exit_2_before_running(tmp_path, args, word):
    p = sweep(tmp_path, *args, timeout=60)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert word in p.stderr
    assert not (tmp_path / "out" / "results.csv").exists()


def test_min_success_gives_exit_1(tmp_path):
    p = sweep(
        tmp_path,
        "--n",
        "4",
        "--controllers",
        "paper",
        "--noise-y",
        "0.0005",
        "--no-plots",
        "--min-success",
        "1.0",
        "--quiet",
    )
    assert p.returncode == 1, (p.stdout, p.stderr)
    assert (tmp_path / "out" / "summary.json").exists()


def test_regrasp_beats_paper_on_the_same_draws():
    """Mass and friction errors, a 200 Hz camera with 0.5 mm noise: the paper's algorithm as written
    fails (its eq. (9) drops the bar in the toss; its |y_dot| <= eps catch misses at 200 Hz), ours
    holds."""
    draws = draw_runs(CFG, 12, 11, Mismatch(mass=0.3, mu=0.2, nu=0.2), 0.0005, 200.0, 0.0)
    rows = run_draws(
        Job(config_path=CONFIG, controllers=("regrasp", "paper")), draws, workers=1, progress=False
    )
    s = summarize(rows, 0.002)["controllers"]
    assert s["regrasp"]["success_rate"] >= 10 / 12
    assert s["regrasp"]["success_rate"] > s["paper"]["success_rate"] + 0.5
    assert s["regrasp"]["dropped"] == 0
    assert s["regrasp"]["error_m"]["p95"] < s["paper"]["error_m"]["p95"]

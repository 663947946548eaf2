"""Headline claims on a small campaign, with thresholds that can fail: on the hardware experiment as
that hardware would behave (config/manipulator_h_real.yaml, every imperfection on, +-30 % mass,
+-20 % mu and nu), the project's controller beats the paper's on the same draws, and the paper as
printed drops the bar in its tosses."""

import os

from regrasp_bringup.sweep.draws import Mismatch, draw_runs
from regrasp_bringup.sweep.results import summarize
from regrasp_bringup.sweep.workers import Job, run_draws
from regrasp_common.config import load_config

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")

CONFIG = os.path.join(CONFIG_DIR, "manipulator_h_real.yaml")
N = 12


def test_regrasp_beats_the_paper_on_realistic_parts():
    cfg = load_config(CONFIG)
    draws = draw_runs(
        cfg, N, 12, Mismatch(mass=0.3, mu=0.2, nu=0.2), cfg.plant.camera_noise, 60.0, 0.03
    )
    job = Job(config_path=CONFIG, controllers=("regrasp", "paper", "paper_fixed", "open_loop"))
    rows = run_draws(job, draws, workers=1, progress=False)
    s = summarize(rows, 0.002)["controllers"]
    tosses = sum(1 for d in draws if d.y_goal > d.y0)
    assert tosses >= 3
    assert s["paper"]["success_rate"] == 0.0
    assert s["paper"]["dropped"] >= tosses  # the sign slip of eq. (9): every toss
    assert s["regrasp"]["dropped"] < s["paper"]["dropped"]
    assert s["regrasp"]["successes"] >= HEADLINE_MIN
    assert s["regrasp"]["successes"] >= s["paper_fixed"]["successes"] + 2


# 12 of 12 with docs/evaluation.md's changes 7-18 (7 of 12 before 14-18, 2 of 12 without the
# late-arm changes 7-10): one of slack below that.
HEADLINE_MIN = 11

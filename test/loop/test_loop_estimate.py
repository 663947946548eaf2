"""The online nu/m estimate judged on a bar the controller does not know (issue #30): the
simulator runs a bar 25 % heavier than the config's, the supervisor is told the config's mass (its
prior nu/m is then 25 % high), and the estimate must land on the simulated bar's nu/m, not on the
prior. config/sim_paper.yaml has no friction profile along the bar: the truth is nu / m itself."""

from __future__ import annotations

import os

import pytest

from regrasp_bringup.session import RegraspSession
from regrasp_common.config import load_config

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIM_PAPER = os.path.join(REPO, "config", "sim_paper.yaml")
HEAVIER = 1.25


@pytest.mark.slow
@pytest.mark.sim
def test_the_estimate_finds_a_bar_heavier_than_the_controller_is_told():
    cfg = load_config(SIM_PAPER)
    assert not cfg.realism.bar_friction_profile, "the truth below assumes uniform friction"
    mass = cfg.bar.mass * HEAVIER
    prior = cfg.friction.nu / cfg.bar.mass
    truth = cfg.friction.nu / mass
    with RegraspSession(SIM_PAPER, overrides={"sim": {"bar.mass": mass}}) as s:
        r = s.regrasp(0.05, 0.2)
    assert r.success and not r.dropped, r.reason
    est = r.estimate["nu_over_m"]["value"]
    assert est is not None, f"no nu/m estimate: {r.estimate}"
    assert abs(est / truth - 1.0) < 0.10, f"nu/m {est:.3f} 1/kg, the bar's {truth:.3f}"
    # an estimate that only echoed the controller's prior would be 25 % off the truth
    assert abs(est / prior - 1.0) > 0.10, f"nu/m {est:.3f} 1/kg is the prior {prior:.3f}"

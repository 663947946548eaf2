"""The state machine's transition table (core/transitions.py): what it allows, that the state
machine refuses what it does not (into the safe hold), that the variants and modes on the 1-D
plant take only declared transitions, and that docs/control.md draws this table."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from regrasp_testing.measurements import meas, place_in

from regrasp_bringup.model_runner import run_regrasp
from regrasp_common.config import load_config, with_overrides
from regrasp_common.variants import PRESETS
from regrasp_control.core import transitions as tt
from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.messages import Phase
from regrasp_control.core.state_machine import RegraspController

ROOT = Path(__file__).resolve().parents[2]
PAPER = load_config(ROOT / "config" / "sim_paper.yaml")


def test_the_rules_are_one_per_pair_and_abort_follows_every_live_phase():
    pairs = [(r.source, r.target) for r in tt.RULES]
    assert len(pairs) == len(set(pairs))
    for phase in Phase:
        r = tt.rule(phase, Phase.ABORT)
        assert (r is None) == (phase in (Phase.DONE, Phase.ABORT)), phase
    assert tt.rule(Phase.IDLE, Phase.CATCH) is None
    assert tt.allowed(Phase.SLIDE, Phase.HOLD, same_period=True)
    assert tt.allowed(Phase.HOLD, Phase.SLIDE, same_period=False)
    assert not tt.allowed(Phase.HOLD, Phase.SLIDE, same_period=True)
    assert not any(r.target == Phase.IDLE for r in tt.RULES)  # a new goal resets, no transition


def test_an_undeclared_transition_ends_in_the_safe_hold():
    c = RegraspController(ControllerParams.from_config(PAPER), "regrasp")
    c.start(0.2)
    c.step(meas(0.0, y=0.05))
    assert c.phase == Phase.IMPULSE and not c.undeclared
    place_in(c, 0.0, Phase.FREE_FLIGHT)
    c.go(0.01, Phase.DONE, "a bug's shortcut")
    assert c.phase == Phase.ABORT and c.outcome is not None and not c.outcome.success
    assert "undeclared transition FREE_FLIGHT -> DONE" in c.outcome.reason
    assert [(t.source, t.target) for t in c.undeclared] == [(Phase.FREE_FLIGHT, Phase.DONE)]
    cmd = c.step(meas(0.02, y=0.05))
    assert cmd.phase == Phase.ABORT and cmd.normal_force > 0.0  # the bar stays clamped


def test_a_second_transition_in_one_period_needs_its_rule():
    c = RegraspController(ControllerParams.from_config(PAPER), "regrasp")
    c.start(0.2)
    c.step(meas(0.0, y=0.05))  # IDLE -> IMPULSE at t = 0
    c.go(0.0, Phase.ENERGY_PUMPING, "impulse done at once")  # not a same-period rule
    assert c.phase == Phase.ABORT and "in the period it was entered" in c.outcome.reason


CONFIGS = {
    "sim_paper": PAPER,
    "manipulator_h_real": load_config(ROOT / "config" / "manipulator_h_real.yaml"),
    "sim_franka": load_config(ROOT / "config" / "sim_franka.yaml"),
    "fast": with_overrides(PAPER, {"controller.mode": "fast"}),
}


@pytest.mark.parametrize("name", list(CONFIGS))
def test_the_variants_take_only_declared_transitions(name):
    """Each variant (fast mode: those that run it) on draws of start, goal, mass and toss error:
    no transition outside the table, and the chains within one period are the table's."""
    cfg = CONFIGS[name]
    rng = random.Random(name)
    controllers = ("regrasp", "open_loop") if name == "fast" else tuple(PRESETS)
    seen = set()
    for k in range(8):
        y0, yd = rng.uniform(0.03, 0.32), rng.uniform(0.06, 0.33)
        over = {"mass": cfg.bar.mass * rng.uniform(0.7, 1.3), "toss_scale": rng.uniform(0.7, 1.2)}
        for c in controllers:
            r = run_regrasp(cfg, y0, yd, controller=c, seed=k, record=False, plant_overrides=over)
            assert not r.undeclared, (c, y0, yd, r.undeclared)
            seen.update((t["from"], t["to"]) for t in r.transitions)
    assert len(seen) >= 6, seen  # the draws did exercise the table


def test_fast_mode_from_a_start_on_the_goal_holds_at_once():
    """A downward goal within the accept bound of the start: the fast mode's slide holds from
    IDLE (two draws of model_fast's 1000 refused it before the table had the rule)."""
    r = run_regrasp(
        CONFIGS["fast"], 0.22256951343980386, 0.2225094067306164, seed=442, record=False
    )
    assert not r.undeclared, r.undeclared
    assert ("IDLE", "HOLD") in {(t["from"], t["to"]) for t in r.transitions}


def test_docs_control_draws_this_table():
    text = (ROOT / "docs" / "control.md").read_text()
    start = text.index(tt.DOC_BEGIN) + len(tt.DOC_BEGIN) + 1
    end = text.index(tt.DOC_END)
    assert text[start:end] == tt.document(), (
        "docs/control.md's transition block is not the table's: paste "
        "`python -m regrasp_control.core.transitions` between its markers"
    )

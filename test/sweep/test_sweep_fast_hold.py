"""The fast mode's hold: on an arm that answers late its brake brings the gripper to rest rather
than limit-cycling against the arm's lag (the regrasp then never ended); a stop outside the accept
bound slides again, fast, instead of the slow cLQR approach."""

from __future__ import annotations

import pytest
from regrasp_testing.fast_campaign import FAST, LATE_ARM, run_campaign_draw


@pytest.mark.parametrize("index", [2, 11])
def test_the_fast_hold_brings_a_late_arm_to_rest(index):
    # Draws 2 and 11 of `regrasp sweep --config config/sim_paper.yaml --seed 1 --n 200` with the
    # campaign's camera (0.5 mm, 200 Hz, 10 ms) and LATE_ARM: the hold's two-period brake swung
    # the gripper between about +-0.8 m/s, so the hold never saw it at rest.
    r = run_campaign_draw(LATE_ARM, index)
    assert r.outcome_phase == "DONE", r.reason
    assert r.success and abs(r.error) <= 0.002 and not r.dropped, r.reason


@pytest.mark.parametrize("index", [3, 90])
def test_a_fast_stop_above_the_goal_slides_again_fast(index):
    # Draws 3 and 90 of the campaign's 1-D draws (ideal arm): the first fast slide stopped 2.8
    # and 4.5 mm above the goal, outside the accept bound. A second fast slide lands within the
    # tolerance in about a time limit; the cLQR final approach took several.
    r = run_campaign_draw(FAST, index)
    assert r.success and abs(r.error) <= 0.002, r.reason
    reasons = [t["reason"] for t in r.transitions]
    assert any("above the goal; fast slide" in x for x in reasons), reasons
    assert r.regrasp_time / r.time_limit <= 2.0, r.regrasp_time / r.time_limit

"""The fast mode's catch at the bar's bottom end: on an arm that answers late, a toss that rises too
far is caught while it can still be stopped, not at the end margin (where an open-loop toss on the
Manipulator-H-like arm profile left the jaws)."""

from __future__ import annotations

import math

import pytest
from regrasp_testing.fast_campaign import LATE_ARM, run_campaign_draw

from regrasp_control.core.fast_plan import stop_distance


def test_stop_distance_over_stages():
    assert stop_distance(2.0, [(math.inf, 4.0)]) == pytest.approx(0.5)
    # 0.1 s coasting at 2 m/s, then 4 m/s^2
    assert stop_distance(2.0, [(0.1, 0.0), (math.inf, 4.0)]) == pytest.approx(0.2 + 0.5)
    # accelerating for 0.1 s (to 3 m/s), then braking
    assert stop_distance(2.0, [(0.1, -10.0), (math.inf, 9.0)]) == pytest.approx(0.25 + 0.5)
    # stops inside the first stage
    assert stop_distance(1.0, [(1.0, 10.0), (math.inf, 1.0)]) == pytest.approx(0.05)
    assert stop_distance(1.0, [(math.inf, 0.0)]) == math.inf
    assert stop_distance(0.0, [(0.1, -1.0), (math.inf, 1.0)]) == pytest.approx(0.005 + 0.005)


@pytest.mark.parametrize("index", [7, 55])
def test_an_open_loop_fast_toss_on_a_late_arm_is_caught_before_the_bars_end(index):
    # Draws 7 and 55 of `regrasp sweep --config config/sim_paper.yaml --seed 1 --n 200` with the
    # campaign's camera (0.5 mm, 200 Hz, 10 ms) and LATE_ARM: the open loop's toss rose past the
    # goal and the end-margin catch came too late to stop it (22.7 and 25.4 mm past the end).
    r = run_campaign_draw(LATE_ARM, index, "open_loop")
    assert not r.dropped, r.reason

"""Recovery end to end in the simulator, the tracker the only source of y, judged on the
simulator's ground truth: a toss that falls short (`--inject toss_scale=0.7`) is tossed again and
ends on the goal, a goal beyond one toss of a Franka-like arm takes two, and a camera that loses a
fifth of its frames still regrasps. Slow: one demo each, two at a time
(regrasp_testing.demo_pool)."""

from __future__ import annotations

import os

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOLERANCE = 0.002
# Each test's demo (regrasp_testing.demo_pool runs the selected ones two at a time).
CASES = {
    "test_a_short_toss_is_tossed_again_to_the_goal": ["--inject", "toss_scale=0.7"],
    "test_a_franka_like_arm_needs_two_tosses": [
        "--config",
        os.path.join(REPO, "config", "sim_franka.yaml"),
    ],
    "test_a_fifth_of_the_frames_lost_still_regrasps": ["--inject", "frame_drop=0.2"],
}


@pytest.fixture(scope="module")
def demos(request, tmp_path_factory):
    from regrasp_testing.demo_pool import DemoPool, selected

    keys = selected(request, lambda item: item.name if item.name in CASES else None)
    pool = DemoPool(
        {k: ["--no-record", *CASES[k]] for k in keys}, tmp_path_factory.mktemp("recovery"), 900
    )
    try:
        yield pool
    finally:
        pool.close()


@pytest.fixture
def summary(demos, request) -> dict:
    """The summary.json of this test's demo (CASES)."""
    run = demos.result(request.node.name)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-3000:]
    assert run.summary is not None
    return run.summary


def assert_on_goal(s):
    assert s["success"] is True and s["dropped"] is False, s.get("reason")
    assert abs(s["error_m"]) <= TOLERANCE


@pytest.mark.slow
def test_a_short_toss_is_tossed_again_to_the_goal(summary):
    assert_on_goal(summary)
    tosses = summary["tosses"]
    assert len(tosses) == 2
    assert tosses[0]["y_caught"] < summary["y_goal"] - TOLERANCE  # the first catch: below the goal
    assert tosses[1]["y_caught"] > summary["y_goal"]
    est = summary["estimate"]["nu_over_m"]
    assert est["value"] is not None and abs(est["relative_error"]) < 0.1


@pytest.mark.slow
def test_a_franka_like_arm_needs_two_tosses(summary):
    assert_on_goal(summary)
    assert len(summary["tosses"]) == 2
    assert "2 tosses" in summary["phases"][1]["reason"]


@pytest.mark.slow
def test_a_fifth_of_the_frames_lost_still_regrasps(summary):
    assert_on_goal(summary)

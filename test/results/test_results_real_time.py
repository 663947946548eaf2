"""The real-time producer's verdict per run: issue #26's targets, all of them, from the run's own
summary figures."""

from regrasp_bringup.result_producers_real_time import RUNS, _real_time_table, meets_targets

GOOD = {
    "success": True,
    "real_time_factor": 0.99,
    "graph_latency_p99_ms": 7.0,
    "control_period_p50_ms": 5.0,
    "layout": "composed",
    "control_rate_hz": 200.0,
}


def test_a_run_meets_the_targets_only_with_every_figure_within_them():
    assert meets_targets(GOOD)
    for key, bad in (
        ("success", False),
        ("real_time_factor", 0.96),
        ("real_time_factor", None),
        ("graph_latency_p99_ms", 10.5),
        ("graph_latency_p99_ms", None),
        ("control_period_p50_ms", 8.5),
    ):
        assert not meets_targets({**GOOD, key: bad}), key


def test_the_table_counts_the_runs_that_meet_them():
    rows = {"paper": GOOD, "iiwa": {**GOOD, "real_time_factor": 0.9}}
    table = _real_time_table({"rows": rows})
    assert table.count("| met |") == 1 and table.count("| missed |") == 1
    assert "1 of 2 runs meet every target" in table
    assert {"paper", "downward", "iiwa", "emulated_gripper", "paper_5"} <= set(RUNS)

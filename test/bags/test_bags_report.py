"""reporting on synthetic run bags: summary values, robustness to missing topics, plots."""

from __future__ import annotations

import json

import pytest
from regrasp_testing.bags_synthetic import F_MAX, PHASES, T0, Y0, Y_END, Y_GOAL, write_run_bag

from regrasp_bringup import reporting


def test_summary_of_a_successful_sim_run(tmp_path):
    info = write_run_bag(tmp_path / "bag")
    s = reporting.write_report(tmp_path / "bag", tmp_path / "out", tolerance_m=0.002)
    assert s["y_source"] == "ground_truth"
    assert s["y0"] == pytest.approx(Y0, abs=1e-9)
    assert s["y_final"] == pytest.approx(Y_END, abs=1e-6)
    assert s["y_goal"] == pytest.approx(Y_GOAL)
    assert s["error_m"] == pytest.approx(abs(Y_END - Y_GOAL), abs=1e-6)
    assert s["success"] is True and s["dropped"] is False
    assert s["final_phase"] == "DONE"
    assert s["t0_s"] == pytest.approx(T0)
    # First non-idle phase (IMPULSE at 0.2 s) to DONE (1.5 s).
    assert s["regrasp_time_s"] == pytest.approx(1.3, abs=1e-6)
    assert s["max_normal_force_n"] == pytest.approx(info["f_max"])
    assert s["max_normal_force_n"] <= F_MAX and s["max_normal_force_n"] > 0.99 * F_MAX
    assert s["max_applied_normal_force_n"] == pytest.approx(12.0)
    assert [p["name"] for p in s["phases"]] == [p[1] for p in PHASES]
    for got, (_, _, start, _end) in zip(s["phases"], PHASES, strict=True):
        assert got["start_s"] == pytest.approx(start, abs=1e-6)
    assert s["phases"][-1]["end_s"] == pytest.approx(PHASES[-1][3] - 0.005, abs=1e-6)
    # The tracker is 0.2 mm noisy around the truth (its stamp is the image time).
    assert 1e-4 < s["tracking_error_rms_m"] < 4e-4
    assert s["counts"]["/regrasp/status"] == info["n"]
    # Timing over the regrasp (steps 40..300): 3 late steps of 2 missed periods each, a stale
    # object state every 50th step, the latency chain carried in the force commands.
    tm = s["timing"]
    assert tm["control_steps"] == 261
    assert tm["control_period_p50_ms"] == pytest.approx(5.0, abs=1e-6)
    assert tm["missed_periods"] == 6
    assert tm["stale_object_states"] == 6
    assert tm["graph_latency_p50_ms"] == pytest.approx(2.5, abs=0.51)
    assert tm["graph_latency_max_ms"] == pytest.approx(3.0, abs=1e-3)
    assert tm["graph_latency_p99_ms"] == pytest.approx(3.0, abs=1e-3)
    assert tm["exposure_to_command_p99_ms"] == pytest.approx(3.4, abs=1e-3)
    on_disk = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert on_disk == json.loads(json.dumps(s))
    for name in reporting.PLOT_FILES:
        png = tmp_path / "out" / "plots" / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


def test_tight_tolerance_fails_the_same_run(tmp_path):
    write_run_bag(tmp_path / "bag", storage="sqlite3")
    s = reporting.summarize_bag(tmp_path / "bag", tolerance_m=0.001)
    assert s["error_m"] > 0.001 and s["success"] is False


def test_hardware_bag_without_ground_truth_uses_the_tracker(tmp_path):
    write_run_bag(tmp_path / "bag", ground_truth=False)
    s = reporting.write_report(tmp_path / "bag", tmp_path / "out")
    assert s["y_source"] == "tracker"
    assert s["y_final"] == pytest.approx(Y_END, abs=1e-3)  # tracker noise 0.2 mm
    assert s["dropped"] is False and s["tracking_error_rms_m"] is None
    assert (tmp_path / "out" / "plots" / "y.png").exists()


def test_dropped_bar_is_a_failure(tmp_path):
    write_run_bag(tmp_path / "bag", drop_at=0.75)
    s = reporting.summarize_bag(tmp_path / "bag")
    assert s["dropped"] is True and s["success"] is False


def test_abort_on_drop_without_ground_truth(tmp_path):
    write_run_bag(tmp_path / "bag", ground_truth=False, abort_reason="bar dropped: tracker lost it")
    s = reporting.summarize_bag(tmp_path / "bag")
    assert s["final_phase"] == "ABORT" and s["dropped"] is True and s["success"] is False
    assert s["regrasp_time_s"] is None


def test_bag_without_run_topics_still_reports(tmp_path):
    from regrasp_bringup.bags import BagWriter, regrasp_typestore

    ts = regrasp_typestore()
    with BagWriter(tmp_path / "bag") as w:
        w.add_topic("/chatter", "std_msgs/msg/String")
        m = ts.types["std_msgs/msg/String"](data="hi")
        w.write("/chatter", 5, ts.serialize_cdr(m, m.__msgtype__))
    s = reporting.write_report(tmp_path / "bag", tmp_path / "out")
    assert s["success"] is False and s["y_final"] is None and s["phases"] == []
    assert s["counts"] == {"/chatter": 1}
    assert len(list((tmp_path / "out" / "plots").glob("*.png"))) == len(reporting.PLOT_FILES)


def test_bad_tolerance_is_refused(tmp_path):
    from regrasp_common.config import ConfigError

    with pytest.raises(ConfigError, match="tolerance_m = -1"):
        reporting.summarize(reporting.RunSeries(), tolerance_m=-1.0)

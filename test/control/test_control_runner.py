"""The controller on the 1-D plant: reproduction of the paper's simulation (Section 5) and
variants."""

import dataclasses
import json
import os
import subprocess
import sys

import pytest

from regrasp_bringup.model_runner import SensorModel, run_regrasp
from regrasp_common.config import load_config, with_overrides
from regrasp_control.core.state_machine import PRESETS

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")

CFG = load_config(os.path.join(CONFIG_DIR, "sim_paper.yaml"))
# The paper's timing: release when E is within 3.5e-8 of the initial gap (the law converges only
# asymptotically), and the paper's simulation, which fed its controller the state every 1 ms (the
# file's camera is the simulator's 200 Hz one); every other value is the file's (impulse 1 ms,
# braking 100 m/s^2, f_min 0.115 N).
PAPER_TIMING = with_overrides(CFG, {"energy.release_tolerance": 3.5e-8, "camera.rate": 1000.0})
# The paper's algorithm with eq. (9)'s sign fixed (as printed the bar slides out in the toss).
PAPER_FIXED = dataclasses.replace(
    PRESETS["paper"], hold_force_as_printed=False, hold_safety_factor=None
)


@pytest.fixture(scope="module")
def paper_run():
    return run_regrasp(PAPER_TIMING, controller=PAPER_FIXED)


def test_paper_reproduction_event_times(paper_run):
    r = paper_run
    assert r.phase_time("RELEASE_BRAKE") == pytest.approx(0.91, abs=0.02)
    assert r.phase_time("CATCH") == pytest.approx(1.12, abs=0.02)
    assert r.phase_time("SLIDE") == pytest.approx(1.32, abs=0.02)
    # "did not fully reach y'_d due to friction loss": caught below 0.3
    catch = next(tr for tr in r.transitions if tr["to"] == "CATCH")
    i = r.t.index(next(t for t in r.t if t >= catch["t"]))
    assert 0.24 < r.y[i] < 0.29


def test_paper_reproduction_ends_at_goal_with_sound_forces(paper_run):
    r = paper_run
    assert r.at_rest and not r.dropped
    assert abs(r.error) < 0.5e-3
    assert min(r.f_n) >= 0.0 and r.min_normal_force >= 0.0
    assert r.friction_max_positive_work <= 0.0 and r.friction_work < 0.0


def test_regrasp_variant_on_reference_config():
    r = run_regrasp(CFG, controller="regrasp")
    assert r.success and r.outcome_phase == "DONE"
    assert abs(r.error) < 0.5e-3 and r.at_rest
    assert r.min_normal_force >= 0.0 and r.friction_max_positive_work <= 0.0
    assert r.max_gripper_rise < 0.8  # the demo's toss stays within the arm's reach
    names = [p["phase"] for p in r.phases]
    assert names[:6] == [
        "IDLE",
        "IMPULSE",
        "ENERGY_PUMPING",
        "RELEASE_BRAKE",
        "FREE_FLIGHT",
        "CATCH",
    ]
    # the cLQR slide and its hold, then at most a pulse or two of the stepped approach from above
    slide = names[6:-1]
    assert slide[:2] == ["SLIDE", "HOLD"] and slide == ["SLIDE", "HOLD"] * (len(slide) // 2)
    assert len(slide) <= 6 and names[-1] == "DONE"
    assert all(p["end"] >= p["start"] for p in r.phases)


@pytest.mark.parametrize("controller", ["regrasp", PAPER_FIXED])
def test_downward_case_skips_toss_and_converges(controller):
    r = run_regrasp(CFG, y0=0.3, yd=0.1, controller=controller)
    assert "IMPULSE" not in [p["phase"] for p in r.phases]
    assert r.at_rest and abs(r.error) < 0.5e-3


def test_paper_as_printed_drops_the_bar():
    r = run_regrasp(CFG, controller="paper")
    assert r.dropped and not r.success


def test_band_catch_misses_at_camera_rate_one_sided_catches():
    cam = SensorModel(rate=200.0)
    band = run_regrasp(CFG, controller=PAPER_FIXED, sensor=cam)
    one_sided = run_regrasp(
        CFG, controller=dataclasses.replace(PAPER_FIXED, one_sided_catch=True), sensor=cam
    )
    assert not band.success
    assert one_sided.success


def test_toss_compensation_reaches_goal_near_the_bar_end():
    plain = run_regrasp(CFG, y0=0.02, yd=0.36, controller=PAPER_FIXED)
    ours = run_regrasp(CFG, y0=0.02, yd=0.36, controller="regrasp")
    assert plain.error < -0.01  # uncompensated: caught below the goal
    assert ours.success


def test_open_loop_nominal_succeeds():
    assert run_regrasp(CFG, controller="open_loop").success


def test_noisy_late_camera_with_raised_rest_speed():
    cfg = with_overrides(CFG, {"supervision.rest_speed": 0.05})
    cam = SensorModel(rate=200.0, latency=0.01, noise=0.0005, window=5)
    ok = sum(
        run_regrasp(cfg, controller="regrasp", sensor=cam, seed=s, record=False).success
        for s in range(3)
    )
    assert ok == 3


def test_bad_run_arguments_refused():
    with pytest.raises(ValueError, match="outside the bar"):
        run_regrasp(CFG, yd=0.5)
    with pytest.raises(ValueError, match="plant override"):
        run_regrasp(CFG, plant_overrides={"mas": 0.1})


def test_regrasp_model_command(tmp_path):
    out = tmp_path / "ref"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "regrasp_bringup.cli",
            "model",
            "--config",
            os.path.join(CONFIG_DIR, "sim_paper.yaml"),
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr
    assert p.stdout.count("\n") == 1 and "success" in p.stdout
    s = json.loads((out / "summary.json").read_text())
    for key in ("y0", "y_goal", "y_final", "error_m", "success", "regrasp_time_s", "phases"):
        assert key in s
    assert s["success"] is True and abs(s["error_m"]) < 0.5e-3
    assert all({"phase", "start", "end"} <= set(ph) for ph in s["phases"])
    for fig in ("fig4_height.png", "fig5_energy.png", "fig6_inputs.png"):
        assert (out / "plots" / fig).stat().st_size > 1000


@pytest.mark.parametrize(
    "args,code",
    [
        (["--controller", "paper", "--no-plots"], 1),
        (["--yd", "0.5", "--no-plots"], 2),
        (["--set", "energy.gama=3", "--no-plots"], 2),
        (["--set", "bar.mass=-0.1", "--no-plots"], 2),
    ],
)
def test_regrasp_model_exit_codes(tmp_path, args, code):
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "regrasp_bringup.cli",
            "model",
            "--config",
            os.path.join(CONFIG_DIR, "sim_paper.yaml"),
            "--out",
            str(tmp_path / "o"),
            *args,
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == code, (p.stdout, p.stderr)
    if code == 2:
        assert "bad input" in p.stderr and not (tmp_path / "o" / "summary.json").exists()

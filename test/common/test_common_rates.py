"""The control loop's rate (regrasp_bringup.rates) and the counted reports (throttle.Repeats)."""

from __future__ import annotations

import os

import pytest

from regrasp_bringup.rates import (
    REAL_TIME_CONTROL_RATE_HZ,
    check_control_rate,
    rate_overrides,
    run_rate,
)
from regrasp_common.config import ConfigError, load_config
from regrasp_common.throttle import Repeats

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIM = os.path.join(REPO, "config", "sim_paper.yaml")
CAM60 = os.path.join(REPO, "config", "sim_camera60_latency30.yaml")


def _cfg(path=SIM):
    from regrasp_bringup.rates import RATE_SECTIONS

    return load_config(path, sections=RATE_SECTIONS)


def test_one_rate_sets_the_controllers_rate_and_the_simulators_period_together():
    out = check_control_rate(_cfg(), 250.0)
    assert out.loop.control_rate == 250.0
    assert out.sim.control_period == pytest.approx(0.004)
    assert out.sim.steps_per_period == 4  # physics_dt stays 1 ms: the command is held 4 steps
    assert rate_overrides(125.0) == {"loop.control_rate": 125.0, "sim.control_period": 0.008}


def test_real_time_defaults_to_the_hardware_rate_and_lockstep_keeps_the_configs():
    assert run_rate(SIM, None, real_time=True) == REAL_TIME_CONTROL_RATE_HZ
    assert run_rate(SIM, None, real_time=False) is None
    assert run_rate(SIM, 500.0, real_time=False) == 500.0


def test_a_rate_below_the_cameras_is_refused_naming_both():
    with pytest.raises(ConfigError, match=r"150 Hz is below camera.rate = 200 Hz"):
        check_control_rate(_cfg(), 150.0)
    check_control_rate(_cfg(CAM60), 125.0)  # a 60 Hz camera serves a 125 Hz loop


def test_a_period_that_is_no_whole_number_of_physics_steps_is_refused():
    with pytest.raises(ConfigError, match=r"400 Hz.*whole multiple of sim.physics_dt"):
        check_control_rate(_cfg(), 400.0)


def test_a_period_too_long_for_the_silence_watchdog_is_refused():
    with pytest.raises(ConfigError, match=r"gripper_state_timeout = 0.04 s fewer than 3 periods"):
        check_control_rate(_cfg(CAM60), 60.0, gripper_state_timeout=0.04)


@pytest.mark.parametrize("bad", [0.0, -250.0, float("nan"), float("inf")])
def test_a_rate_that_is_no_positive_number_is_refused(bad):
    with pytest.raises(ConfigError, match="--control-rate"):
        check_control_rate(_cfg(), bad)


def test_repeats_report_once_per_period_with_the_count_since_the_last_report():
    r = Repeats(1.0)
    assert r.count(0.0) and r.since_report == 1
    assert not any(r.count(0.001 * k) for k in range(1, 500))
    assert r.count(1.0) and r.since_report == 500 and r.total == 501


def test_real_time_renders_the_camera_in_a_process_of_its_own_and_lockstep_does_not():
    from regrasp_bringup.graph import node_parameters
    from regrasp_common.sections.sim import Sim

    assert node_parameters("sim", "planar3", None, real_time=True)["sim.render_worker"] is True
    assert "sim.render_worker" not in node_parameters("sim", "planar3", None, real_time=False)
    assert Sim().render_worker is False


def test_the_real_time_factor_counts_the_periods_stepped_not_the_stamps():
    """On the wall clock the stamps jump over the lag the simulator skips: 2 s of wall time in
    which it stepped 1.5 s is a factor of 0.75, whatever the stamps say."""
    import math

    from regrasp_bringup.session import stepped_real_time_factor

    assert stepped_real_time_factor([(10.0, 3.0), (11.0, 3.7), (12.0, 4.5)]) == 0.75
    assert math.isnan(stepped_real_time_factor([(10.0, 3.0)]))
    assert math.isnan(stepped_real_time_factor([]))

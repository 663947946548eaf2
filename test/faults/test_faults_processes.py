"""Node crashes in the multi-process graph: SIGKILL of the tracker's or the arm controller's process
mid-regrasp. The test process is only the action client and the observer (RegraspSession without
nodes); the bar must end in a safe hold as in the in-process tests.
"""

from __future__ import annotations

import os
import signal

import pytest
from regrasp_testing.faults import HELD_FOR_S, SIM_CONFIG, STALE, Y0, Y_GOAL

pytestmark = [pytest.mark.ros, pytest.mark.slow]


@pytest.mark.parametrize(
    "victim, phase, reason",
    [
        ("tracker", "free_flight", STALE),
        ("arm_motion", "energy_pumping", r"no gripper state for .* > gripper_state_timeout"),
    ],
)
def test_process_killed_mid_regrasp(victim, phase, reason):
    import re

    from regrasp_bringup.launcher import Launcher, processes_of
    from regrasp_bringup.session import RegraspSession
    from regrasp_common.config import load_config
    from regrasp_control.core.friction import no_slip_normal_force

    launcher = Launcher(SIM_CONFIG, arm="planar3", grace=3.0)
    launcher.start()
    try:
        with RegraspSession(SIM_CONFIG, nodes=()) as s:
            s.reset(Y0, timeout_s=120.0)
            s.spin_sim(0.02, timeout_s=60.0)
            rf = s.send_goal(Y_GOAL, timeout_s=60.0)
            assert s.spin_until(
                lambda: s.status is not None and s.status.phase_name in (phase, "abort", "done"),
                120.0,
            )
            assert s.status.phase_name == phase
            proc = next(p for p in launcher.processes if p.name == victim)
            os.killpg(proc.pid, signal.SIGKILL)
            assert s.spin_until(rf.done, 120.0), "no Regrasp result after the kill"
            result = rf.result().result
            t_abort = s.sim_time()
            in_jaws = []
            s.client.create_subscription(
                type(s.ground_truth), "/sim/ground_truth", lambda m: in_jaws.append(m.in_jaws), 100
            )
            s.spin_sim(HELD_FOR_S, timeout_s=120.0)
            assert s.sim_time() - t_abort >= HELD_FOR_S - 2e-3
            status, gt = s.status, s.ground_truth
        assert launcher.exited().get(victim) is not None
        assert not result.success and re.search(reason, result.reason), result.reason
        assert status.phase_name == "abort"
        cfg = load_config(SIM_CONFIG)
        holding = no_slip_normal_force(
            cfg.bar.mass, 0.0, cfg.friction.mu, max(cfg.gripper.hold_safety_factor, 1.0)
        )
        assert status.normal_force_cmd >= holding - 1e-9
        assert in_jaws and all(in_jaws) and gt.in_jaws, "the bar left the jaws"
        assert abs(gt.gripper_velocity) <= 0.01
    finally:
        launcher.stop()
    assert not processes_of(launcher.launch_id)

"""The toss releases when the arm cannot speed the gripper up any more (its joint limits bind near
the end of its reach) with E already close to E'_d, instead of riding the arm to the end of it."""
import os

from regrasp_common.config import load_config
from regrasp_control.core.state_machine import ControllerParams, Measurement, Phase, RegraspController

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CFG = load_config(os.path.join(REPO, "config", "sim_paper.yaml"))
P = ControllerParams.from_config(CFG)
DT = P.control_period


def pump_with_a_limited_arm(variant: str, v_cap_fraction: float, steps: int = 3000):
    """The arm follows the commanded acceleration, but its speed saturates at a fraction of the
    release velocity and then sags by 1 mm/s per 10 ms (the arm at its limits)."""
    c = RegraspController(P, variant)
    c.start(0.2)
    v, y_w, t = 0.0, 0.0, 0.0
    cmd = c.step(Measurement(t, y_w, v, 0.05, 0.0, t))   # the impulse (18)
    v_cap, capped = None, False
    for _ in range(steps):
        if c.phase != Phase.ENERGY_PUMPING and c.phase != Phase.IMPULSE:
            return c
        if v_cap is None:
            m, e_goal = P.mass, c._run.toss.goal_energy
            v_release = (2.0 * (e_goal - c._run.toss.start_energy) / m) ** 0.5
            v_cap = v_cap_fraction * v_release
        capped = capped or v + cmd.accel * DT >= v_cap
        v = v - 1e-4 if capped else v + cmd.accel * DT
        y_w += v * DT
        t += DT
        cmd = c.step(Measurement(t, y_w, v, 0.05, 0.0, t))
    return c


def test_regrasp_releases_when_the_rise_stalls_within_the_band():
    c = pump_with_a_limited_arm("regrasp", v_cap_fraction=0.995)   # 1 % energy short of E'_d
    assert c.phase == Phase.RELEASE_BRAKE, c.phase
    assert "stalled" in c.reason


def test_a_stall_far_from_the_goal_energy_does_not_release():
    c = pump_with_a_limited_arm("regrasp", v_cap_fraction=0.9)     # 19 % short: outside the band
    assert c.phase in (Phase.ENERGY_PUMPING, Phase.ABORT), c.phase
    assert "stalled" not in c.reason


def test_the_paper_variant_keeps_pumping_as_written():
    c = pump_with_a_limited_arm("paper", v_cap_fraction=0.995)
    assert c.phase in (Phase.ENERGY_PUMPING, Phase.ABORT), c.phase

"""The end of the slide on realistic parts: the hold judges on camera samples taken after its clamp
(measured_hold), and a slide resumed from a hold short of the goal is a timed free-fall pulse whose
timing is learned pulse by pulse (stepped_approach)."""

import dataclasses
import math
import types
from pathlib import Path

import pytest
from regrasp_testing.measurements import meas, place_in

from regrasp_common.config import load_config
from regrasp_common.variants import PRESETS, replace_options
from regrasp_control.core.flight_phases import SEPARATION_BAND, SEPARATION_DECEL, Flight
from regrasp_control.core.friction import G
from regrasp_control.core.hold_phase import (
    HOLD_SAMPLES,
    HOLD_SETTLE,
    PULSE_MIN_FALL,
    RESUME_FRACTION,
    Hold,
    learn_pulse,
)
from regrasp_control.core.phases import Run
from regrasp_control.core.slide_phase import (
    PULSE_AIM_ABOVE,
    PULSE_SCATTER,
    SLIDE_AIM_ABOVE,
    STEPPED_AIM_ABOVE,
    pulse_plan,
)
from regrasp_control.core.state_machine import (
    ControllerParams,
    Phase,
    RegraspController,
)

REAL = load_config(Path(__file__).resolve().parents[2] / "config" / "manipulator_h_real.yaml")
P = ControllerParams.from_config(REAL)
GOAL = 0.1
RATE, LATENCY = 60.0, 0.03


def _camera(t, y):
    """The newest frame a 60 Hz camera 30 ms late has delivered at t: (stamp, y)."""
    return meas(t, y, stamp=math.floor((t - LATENCY) * RATE) / RATE)


def _held(options, y_filter):
    """A controller just clamped in HOLD at t = 0.1 s, its filter sure the bar is at y_filter."""
    c = RegraspController(P, options)
    c.start(GOAL)
    c.step(_camera(0.05, 0.3))  # a goal below the bar: the slide, no toss
    assert c.phase == Phase.SLIDE
    place_in(c, 0.1, Phase.HOLD, "clamped (test)", entry=_camera(0.1, y_filter))
    c._run.filter.start(0.1, y_filter, 0.0, y_sigma=1e-4)  # the slide model's confident guess
    return c


def _run_hold(c, y_true, t_end=0.4):
    t = 0.1
    while t < t_end and c.phase == Phase.HOLD:
        c.step(_camera(t, y_true))
        t += P.control_period
    return c


def test_the_hold_judges_on_samples_after_its_clamp_not_on_the_filters_guess():
    """The filter guessed the bar 10 mm past the goal over the camera's blind window; the camera
    sees it 0.3 mm above. The measured hold ends the regrasp there; the hold on the filter's
    guess calls the bar gone below the goal and tosses again."""
    y_true = GOAL + 3e-4
    c = _run_hold(_held(PRESETS["regrasp"], GOAL - 0.01), y_true)
    assert c.phase == Phase.DONE, c.reason
    assert "error +0.30 mm" in c.reason
    done = c.transitions[-1].t
    # it waited for HOLD_SAMPLES frames exposed HOLD_SETTLE after the clamp to arrive
    first = math.ceil((0.1 + HOLD_SETTLE) * RATE) / RATE
    assert done >= first + (HOLD_SAMPLES - 1) / RATE + LATENCY - 1e-9
    guess = _run_hold(
        _held(replace_options(PRESETS["regrasp"], measured_hold=False), GOAL - 0.01), y_true
    )
    assert guess.phase != Phase.DONE
    assert "moved during the hold" in guess.transitions[-1].reason


def test_one_false_detection_in_the_hold_is_outvoted():
    c = _held(PRESETS["regrasp"], GOAL + 3e-4)
    run = c._run
    entry = 0.1
    ys = [GOAL + 2e-4 + 1e-5 * k for k in range(HOLD_SAMPLES)]
    ys[1] = GOAL - 0.015  # a false detection
    y = None
    for k, yk in enumerate(ys):
        run.sample = (entry + HOLD_SETTLE + k / RATE, yk)
        y = Hold.measured_y(c, run, _camera(entry + 0.05 + k / RATE, yk))
        assert (y is None) == (k < HOLD_SAMPLES - 1)
    assert GOAL + 2e-4 <= y <= GOAL + 2e-4 + 1e-5 * HOLD_SAMPLES


def _stepping(y_above):
    """A controller resuming its slide from rest, y_above the goal (the hold measured it)."""
    c = RegraspController(P, PRESETS["regrasp"])
    c.start(GOAL)
    c.step(_camera(0.05, 0.3))
    run = c._run
    run.slide.stepping = True
    run.filter.start(0.09, GOAL + y_above, 0.0)  # as the hold leaves it
    place_in(c, 0.1, Phase.SLIDE, "held short (test)", entry=_camera(0.1, GOAL + y_above))
    return c, run


def test_a_resumed_slide_is_a_free_fall_pulse_timed_from_the_distance():
    d = 0.004
    c, run = _stepping(d)
    fall = G - P.nu / P.mass * P.f_min / P.nu
    # t0 = 0 before any pulse (the first one falls short), aimed PULSE_AIM_ABOVE above y_d
    T = math.sqrt(2.0 * (d - PULSE_AIM_ABOVE * P.goal_tolerance) / fall)
    t, opened = 0.1, []
    while c.phase == Phase.SLIDE and t < 0.3:
        cmd = c.step(_camera(t, GOAL + d))
        if c.phase == Phase.SLIDE:
            opened.append(cmd.normal_force)
        t += P.control_period
    assert c.phase == Phase.HOLD and "pulse of" in c.transitions[-1].reason
    assert run.pulse.length == pytest.approx(T)
    assert len(opened) == pytest.approx(T / P.control_period, abs=1.5)
    assert max(opened) == pytest.approx(P.f_min / P.nu)  # the jaws open, nothing of the cLQR
    assert run.pulse.pending
    # without stepped_approach the resumed slide is the cLQR's (and its goal clamp's)
    off = RegraspController(P, replace_options(PRESETS["regrasp"], stepped_approach=False))
    off.start(GOAL)
    off.step(_camera(0.05, 0.3))
    off._run.slide.stepping = True
    off._run.filter.start(0.09, GOAL + d, 0.0)
    place_in(off, 0.1, Phase.SLIDE, "held short (test)")
    cmd = off.step(_camera(0.1, GOAL + d))
    assert off.phase != Phase.SLIDE or cmd.normal_force != pytest.approx(P.f_min / P.nu)


def test_the_pulse_timing_is_learned_from_each_fall():
    p = types.SimpleNamespace(nu=P.nu, mass=P.mass, f_min=P.f_min)
    ctl = types.SimpleNamespace(p=p)
    fall = G - P.f_min / P.mass
    run = Run(y_goal=GOAL, offset=0.0, t_start=0.0)
    run.pulse.length, run.pulse.pending = 0.03, True
    learn_pulse(ctl, run, 0.002)  # fell 2 mm in 30 ms: the jaws took t0 to let go
    t0 = 0.03 - math.sqrt(2.0 * 0.002 / fall)
    assert run.pulse.t0 == pytest.approx(t0) and t0 > 0.0 and not run.pulse.pending
    run.pulse.length = 0.02
    learn_pulse(ctl, run, 0.003)  # a second fall: t0 is the mean of the two
    assert run.pulse.t0 == pytest.approx(0.5 * (t0 + 0.02 - math.sqrt(2.0 * 0.003 / fall)))
    run.pulse.length = 0.05
    # no fall the holds can tell from their noise: t0 is at least T less the time of such a fall,
    # not T itself (a long t0 from one noisy hold makes the next pulse overshoot the goal)
    learn_pulse(ctl, run, 0.0)
    assert run.pulse.t0 == pytest.approx(0.05 - math.sqrt(2.0 * PULSE_MIN_FALL / fall))
    before = run.pulse.t0
    run.pulse.length = 0.01
    learn_pulse(ctl, run, -0.0003)  # a short pulse the holds saw "rise": t0 does not go down
    assert run.pulse.t0 == before


def test_a_pulse_plans_part_of_the_way_and_never_nothing():
    aim = PULSE_AIM_ABOVE * P.goal_tolerance
    # before t0 is learned: down to the aim (the first pulse falls short anyway)
    assert pulse_plan(0.004, aim, fits=0) == pytest.approx(0.004 - aim)
    # after it: the fall's scatter grows with its length, so from far up it aims higher
    far = pulse_plan(0.01, aim, fits=2)
    assert far == pytest.approx((1.0 - PULSE_SCATTER) * (0.01 - aim))
    assert 0.01 - far > aim + 0.002
    # resumed just above the aim (the hold resumes from RESUME_FRACTION tolerances): half the way,
    # not a pulse planned to fall nothing
    near = 0.75 * aim
    assert near > RESUME_FRACTION * P.goal_tolerance
    for fits in (0, 3):
        assert pulse_plan(near, aim, fits) == pytest.approx(0.5 * near)
    assert pulse_plan(0.0, aim, 1) == 0.0


def test_the_slides_goal_clamp_comes_early_where_pulses_finish():
    """stepped_approach: the cLQR slide's goal clamp comes early by |y_dot| times the camera
    sample's age, at most STEPPED_AIM_ABOVE goal tolerances, and SLIDE_AIM_ABOVE tolerances more
    (short of y_d the pulses finish; past it only a re-toss can)."""
    clamps = {}
    for stepped in (True, False):
        c = RegraspController(P, replace_options(PRESETS["regrasp"], stepped_approach=stepped))
        c.start(GOAL)
        c.step(_camera(0.05, 0.3))
        c._run.slide.clamp_correction = 0.0
        t, y = 0.06, GOAL + 0.01
        while c.phase == Phase.SLIDE and y > GOAL - 0.005:
            # a sample 40 ms old of a bar sliding at 5 cm/s: the prediction y - 2 mm
            c._run.filter.start(t - 0.04, y, -0.05)
            m = dataclasses.replace(_camera(t, y), object_stamp=t - 0.04)
            c.step(m)
            t, y = t + P.control_period, y - 1e-5
        assert "about to pass the goal" in c.transitions[-1].reason
        clamps[stepped] = y
    early = min(STEPPED_AIM_ABOVE * P.goal_tolerance, 0.05 * 0.04)
    early += SLIDE_AIM_ABOVE * P.goal_tolerance
    assert clamps[True] - clamps[False] == pytest.approx(early, abs=2e-5)


def _moving(v):
    return dataclasses.replace(_camera(0.06, 0.05), gripper_velocity=v)


def _released(options, delay_s):
    """A controller in RELEASE_BRAKE after a toss, its arm observer fitted to `delay_s`."""
    c = RegraspController(P, options)
    c.start(0.25)
    c.step(_camera(0.05, 0.05))
    assert c.phase == Phase.IMPULSE
    run = c._run
    run.arm.delay_steps = int(round(delay_s / P.control_period))
    run.flight.t_release, run.flight.separated = 0.05, True
    place_in(c, 0.05, Phase.RELEASE_BRAKE, "released (test)")
    return c, run


@pytest.mark.parametrize("v", [1.0, 0.3, 0.1])
def test_after_the_release_a_late_arm_brakes_faster_than_g(v):
    """separating_brake: the brake settled over a 35 ms arm delay asks for v / 35 ms, slower than
    g below 0.34 m/s, so the gripper keeps up with the released bar; the separating brake asks for
    at least SEPARATION_DECEL (within gripper.brake_accel) until the gripper is nearly at rest."""
    floor = min(P.brake_accel, SEPARATION_DECEL)
    c, run = _released(PRESETS["regrasp"], 0.035)
    a = Flight(Phase.RELEASE_BRAKE).command(c, run, _moving(v)).accel
    assert a <= -floor + 1e-9
    soft, run = _released(replace_options(PRESETS["regrasp"], separating_brake=False), 0.035)
    a_soft = Flight(Phase.RELEASE_BRAKE).command(soft, run, _moving(v))
    assert a_soft.accel == pytest.approx(-min(P.brake_accel, v / 0.035))
    # nearly at rest the settle law alone: no chatter of a floor around zero speed
    c, run = _released(PRESETS["regrasp"], 0.035)
    slow = 0.5 * SEPARATION_BAND
    a = Flight(Phase.RELEASE_BRAKE).command(c, run, _moving(slow)).accel
    assert a == pytest.approx(-slow / 0.035)


@pytest.mark.parametrize("jaw_delay", [0.0, 0.016])
def test_the_filter_lets_the_released_bar_go_after_the_jaws_delay(jaw_delay):
    """gripper.jaw_delay: told to open, the jaws hold the bar for their delay; the state filter
    keeps it at rest that long, then lets it rise in them as the gripper brakes (a filter that let
    it go at once ran 13 mm ahead of the bar in 50 ms and caught tosses early)."""
    params = dataclasses.replace(P, jaw_delay=jaw_delay)
    c = RegraspController(params, PRESETS["regrasp"])
    c.start(0.25)
    c.step(_camera(0.05, 0.05))
    run = c._run
    run.arm.delay_steps = 0
    run.flight.t_release, run.flight.separated = 0.05, True
    place_in(c, 0.05, Phase.RELEASE_BRAKE, "released (test)")
    speeds = {}
    t = 0.05
    while t < 0.05 + jaw_delay + 0.006:
        c.step(dataclasses.replace(_camera(t, 0.05), gripper_velocity=1.0))
        speeds[round(t - 0.05, 3)] = run.filter.estimate(t)[1]
        t += P.control_period
    held = [v for dt, v in speeds.items() if dt < jaw_delay - 1e-9]
    assert all(v == 0.0 for v in held)
    assert speeds[max(speeds)] > 0.0  # released: the braking gripper leaves it rising in the jaws

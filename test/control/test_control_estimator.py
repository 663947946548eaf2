"""The controller's state filter (core/estimator.py) and the regrasp variant under model error and
noise."""

import math
import os
import random

import pytest

from regrasp_bringup.model_runner import SensorModel, run_regrasp
from regrasp_common.config import load_config
from regrasp_control.core.estimator import AT_REST, MAX_REJECTIONS, OUTLIER_GATE, BarStateFilter
from regrasp_perception.velocity import backward_difference

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")

CFG = load_config(os.path.join(CONFIG_DIR, "sim_paper.yaml"))
NOISE = 0.0005
CAM = 1.0 / 200.0
CTRL = 1e-3


def _slide(t, a=-3.0, v0=-0.4, y0=0.3):
    return y0 + v0 * t + 0.5 * a * t * t, v0 + a * t


@pytest.mark.parametrize("latency", [0.0, 0.01])
def test_filter_tracks_a_known_acceleration_far_better_than_the_difference(latency):
    rng = random.Random(3)
    f = BarStateFilter(NOISE, 0.1, 3.0)
    f.start(0.0, _slide(0.0)[0] + rng.gauss(0, NOISE), _slide(0.0)[1], y_dot_sigma=1.0)
    samples, err_f, err_d = [], [], []
    next_cam = 0.0
    for k in range(400):
        t = k * CTRL
        f.set_input(t, -3.0)  # the model knows the joint's acceleration
        while next_cam <= t + 1e-12:
            samples.append((next_cam, _slide(next_cam)[0] + rng.gauss(0, NOISE)))
            next_cam += CAM
        delivered = [s for s in samples if s[0] + latency <= t + 1e-12]
        if delivered:
            f.update(*delivered[-1])
        if t > 0.1 and len(delivered) >= 3:
            y, v = f.estimate(t)
            err_f.append(abs(v - _slide(t)[1]))
            (t0, y0), (t1, y1), (t2, y2) = delivered[-3:]
            err_d.append(abs(backward_difference(t0, y0, t1, y1, t2, y2) - _slide(t2)[1]))
            assert abs(y - _slide(t)[0]) < 4 * NOISE  # y predicted over the latency to the present
    rms_f = math.sqrt(sum(e * e for e in err_f) / len(err_f))
    rms_d = math.sqrt(sum(e * e for e in err_d) / len(err_d))
    assert rms_d > 0.1  # the raw difference: ~0.25 m/s of noise
    assert rms_f < 0.03 and rms_f < rms_d / 8


def test_filter_refuses_old_samples_and_bad_settings():
    f = BarStateFilter(NOISE, 0.1, 3.0)
    f.start(0.0, 0.1)
    assert f.update(0.005, 0.1) and not f.update(0.005, 0.2) and not f.update(0.004, 0.2)
    assert not f.update(0.01, math.nan)
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="meas_noise"):
            BarStateFilter(bad, 0.1, 3.0)


def _held_filter(gate):
    f = BarStateFilter(NOISE, 0.1, 3.0, gate=gate)
    f.start(0.0, 0.2)
    f.set_input(0.0, 0.0, AT_REST)  # clamped: the prediction is exact
    for k in range(1, 6):
        assert f.update(k / 60.0, 0.2)
    return f


def test_the_gate_refuses_a_false_detection_and_keeps_the_state():
    f = _held_filter(OUTLIER_GATE)
    before = f.estimate(0.1)
    assert not f.update(6 / 60.0, 0.2 - 0.016)  # a false detection 16 mm off, 32 sigma
    assert f.rejected == 1 and f.estimate(0.1) == before
    assert f.update(7 / 60.0, 0.2 + 0.0004)  # a true sample right after is fused
    assert f.rejections == 0
    # without the gate the same sample pulls y millimetres off
    g = _held_filter(0.0)
    assert g.update(6 / 60.0, 0.2 - 0.016)
    assert g.estimate(0.1)[0] < 0.2 - 0.001


def test_the_gate_lets_a_track_that_stays_off_in():
    """The bar really moved (a slip the model did not predict): after MAX_REJECTIONS refusals in
    a row the next sample is taken, and y follows it."""
    f = _held_filter(OUTLIER_GATE)
    y_new = 0.2 - 0.03
    taken = [f.update((6 + k) / 60.0, y_new) for k in range(MAX_REJECTIONS + 2)]
    assert taken == [False] * MAX_REJECTIONS + [True, True]
    assert f.estimate((7 + MAX_REJECTIONS) / 60.0)[0] == pytest.approx(y_new, abs=1e-3)


def test_a_false_detection_offered_each_period_is_refused_once_and_stays_refused():
    """The controller offers the newest frame every control period until the next one comes
    (200 Hz against a 60 Hz camera): one false detection is one refusal, however often it is
    offered, and is never taken as a moved track."""
    f = _held_filter(OUTLIER_GATE)
    before = f.estimate(0.1)
    glint = (6 / 60.0, 0.2 - 0.016)
    assert [f.update(*glint) for _ in range(MAX_REJECTIONS + 3)] == [False] * (MAX_REJECTIONS + 3)
    assert f.rejected == 1 and f.rejections == 1 and f.estimate(0.1) == before
    assert f.update(7 / 60.0, 0.2)  # the next true frame is fused
    assert f.estimate(0.12)[0] == pytest.approx(0.2, abs=1e-4)


def _falling_track(f, t0, v0=-1.0, a=-9.0, frames=8, period=1 / 60.0):
    """Frames of a bar that falls from 0.2 m at t0 while the filter's model says it is held."""
    out = []
    for k in range(1, frames + 1):
        h = k * period
        t = t0 + h
        out.append((t, f.update(t, 0.2 + v0 * h + 0.5 * a * h * h), v0 + a * h))
    return out


def test_a_track_that_runs_away_from_the_model_is_taken_with_its_velocity():
    """The model says the bar is held (an arm that did not brake as told) while it falls: after
    the refusals the track is taken, and the velocity follows within a few frames (a filter that
    only let y go kept the model's velocity and lost the bar in flight)."""
    f = BarStateFilter(NOISE, 0.1, 3.0, gate=OUTLIER_GATE)
    f.start(0.0, 0.2)
    f.set_input(0.0, 0.0)
    track = _falling_track(f, 0.0)
    assert [taken for _, taken, _ in track[: MAX_REJECTIONS + 1]] == [False] * MAX_REJECTIONS + [
        True
    ]
    t, _, v = track[-1]
    assert f.estimate(t)[1] == pytest.approx(v, abs=0.3)


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_a_bad_gate_is_refused_naming_it(bad):
    with pytest.raises(ValueError, match="gate"):
        BarStateFilter(NOISE, 0.1, 3.0, gate=bad)


def test_at_rest_event_acts_at_its_own_time():
    f = BarStateFilter(NOISE, 0.1, 3.0)
    f.start(0.0, 0.2, -0.1)
    f.set_input(0.0, 0.0)
    f.set_input(0.010, 0.0, AT_REST)  # clamped at t = 10 ms
    y, v = f.estimate(0.020)
    assert v == 0.0
    assert y == pytest.approx(0.2 - 0.1 * 0.010, abs=1e-9)  # moved until the clamp, not after


@pytest.mark.parametrize(
    "mass_error,mu_error", [(0.3, -0.2), (-0.3, 0.2), (0.3, 0.2), (-0.3, -0.2)]
)
def test_regrasp_variant_reaches_the_goal_under_mass_friction_error_and_noise(mass_error, mu_error):
    """The corners of the campaign's floor: +-30 % mass, +-20 % friction, 200 Hz camera, 0.5 mm
    noise."""
    plant = {
        "mass": CFG.bar.mass * (1 + mass_error),
        "mu": CFG.friction.mu * (1 + mu_error),
        "nu": CFG.friction.nu * (1 + mu_error),
    }
    cam = SensorModel(rate=200.0, noise=NOISE)
    for seed, (y0, yd) in enumerate(((0.05, 0.2), (0.3, 0.1))):
        r = run_regrasp(
            CFG,
            y0,
            yd,
            controller="regrasp",
            plant_overrides=plant,
            sensor=cam,
            seed=seed,
            record=False,
        )
        assert r.success and abs(r.error) <= 0.002 and not r.dropped, (y0, yd, r.error, r.reason)


def test_paper_variant_keeps_the_papers_slide_under_the_same_error():
    """The paper's cLQR as written has no filter, integral or goal clamp: with +30 % mass and a
    clean camera it comes to rest off the goal by about (g/k1) dm."""
    plant = {"mass": CFG.bar.mass * 1.3}
    r = run_regrasp(CFG, 0.3, 0.1, controller="paper", plant_overrides=plant, record=False)
    ours = run_regrasp(CFG, 0.3, 0.1, controller="regrasp", plant_overrides=plant, record=False)
    assert abs(r.error) > 0.003
    assert ours.success and abs(ours.error) < 0.001

"""Unit tests of the velocity estimator (ROS-free)."""

import math
from pathlib import Path

import numpy as np
import pytest

from regrasp_common.config import load_config
from regrasp_perception.velocity import VelocityEstimator, backward_difference


def test_backward_difference_exact_on_parabola_with_unequal_steps():
    # The three-point formula is exact for a quadratic, whatever the steps.
    a, b, c = 0.3, -1.7, 2.5

    def f(t):
        return a + b * t + c * t * t

    t0, t1, t2 = 0.10, 0.113, 0.1305
    assert backward_difference(t0, f(t0), t1, f(t1), t2, f(t2)) == pytest.approx(
        b + 2 * c * t2, rel=1e-9
    )


def test_backward_difference_equal_steps_matches_textbook_form():
    h = 0.005
    y0, y1, y2 = 0.2, 0.21, 0.23
    assert backward_difference(0.0, y0, h, y1, 2 * h, y2) == pytest.approx(
        (3 * y2 - 4 * y1 + y0) / (2 * h)
    )


def test_backward_difference_refuses_non_increasing_stamps():
    with pytest.raises(ValueError, match="stamps must increase"):
        backward_difference(0.0, 0.0, 0.0, 0.1, 0.1, 0.2)


def test_constant_speed_with_jittered_stamps_is_exact_and_valid_from_third_sample():
    rng = np.random.default_rng(1)
    est = VelocityEstimator()
    t = 0.0
    out = []
    for _ in range(20):
        t += 0.005 * (1.0 + 0.5 * rng.uniform(-1, 1))
        out.append(est.update(t, 0.1 + 0.4 * t))
    assert [e.valid for e in out[:2]] == [False, False]
    assert all(e.valid for e in out[2:])
    assert all(e.reason == "" for e in out[2:])
    for e in out[2:]:
        assert e.y_dot == pytest.approx(0.4, rel=1e-9)


def test_accelerating_bar_with_non_uniform_steps_tracks_true_derivative():
    # A uniform-step formula applied to jittered stamps would be wrong by O(jitter/h); ours is
    # exact.
    g = -9.81
    est = VelocityEstimator()
    ts = np.cumsum([0.004, 0.006, 0.0035, 0.0072, 0.005, 0.0041])
    for t in ts:
        e = est.update(float(t), 0.3 + 1.2 * t + 0.5 * g * t * t)
    assert e.valid
    assert e.y_dot == pytest.approx(1.2 + g * ts[-1], rel=1e-9)


def test_mean_filter_averages_the_last_window_rates():
    est = VelocityEstimator(window=4)
    rng = np.random.default_rng(2)
    ts = np.arange(1, 40) * 0.005
    ys = 0.25 * ts + rng.normal(0, 2e-4, ts.size)
    raw = VelocityEstimator()
    rates = []
    for t, y in zip(ts, ys, strict=True):
        e = est.update(float(t), float(y))
        r = raw.update(float(t), float(y))
        if r.valid:
            rates.append(r.y_dot)
    assert e.y_dot == pytest.approx(np.mean(rates[-4:]), rel=1e-12)
    # The filter reduces the noise of the difference.
    filtered = VelocityEstimator(window=4)
    fr = [filtered.update(float(t), float(y)).y_dot for t, y in zip(ts, ys, strict=True)][6:]
    assert np.std(fr) < np.std(rates[4:])


def test_min_samples_delays_validity():
    est = VelocityEstimator(min_samples=5)
    valid = [est.update(0.01 * k, 0.1).valid for k in range(1, 8)]
    assert valid == [False, False, False, False, True, True, True]


def test_jump_is_rejected_with_reason_and_restarts():
    est = VelocityEstimator(max_jump=0.02)
    for k in range(1, 6):
        assert est.update(0.01 * k, 0.1 + 0.001 * k).valid is (k >= 3)
    bad = est.update(0.06, 0.5)
    assert not bad.valid
    assert "jump" in bad.reason and "max_jump" in bad.reason
    # Next sample goes back near the old value: that is a jump too from the glitch.
    back = est.update(0.07, 0.107)
    assert not back.valid and "jump" in back.reason
    # Then valid again only after three consistent samples.
    assert not est.update(0.08, 0.108).valid
    again = est.update(0.09, 0.109)
    assert again.valid
    assert again.y_dot == pytest.approx(0.1, rel=1e-6)


def test_impossible_speed_is_rejected():
    est = VelocityEstimator(max_speed=5.0)
    est.update(0.0, 0.1)
    e = est.update(0.001, 0.11)  # 10 m/s
    assert not e.valid and "impossible speed" in e.reason


def test_mark_lost_invalidates_and_restarts():
    est = VelocityEstimator()
    for k in range(1, 5):
        est.update(0.01 * k, 0.2)
    lost = est.mark_lost(0.05, "markers lost: red")
    assert not lost.valid and lost.reason == "markers lost: red"
    assert math.isnan(lost.y) and math.isnan(lost.y_dot)
    assert not est.update(0.06, 0.2).valid
    assert not est.update(0.07, 0.2).valid
    assert est.update(0.08, 0.2).valid


def test_non_finite_and_non_advancing_samples_are_invalid():
    est = VelocityEstimator()
    assert "non-finite" in est.update(0.0, math.nan).reason
    est.update(0.01, 0.1)
    e = est.update(0.01, 0.1)
    assert not e.valid and "stamp" in e.reason
    e = est.update(0.005, 0.1)
    assert not e.valid and "stamp" in e.reason


def test_reset_forgets_samples():
    est = VelocityEstimator()
    for k in range(1, 5):
        est.update(0.01 * k, 0.1)
    est.reset()
    assert not est.update(0.1, 0.1).valid


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"window": 0}, "window"),
        ({"window": 2.5}, "window"),
        ({"min_samples": 2}, "min_samples"),
        ({"max_jump": 0.0}, "max_jump"),
        ({"max_jump": math.nan}, "max_jump"),
        ({"max_speed": -1.0}, "max_speed"),
    ],
)
def test_bad_parameters_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        VelocityEstimator(**kwargs)


SIM_CONFIGS = sorted(
    p
    for p in (Path(__file__).resolve().parents[2] / "config").glob("*.yaml")
    if any(key in p.read_text() for key in ("tracker:", "base:"))
)


@pytest.mark.parametrize("path", SIM_CONFIGS, ids=lambda p: p.name)
def test_a_bar_sliding_its_whole_length_stays_tracked_at_the_files_camera_rate(path):
    # The fastest a bar moves in the jaws without a toss: a free fall over its length, to
    # sqrt(2 g L). The jump and speed gates must pass it at the file's camera rate, a frame dropped
    # at the fastest point included; at 0.03 m the 60 Hz files lost the long downward slides.
    cfg = load_config(path, sections=("bar", "camera", "tracker"))
    tr, L = cfg.tracker, cfg.bar.length
    est = VelocityEstimator(
        window=tr.mean_filter_window,
        max_jump=tr.max_jump,
        min_samples=tr.min_valid_frames,
        max_speed=tr.max_speed,
    )
    period = 1.0 / cfg.camera.rate
    times = list(np.arange(0.0, math.sqrt(2.0 * L / 9.81), period))
    del times[-2]  # the dropped frame
    last = None
    for t in times:
        last = est.update(float(t), 0.5 * 9.81 * t * t)
    assert last.valid, f"{path.name}: {last.reason}"

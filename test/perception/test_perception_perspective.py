"""The pinhole model (regrasp_perception.perspective): a bar tilted towards the camera, whose nearer
end looks larger, measured exactly from exact projections and better than the plain scale on the
simulator's frames of a tilted bar."""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np
import pytest

from regrasp_common.config import load_config
from regrasp_perception.estimation import FULL, PARTIAL
from regrasp_perception.perspective import BarLine, PinholeView, solve_tilt
from regrasp_perception.tracker_node import build_tracker
from regrasp_sim.scene import Scene

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "manipulator_h_real.yaml")
VIEW = PinholeView(fx=500.0, fy=510.0, cx=320.0, cy=239.0, contact_depth=0.8)


def _project(view: PinholeView, p) -> np.ndarray:
    x, y, z = p
    return np.array([view.cx + view.fx * x / z, view.cy + view.fy * y / z])


def _bar(view, contact, axis, y, length):
    """Pixels of the contact and the two ends of a bar through `contact` along unit `axis`."""
    c, a = np.asarray(contact, float), np.asarray(axis, float) / np.linalg.norm(axis)
    return _project(view, c), _project(view, c + y * a), _project(view, c + (y - length) * a)


@pytest.mark.parametrize("tilt_deg", [-4.0, -1.0, 0.0, 2.5, 6.0])
@pytest.mark.parametrize("contact", [(0.0, 0.0), (0.03, -0.02)])
@pytest.mark.parametrize("y", [0.05, 0.11, 0.3])
def test_exact_projections_give_back_the_tilt_and_y(tilt_deg, contact, y):
    L, th = 0.35, math.radians(tilt_deg)
    view = dataclasses.replace(VIEW)
    depth = view.contact_depth
    # the camera's optical frame: x right, y down, z forward; the bar upright turned in depth, and
    # a little in the image too (the model takes any image direction)
    axis = (0.05 * math.cos(th), -math.cos(th), math.sin(th))
    c3 = (contact[0] * depth, contact[1] * depth, depth)
    jaw, top, bottom = _bar(view, c3, axis, y, L)
    line = BarLine.through(view, jaw, top)
    r_top, r_bottom = line.distance(view, top), line.distance(view, bottom)
    a_z = axis[2] / np.linalg.norm(axis)
    tilt, weight = solve_tilt(line, r_top, r_bottom, L, depth)
    assert tilt == pytest.approx(a_z, abs=1e-9)
    assert weight > 0.0
    assert line.along_bar(r_top, tilt, depth) == pytest.approx(y, abs=1e-9)
    assert line.along_bar(r_bottom, tilt, depth) == pytest.approx(y - L, abs=1e-9)


def test_the_tilt_is_poorly_told_with_the_contact_near_mid_bar():
    # near y = L / 2 the two ends' magnifications balance: the weight falls towards 0
    L, depth = 0.35, VIEW.contact_depth

    def weight(y):
        jaw, top, bottom = _bar(VIEW, (0, 0, depth), (0, -math.cos(0.03), math.sin(0.03)), y, L)
        line = BarLine.through(VIEW, jaw, top)
        r_top, r_bottom = line.distance(VIEW, top), line.distance(VIEW, bottom)
        return solve_tilt(line, r_top, r_bottom, L, depth)[1]

    assert weight(0.05) > weight(0.11) > weight(0.15)
    assert min(weight(y) for y in np.linspace(0.15, 0.2, 51)) < 1e-3 * weight(0.05)


def test_no_tilt_fits_markers_too_far_apart():
    line = BarLine.through(VIEW, (320.0, 239.0), (320.0, 100.0))
    # the ends 2.5 bar lengths apart in the image: no tilt within MAX_TILT explains it
    tilt, weight = solve_tilt(line, 0.4, -0.7, 0.35, VIEW.contact_depth)
    assert math.isnan(tilt) and weight == 0.0


def test_a_view_needs_positive_focal_lengths_and_depth():
    with pytest.raises(ValueError, match="fx"):
        PinholeView.from_k([0.0] * 9, 0.8)
    with pytest.raises(ValueError, match="contact_depth"):
        PinholeView.from_k([500, 0, 320, 0, 500, 240, 0, 0, 1], -1.0)
    with pytest.raises(ValueError, match="9 values"):
        PinholeView.from_k([1.0, 2.0], 0.8)


@pytest.fixture(scope="module")
def real():
    return load_config(CONFIG, sections=("sim", "camera", "tracker", "realism", "friction", "jaws"))


def _error_at_rest(cfg, seed: int, goal: float = 0.11, view: bool = True):
    """A run's worth of frames of a tilted bar (up the bar, back down, then at rest at `goal`) at
    the file's VGA camera, no pixel noise: the tracker's final error and measurement, the scene's
    tilt and the tracker's."""
    sim = dataclasses.replace(cfg.sim, seed=seed)
    camera = dataclasses.replace(cfg.camera, pixel_noise=0.0)
    scene = Scene(cfg.bar, cfg.friction, sim, camera, jaws=cfg.jaws, realism=cfg.realism)
    try:
        tracker = build_tracker(cfg.bar, cfg.tracker)
        if view:
            tracker.view = PinholeView.from_k(scene.cam.K, scene.cam.distance)
        path = [*np.linspace(0.09, 0.22, 12), *np.linspace(0.22, goal, 12), *[goal] * 4]
        for k, y in enumerate(path):
            scene.reset(float(y))
            frame = scene.render()
            m = tracker.process(0.016 * k, frame.image).measurement
            assert m.valid, m.reason
        prior = tracker.tilt_prior()
        told = math.nan if prior is None else -math.asin(prior)
        return m.y - frame.y, m, scene.tilt, told
    finally:
        scene.close()


def test_the_pinhole_model_takes_out_most_of_a_tilted_bars_bias(real):
    # seeds whose draws tilt the bar about 2.8-3 deg, towards the camera and away from it
    assert real.tracker.perspective and (real.camera.width, real.camera.height) == (640, 480)
    plain, pinhole = [], []
    for seed in (5, 6, 7):
        e_plain, _, tilt, _ = _error_at_rest(real, seed, view=False)
        e_pin, _, _, told = _error_at_rest(real, seed)
        assert abs(math.degrees(tilt)) > 2.5
        assert told == pytest.approx(tilt, abs=math.radians(1.5))  # camera: top towards it
        plain.append(abs(e_plain))
        pinhole.append(abs(e_pin))
    print(
        f"|y error| at the goal, plain scale {np.round(np.array(plain) * 1e3, 2)} mm, "
        f"pinhole {np.round(np.array(pinhole) * 1e3, 2)} mm"
    )
    assert min(plain) > 1.2e-3  # the plain scale takes the tilt for a shift of y
    assert max(pinhole) < 1.0e-3


def _frame(tilt: float, y: float, outward: float = 0.0):
    """The tracker's measurement of an exact frame of a bar tilted `tilt` (rad, top towards the
    camera) at contact y, on VIEW, its end markers seen `outward` (a share of their distance
    from the contact's image) further out, as the simulator's end spheres are."""
    from regrasp_perception.estimation import GraspMeasurement

    depth = VIEW.contact_depth
    jaw, top, bottom = _bar(
        VIEW, (0.0, 0.0, depth), (0.0, -math.cos(tilt), math.sin(tilt)), y, 0.35
    )
    line = BarLine.through(VIEW, jaw, top)
    r_top = line.distance(VIEW, top) * (1.0 + outward)
    r_bottom = line.distance(VIEW, bottom) * (1.0 + outward)
    a, weight = solve_tilt(line, r_top, r_bottom, 0.35, depth)
    return GraspMeasurement(
        valid=True,
        y=y,
        scale=600.0,
        axis=(0.0, -1.0),
        top=FULL,
        bottom=FULL,
        top_centre=(float(top[0]), float(top[1])),
        tilt=a,
        tilt_weight=weight,
        tilt_frame=(*map(float, line.m), *map(float, line.e), r_top, r_bottom),
    )


def _tracker(real, gap_bias: float = 0.0, gap_bias_std: float = 1.0):
    """A tracker on VIEW; uncalibrated unless told the markers' gap bias."""
    cfg = dataclasses.replace(real.tracker, gap_bias=gap_bias, gap_bias_std=gap_bias_std)
    tracker = build_tracker(real.bar, cfg)
    tracker.view = VIEW
    return tracker


def test_a_bar_at_rest_counts_once_towards_the_tilt(real):
    tracker = _tracker(real)
    tracker._step(0.0, _frame(0.05, 0.1))
    for k in range(50):  # at rest: the same pixels, the same quantisation error
        tracker._step(0.01 * (k + 1), _frame(-0.05, 0.1))
    assert len(tracker._tilts) == 1
    tracker._step(0.6, _frame(-0.05, 0.11))  # moved: a new place
    assert len(tracker._tilts) == 2


def test_the_tilt_is_fitted_with_the_end_markers_outward_bias(real):
    """End markers seen 0.36 % further out than they are (the simulator's spheres, half hidden on
    their inner side by the bar's body): each frame alone takes that for a tilt whose sign flips at
    mid-bar; the fit over the frames tells the tilt and the bias apart, and y takes the depth at
    which the ends' gap is the baseline."""
    tilt, outward = math.radians(3.0), 0.0036
    tracker = _tracker(real)
    frames = [_frame(tilt, y, outward) for y in np.linspace(0.04, 0.31, 40)]
    for k, m in enumerate(frames):
        tracker._step(0.02 * k, m)
    # what each frame says alone: off by more than half a degree, one way below mid-bar and the
    # other above it
    low = np.mean([m.tilt for m in frames if m.y < 0.1]) - math.sin(tilt)
    high = np.mean([m.tilt for m in frames if m.y > 0.25]) - math.sin(tilt)
    assert min(abs(low), abs(high)) > math.radians(0.5) and low * high < 0.0
    assert tracker.tilt_prior() == pytest.approx(math.sin(tilt), abs=math.radians(0.1))
    B = tracker.geometry.marker_baseline
    depth = VIEW.contact_depth * B / (B + tracker.gap_bias())
    assert depth == pytest.approx(VIEW.contact_depth / (1.0 + outward), rel=2e-4)
    m = frames[5]
    line = BarLine(m=np.array(m.tilt_frame[0:2]), e=np.array(m.tilt_frame[2:4]))
    y = line.along_bar(m.tilt_frame[4], tracker.tilt_prior(), depth)
    assert y == pytest.approx(m.y, abs=1e-4)


def test_an_end_located_by_its_edge_takes_no_centroid_bias(real):
    """The fitted gap bias is the centroids' (the bar's body hides each end sphere's inner side);
    an end marker partly hidden is located by its intact edge, which no slanted view moves: its y
    is solved at the contact's own depth. Static frames of the simulator where the bottom marker is
    partly hidden: with the bias applied to it too, y read 0.3-0.6 mm long."""
    errors = []
    for seed, goal in ((5, 0.11), (6, 0.11), (7, 0.035)):
        e, m, _, _ = _error_at_rest(real, seed, goal)
        assert m.bottom == PARTIAL and m.top == FULL, (seed, goal, m.top, m.bottom)
        errors.append(e)
    print(f"|y error| with the bottom marker partial {np.round(np.abs(errors) * 1e3, 2)} mm")
    assert max(np.abs(errors)) < 0.25e-3


def test_the_tilts_prior_holds_an_upright_bar_where_frames_tell_little(real):
    strong, weak = _tracker(real), _tracker(real)
    for k, (y_far, y_mid) in enumerate(
        zip(np.linspace(0.04, 0.31, 12), np.linspace(0.172, 0.178, 12), strict=True)
    ):
        strong._step(0.01 * k, _frame(0.04, float(y_far)))  # across the bar
        weak._step(0.01 * k, _frame(0.04, float(y_mid)))  # at mid-bar
    assert strong.tilt_prior() == pytest.approx(math.sin(0.04), rel=0.02)
    assert abs(weak.tilt_prior()) < 0.2 * 0.04


def test_a_calibrated_gap_bias_tells_the_tilt_from_a_short_regrasp(real):
    """A regrasp that stays near mid-bar (y 0.19-0.23 m) gives frames whose gap hardly depends on
    the tilt, while y there does (about 0.7 mm per degree): the fit alone cannot tell the tilt from
    the markers' gap bias. With the bias calibrated (tracker.gap_bias), it can."""
    tilt, outward = math.radians(2.9), 0.0036
    frames = [_frame(tilt, y, outward) for y in np.linspace(0.19, 0.23, 8)]
    alone, calibrated = _tracker(real), _tracker(real, gap_bias=outward, gap_bias_std=0.07)
    for k, m in enumerate(frames):
        alone._step(0.05 * k, m)
        calibrated._step(0.05 * k, m)
    err_alone = abs(math.asin(alone.tilt_prior()) - tilt)
    err_calibrated = abs(math.asin(calibrated.tilt_prior()) - tilt)
    print(
        f"tilt error alone {math.degrees(err_alone):.2f} deg, "
        f"calibrated {math.degrees(err_calibrated):.2f} deg"
    )
    assert err_alone > math.radians(0.7)
    assert err_calibrated < math.radians(0.2)

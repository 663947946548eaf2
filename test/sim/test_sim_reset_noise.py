"""A run's camera frames do not depend on what the simulator exposed before its reset (issue #30:
lockstep results independent of the host's load). In lockstep the number of frames exposed
before a regrasp's reset is the wall clock's (the simulator steps on while the nodes start), and
the pixel noise's stream used to go on from wherever they left it."""

from __future__ import annotations

import numpy as np
from test_sim_render_worker import _run, _scene

from regrasp_sim.scene import Scene


def _close(*scenes: Scene) -> None:
    for s in scenes:
        s.close()


def test_the_frames_after_a_reset_are_the_same_whatever_came_before():
    fresh, used = _scene(2.0), _scene(2.0)
    try:
        used.reset(0.2)
        for _ in range(37):  # frames exposed before the run's reset
            used.step_period()
        assert used.take_frames(wait=True)
        a, b = _run(fresh, 60), _run(used, 60)
    finally:
        _close(fresh, used)
    assert len(a) == len(b) > 10
    for x, y in zip(a, b, strict=True):
        assert x.stamp == y.stamp and np.array_equal(x.image, y.image)


def test_each_exposure_has_noise_of_its_own():
    noisy, clean = _scene(2.0), _scene(0.0)
    try:
        a, b = _run(noisy, 20), _run(clean, 20)
    finally:
        _close(noisy, clean)
    pairs = zip(a[:2], b[:2], strict=True)
    noise = [x.image.astype(np.int16) - y.image.astype(np.int16) for x, y in pairs]
    assert noise[0].any() and noise[1].any()
    assert not np.array_equal(noise[0], noise[1])  # not one noise image on every frame

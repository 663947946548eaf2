"""Sim-rendered frames: the three markers appear where the camera model says, for known poses."""

from __future__ import annotations

import numpy as np
import pytest

from regrasp_common.config import Bar, Camera, Sim
from regrasp_sim.scene import (
    BACKGROUND_RGB,
    BAR_RGB,
    BOTTOM_MARKER_RGB,
    CONTACT_MARKER_RGB,
    TOP_MARKER_RGB,
    render_bar_frame,
)

BAR = Bar(length=0.4, mass=0.156, radius=0.01)
# The planar arm with its gripper 0.4 m above the start pose (joint angles from the IK).
RAISED_PLANAR3 = [-1.0472, 2.0944, -1.0472]
TOLERANCE_PX = 1.0  # coarse sphere meshes and pixel quantisation


def _centroid(img, rgb):
    pts = np.argwhere(np.all(img == rgb, axis=2))
    assert len(pts) > 0, f"no pixel of colour {rgb}"
    return pts.mean(axis=0)[::-1]  # (u, v)


@pytest.mark.parametrize("size", [(320, 240), (640, 480), (200, 150)])
@pytest.mark.parametrize("y", [0.0, 0.13, 0.4])
def test_markers_at_expected_pixels(size, y):
    w, h = size
    frame = render_bar_frame(BAR, Camera(width=w, height=h), y)
    assert frame.image.shape == (h, w, 3) and frame.image.dtype == np.uint8
    assert frame.y == pytest.approx(y, abs=1e-6)
    for rgb, expected in (
        (TOP_MARKER_RGB, frame.markers.top),
        (BOTTOM_MARKER_RGB, frame.markers.bottom),
        (CONTACT_MARKER_RGB, frame.markers.contact),
    ):
        np.testing.assert_allclose(
            _centroid(frame.image, rgb),
            expected,
            atol=TOLERANCE_PX,
            err_msg=f"marker {rgb} at y={y}, {w}x{h}",
        )
    # Both end markers are L apart along the bar; the top one is above (smaller v).
    assert frame.markers.top[1] < frame.markers.bottom[1]
    assert np.all(frame.image[0, 0] == BACKGROUND_RGB)
    assert np.any(np.all(frame.image == BAR_RGB, axis=2))


def test_markers_follow_y_and_not_the_gripper():
    low = render_bar_frame(BAR, Camera(), 0.1)
    raised = render_bar_frame(BAR, Camera(), 0.1, sim=Sim(arm_start_pose=RAISED_PLANAR3))
    np.testing.assert_array_equal(low.image, raised.image)  # eye-in-hand: same view of the jaws
    other = render_bar_frame(BAR, Camera(), 0.3)
    # The top end moves up in the image by the projection of 0.2 m = L/2 (same depth as L).
    dv = _centroid(low.image, TOP_MARKER_RGB)[1] - _centroid(other.image, TOP_MARKER_RGB)[1]
    assert dv == pytest.approx((low.markers.bottom[1] - low.markers.top[1]) / 2, abs=TOLERANCE_PX)
    np.testing.assert_allclose(
        _centroid(other.image, TOP_MARKER_RGB), other.markers.top, atol=TOLERANCE_PX
    )


def test_iiwa_frame_and_pixel_noise():
    clean = render_bar_frame(BAR, Camera(), 0.2, sim=Sim(arm="iiwa"))
    np.testing.assert_allclose(
        _centroid(clean.image, TOP_MARKER_RGB), clean.markers.top, atol=TOLERANCE_PX
    )
    noisy = render_bar_frame(BAR, Camera(pixel_noise=5.0), 0.2, sim=Sim(arm="iiwa", seed=3))
    diff = noisy.image.astype(float) - clean.image.astype(float)
    # the noise is on the rendered strip around the bar and pads (the background cannot pass a
    # marker's HSV box with it or without it)
    cols = np.flatnonzero(np.any(diff != 0.0, axis=(0, 2)))
    strip = diff[:, cols.min() : cols.max() + 1]
    assert 3.0 < strip.std() < 7.0
    assert 20 < strip.shape[1] < noisy.image.shape[1] // 2
    again = render_bar_frame(BAR, Camera(pixel_noise=5.0), 0.2, sim=Sim(arm="iiwa", seed=3))
    np.testing.assert_array_equal(noisy.image, again.image)


@pytest.mark.parametrize("size", [(320, 240), (640, 480)])
def test_the_rendered_strip_is_the_whole_image_pixel_for_pixel(size):
    # The scene renders only the columns that can show the bar and the pads: the same image as
    # rendering them all, for the bar anywhere, the jaws closed or open, tilted and free bars.
    import pybullet as pb

    from regrasp_common.config import Friction
    from regrasp_common.sections.realism import Realism
    from regrasp_sim.scene import Scene

    w, h = size
    camera = Camera(width=w, height=h, pixel_noise=0.0)
    friction = Friction(mu=0.85, nu=0.8, epsilon=0.005)
    tilted = Realism(arm_profile="manipulator_h").only("bar_tilt")
    cases = [(Sim(), None), (Sim(seed=7), tilted), (Sim(bar_guided=False), None)]
    narrow = 0
    for sim, realism in cases:
        scene = Scene(BAR, friction, sim, camera, realism=realism)
        try:
            for y in (0.0, 0.13, 0.27, 0.4):
                scene.reset(y)
                for opened in (False, True):
                    if opened:  # the jaws fully open (joint 0), as in free flight
                        for j in scene.h.jaw_idx:
                            pb.resetJointState(scene.h.arm, j, 0.0, physicsClientId=scene._cid)
                    c0, c1 = scene._content_columns(scene.marker_pixels())
                    narrow += c1 - c0 < w // 2
                    strip = scene.render().image
                    whole = scene.render(columns=(0, w)).image
                    assert np.array_equal(strip, whole), (sim, y, opened, (c0, c1))
        finally:
            scene.close()
    assert narrow == 2 * 4 * len(cases)  # and the strip is narrow: the point of it

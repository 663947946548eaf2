"""TrackerNode in-process: images in, ObjectState out (stamp, validity, refusals)."""

from __future__ import annotations

import math
from array import array

import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import CameraInfo, Image

from regrasp_common import qos, topics
from regrasp_common.config import Camera
from regrasp_description.urdf_gen import camera_distance
from regrasp_interfaces.msg import ObjectState
from regrasp_perception.synthetic import SyntheticScene
from regrasp_perception.tracker_node import TrackerNode

L = 0.4
SCENE = SyntheticScene(angle=math.pi / 2 + 0.1)
PARAMS = [
    Parameter("bar.length", value=L),
    Parameter("bar.mass", value=0.156),
    Parameter("bar.radius", value=0.01),
    Parameter("tracker.marker_inset", value=0.01),
    Parameter("tracker.publish_debug_image", value=True),
]


def scene_at(y: float) -> np.ndarray:
    """Keep the bar in view: the contact drawn so that the bar's middle is at the image centre."""
    u = SCENE.axis
    jp = np.array([160.0, 120.0]) - SCENE.scale * (y - L / 2) * u
    return SyntheticScene(angle=SCENE.angle, jaw_pixel=tuple(jp)).render(y)


def image_msg(rgb: np.ndarray, t: float, encoding: str = "rgb8") -> Image:
    msg = Image()
    msg.header.stamp.sec = int(t)
    msg.header.stamp.nanosec = int(round((t - int(t)) * 1e9))
    msg.header.frame_id = "camera"
    msg.height, msg.width = rgb.shape[:2]
    msg.encoding = encoding
    msg.step = msg.width * 3
    msg.data = array("B", rgb.tobytes())
    return msg


class Harness:
    def __init__(self, ctx, params=PARAMS):
        self.node = TrackerNode(context=ctx, parameter_overrides=params)
        self.probe = Node("perception_probe", context=ctx)
        self.states: list[ObjectState] = []
        self.debug: list[Image] = []
        self.probe.create_subscription(
            ObjectState, topics.OBJECT_STATE, self.states.append, qos.CONTROL
        )
        self.probe.create_subscription(
            Image, topics.TRACKER_DEBUG_IMAGE, self.debug.append, qos.SENSOR_DATA
        )
        self.pub = self.probe.create_publisher(Image, topics.CAMERA_IMAGE, qos.SENSOR_PUBLISHER)
        self.ex = SingleThreadedExecutor(context=ctx)
        self.ex.add_node(self.node)
        self.ex.add_node(self.probe)
        self._spin_until(
            lambda: (
                self.pub.get_subscription_count() > 0
                and self.probe.count_publishers(topics.OBJECT_STATE) > 0
            )
        )

    def _spin_until(self, cond, timeout=5.0):
        import time

        end = time.monotonic() + timeout
        while not cond() and time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.01)
        assert cond(), "timed out waiting"

    def send(self, msg: Image) -> ObjectState:
        n = len(self.states)
        self.pub.publish(msg)
        self._spin_until(lambda: len(self.states) > n)
        return self.states[-1]

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.probe.destroy_node()


@pytest.fixture
def harness(ros_context):
    h = Harness(ros_context)
    yield h
    h.close()


def test_node_publishes_state_with_image_stamp_and_valid_after_enough_frames(harness):
    v, y0, dt = 0.2, 0.15, 0.005
    out = []
    for k in range(8):
        t = 100.0 + k * dt
        out.append(harness.send(image_msg(scene_at(y0 + v * k * dt), t)))
    for k, s in enumerate(out):
        t = 100.0 + k * dt
        assert s.header.stamp.sec == int(t)
        assert s.header.stamp.nanosec == int(round((t - int(t)) * 1e9))
        assert s.header.frame_id == "camera"
    # min_valid_frames defaults to 3: invalid, invalid, then valid.
    assert [s.valid for s in out[:3]] == [False, False, True]
    assert all(s.valid for s in out[2:])
    for k, s in enumerate(out[2:], start=2):
        assert s.y == pytest.approx(y0 + v * k * dt, abs=1.5e-3)
    assert np.mean([s.y_dot for s in out[4:]]) == pytest.approx(v, rel=0.15)
    assert harness.debug, "debug image requested but none published"
    assert harness.debug[-1].encoding == "rgb8" and harness.debug[-1].width == 320


def test_node_black_frame_is_invalid_with_reason(harness):
    for k in range(4):
        harness.send(image_msg(scene_at(0.2), 5.0 + 0.005 * k))
    s = harness.send(image_msg(np.zeros((240, 320, 3), np.uint8), 5.02))
    assert not s.valid and "lost" in s.reason
    assert math.isnan(s.y) and math.isnan(s.y_dot)


@pytest.mark.parametrize(
    "mutate, words",
    [
        (lambda m: setattr(m, "encoding", "mono8"), "encoding"),
        (
            lambda m: (
                setattr(m, "height", 0),
                setattr(m, "width", 0),
                setattr(m, "data", array("B")),
            ),
            "empty",
        ),
        (lambda m: setattr(m, "step", 100), "step"),
        (lambda m: setattr(m, "data", m.data[:-7]), "data"),
    ],
)
def test_node_refuses_malformed_images_and_keeps_running(harness, mutate, words):
    msg = image_msg(scene_at(0.2), 7.0)
    mutate(msg)
    s = harness.send(msg)
    assert not s.valid
    assert "malformed image" in s.reason and words in s.reason
    # Still alive and working: good frames make it valid again.
    for k in range(3):
        s = harness.send(image_msg(scene_at(0.2), 7.01 + 0.005 * k))
    assert s.valid and s.y == pytest.approx(0.2, abs=1.5e-3)


def test_node_accepts_bgr8(harness):
    rgb = scene_at(0.12)
    for k in range(3):
        s = harness.send(
            image_msg(np.ascontiguousarray(rgb[:, :, ::-1]), 9.0 + 0.005 * k, encoding="bgr8")
        )
    assert s.valid and s.y == pytest.approx(0.12, abs=1.5e-3)


def test_node_with_the_pinhole_model_waits_for_camera_info_then_measures(ros_context):
    h = Harness(ros_context, [*PARAMS, Parameter("tracker.perspective", value=True)])
    try:
        s = h.send(image_msg(scene_at(0.2), 3.0))
        assert not s.valid and "no camera_info" in s.reason
        cam = Camera()  # the camera section's defaults: the mount the robot description has
        depth = camera_distance(L, 0.01, cam.fov, cam.framing_margin)
        assert h.node.contact_depth == pytest.approx(depth)
        # K whose focal length at that depth gives the synthetic frames' scale: an untilted bar
        f = SCENE.scale * depth
        info = CameraInfo(width=320, height=240, k=[f, 0.0, 160.0, 0.0, f, 120.0, 0.0, 0.0, 1.0])
        pub = h.probe.create_publisher(CameraInfo, topics.CAMERA_INFO, qos.SENSOR_PUBLISHER)
        h._spin_until(lambda: pub.get_subscription_count() > 0)
        pub.publish(CameraInfo(width=320, height=240))  # uncalibrated: K all zeros
        h._spin_until(lambda: "unusable" in h.node.view_fault)
        s = h.send(image_msg(scene_at(0.1), 3.005))
        assert not s.valid and "K unusable" in s.reason and "fx" in s.reason
        pub.publish(info)
        h._spin_until(lambda: h.node.tracker.view is not None)
        assert h.node.tracker.view.fx == f and h.node.tracker.view.contact_depth == depth
        for k in range(4):  # away from mid-bar, where a frame tells the tilt
            s = h.send(image_msg(scene_at(0.1), 3.01 + 0.005 * k))
        assert s.valid and s.y == pytest.approx(0.1, abs=1.5e-3)
        assert abs(h.node.tracker.tilt_prior()) < 0.01
    finally:
        h.close()

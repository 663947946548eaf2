"""Replay: timing schedule, and a recorded camera stream replayed into a fresh tracker."""

from __future__ import annotations

import math
from array import array

import numpy as np
import pytest
from regrasp_testing.bags_graph import spin_until

from regrasp_bringup.bags.playback import PlaybackSchedule, clock_plan
from regrasp_common import qos, topics

L = 0.4
FRAMES = 120
CAMERA_DT = 0.005


def test_schedule_scales_bag_time_by_rate():
    s = PlaybackSchedule(bag_start_ns=5_000_000_000, wall_start_s=10.0, rate=2.0)
    assert s.due_s(5_000_000_000) == 10.0
    assert s.due_s(6_000_000_000) == pytest.approx(10.5)
    assert s.bag_time_ns(10.25) == 5_500_000_000
    assert s.bag_time_ns(9.0) == 5_000_000_000  # before the start: the start
    with pytest.raises(ValueError, match="rate -1"):
        PlaybackSchedule(0, 0.0, -1)


def test_clock_plan():
    assert clock_plan("auto", True) == (True, False)
    assert clock_plan("auto", False) == (False, True)
    assert clock_plan("generate", True) == (False, True)
    assert clock_plan("none", True) == (False, False)
    with pytest.raises(ValueError, match="'sometimes'"):
        clock_plan("sometimes", True)


def _scene_image(y: float, t: float):
    from sensor_msgs.msg import Image

    from regrasp_perception.synthetic import SyntheticScene

    angle = math.pi / 2 + 0.1
    base = SyntheticScene(angle=angle)
    jp = np.array([160.0, 120.0]) - base.scale * (y - L / 2) * base.axis
    rgb = SyntheticScene(angle=angle, jaw_pixel=tuple(jp)).render(y)
    msg = Image()
    ns = int(round((1.0 + t) * 1e9))
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
    msg.header.frame_id = "camera"
    msg.height, msg.width = rgb.shape[:2]
    msg.encoding, msg.step = "rgb8", msg.width * 3
    msg.data = array("B", rgb.tobytes())
    return msg


def _tracker(ctx):
    from rclpy.parameter import Parameter

    from regrasp_perception.tracker_node import TrackerNode

    return TrackerNode(
        context=ctx,
        parameter_overrides=[
            Parameter("bar.length", value=L),
            Parameter("bar.mass", value=0.156),
            Parameter("bar.radius", value=0.01),
        ],
    )


def _key(m):
    return (m.header.stamp.sec, m.header.stamp.nanosec)


@pytest.mark.ros
def test_replayed_camera_reproduces_the_recorded_object_states(ros_context, tmp_path):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import Image

    from regrasp_bringup.bags import open_bag
    from regrasp_bringup.commands.replay import ReplayNode
    from regrasp_bringup.recorder_node import RecorderNode
    from regrasp_interfaces.msg import ObjectState

    ctx = ros_context
    bag = tmp_path / "bag"

    # 1. A run: camera -> tracker, both recorded.
    tracker = _tracker(ctx)
    cam = Node("bags_camera", context=ctx)
    pub = cam.create_publisher(Image, topics.resolve(topics.CAMERA_IMAGE), qos.SENSOR_PUBLISHER)
    rec = RecorderNode(
        [
            (topics.resolve(topics.CAMERA_IMAGE), "sensor_msgs/msg/Image"),
            (topics.resolve(topics.OBJECT_STATE), "regrasp_interfaces/msg/ObjectState"),
        ],
        bag_dir=bag,
        context=ctx,
    )
    ex = SingleThreadedExecutor(context=ctx)
    for n in (tracker, cam, rec):
        ex.add_node(n)
    assert spin_until(
        ex,
        lambda: (
            pub.get_subscription_count() >= 2
            and rec.count_publishers(topics.resolve(topics.OBJECT_STATE)) >= 1
        ),
    )
    ys = 0.15 + 0.1 * np.sin(np.linspace(0, np.pi, FRAMES))  # up and back, like a toss
    for i, y in enumerate(ys):
        pub.publish(_scene_image(float(y), i * CAMERA_DT))
        assert spin_until(
            ex,
            lambda n=i + 1: rec.counts()[topics.resolve(topics.OBJECT_STATE)] == n,
            timeout_s=5.0,
        )
    rec.close()
    for n in (tracker, cam, rec):
        ex.remove_node(n)
        n.destroy_node()
    with open_bag(bag) as b:
        recorded = [b.deserialize(m) for m in b.messages([topics.resolve(topics.OBJECT_STATE)])]
    assert len(recorded) == FRAMES
    assert sum(m.valid for m in recorded) > FRAMES // 2
    # The tracker saw the motion (not a constant): the test can fail.
    assert np.ptp([m.y for m in recorded if m.valid]) > 0.05

    # 2. Replay only the camera topic into a fresh tracker.
    fresh = _tracker(ctx)
    probe = Node("bags_probe", context=ctx)
    states = []
    probe.create_subscription(
        ObjectState, topics.resolve(topics.OBJECT_STATE), states.append, qos.CONTROL
    )
    # rate 0.25: 20 ms between frames, so a loaded machine does not burst past the tracker's
    # best-effort queue (depth 5) and drop frames.
    replay = ReplayNode(
        bag,
        topics=[topics.resolve(topics.CAMERA_IMAGE)],
        rate=0.25,
        clock="none",
        start_delay_s=0.3,
        context=ctx,
    )
    for n in (fresh, probe, replay):
        ex.add_node(n)
    # A generous bound for a loaded machine: the predicate ends the wait as soon as it holds.
    assert spin_until(ex, lambda: replay.finished and len(states) >= FRAMES, timeout_s=90.0), (
        f"got {len(states)} of {FRAMES} states; replay finished: {replay.finished}"
    )
    for n in (fresh, probe, replay):
        ex.remove_node(n)
        n.destroy_node()
    ex.shutdown()
    assert replay.published == {topics.resolve(topics.CAMERA_IMAGE): FRAMES}
    by_stamp = {_key(m): m for m in states}
    assert len(by_stamp) == FRAMES
    for m in recorded:
        r = by_stamp[_key(m)]
        assert r.valid == m.valid
        if m.valid:
            assert abs(r.y - m.y) <= 1e-4, (m.header.stamp, m.y, r.y)
            assert abs(r.y_dot - m.y_dot) <= 1e-3

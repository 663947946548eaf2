"""The supervisor pairs two independent streams by their stamps: each gripper state (one per
control period, from the arm) with the newest object state (one per camera frame) stamped at or
before it. On a wall clock an image can arrive before the gripper state of an earlier period; that
is no fault and no reason to skip a period. Only a gripper state older than every kept image, or
than the last step, is skipped, counted, and reported at most once a second."""

from __future__ import annotations

import pytest
from regrasp_testing.properties import CONFIG, Capture

from regrasp_interfaces.msg import GripperState, ObjectState

pytestmark = pytest.mark.ros


@pytest.fixture
def supervisor():
    import rclpy

    from regrasp_control.supervisor_node import SupervisorNode

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = SupervisorNode(context=ctx, cli_args=["--ros-args", "--params-file", CONFIG])
    node.force_pub, node.accel_pub, node.status_pub = Capture(), Capture(), Capture()
    yield node
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)


def _stamped(msg, t: float):
    msg.header.stamp.sec = int(t)
    msg.header.stamp.nanosec = int(round((t - int(t)) * 1e9))
    return msg


def _object(t: float, y: float = 0.05) -> ObjectState:
    return _stamped(ObjectState(y=y, y_dot=0.0, valid=True), t)


def _gripper(t: float) -> GripperState:
    return _stamped(GripperState(height=0.5, velocity=0.0, valid=True), t)


def test_a_gripper_state_is_paired_with_the_newest_image_not_newer_than_it(supervisor):
    supervisor.on_object_state(_object(10.000, y=0.050))
    supervisor.on_object_state(_object(10.008, y=0.051))  # arrived before the 10.004 period
    supervisor.on_gripper_state(_gripper(10.004))
    status = supervisor.status_pub.msgs[-1]
    assert status.y == pytest.approx(0.050)  # the 10.000 image, not the newer one
    assert status.object_age == pytest.approx(0.004, abs=1e-6)
    assert supervisor.skipped.total == 0
    assert "future" not in status.reason and "order" not in status.reason
    supervisor.on_gripper_state(_gripper(10.008))
    assert supervisor.status_pub.msgs[-1].y == pytest.approx(0.051)


def test_a_gripper_state_older_than_every_image_or_the_last_step_is_skipped_and_counted(
    supervisor,
):
    supervisor.on_object_state(_object(20.000))
    supervisor.on_gripper_state(_gripper(20.004))
    sent = len(supervisor.status_pub.msgs)
    supervisor.on_gripper_state(_gripper(19.990))  # older than the image and than the last step
    supervisor.on_gripper_state(_gripper(20.002))  # older than the last step
    assert len(supervisor.status_pub.msgs) == sent  # no step, nothing published
    assert supervisor.skipped.total == 2
    assert supervisor.status().values["skipped_gripper_states"] == 2

"""A small in-process graph of real publishers for the bag tests (unique module name)."""

from __future__ import annotations

import numpy as np

from regrasp_common import node_main, qos, topics

IMAGE_W, IMAGE_H = 320, 240
T0_S = 1.0  # first stamp (a zero stamp means "unset" in ROS)


def image_msg(i: int, stamp):
    from sensor_msgs.msg import Image

    m = Image()
    m.header.stamp = stamp
    m.header.frame_id = "camera"
    m.height, m.width, m.encoding, m.step = IMAGE_H, IMAGE_W, "rgb8", IMAGE_W * 3
    arr = np.full((IMAGE_H, IMAGE_W, 3), i % 256, dtype=np.uint8)
    arr[i % IMAGE_H, :, 0] = 255  # a moving row, so frames differ
    m.data = arr.tobytes()
    return m


def make_messages(i: int, with_image: bool):
    """Topic -> message of round i (all real types of the project's graph)."""
    from builtin_interfaces.msg import Time
    from sensor_msgs.msg import JointState

    from regrasp_interfaces.msg import BarGroundTruth, ObjectState, SupervisorStatus

    t = T0_S + 0.005 * i
    stamp = Time(sec=int(t), nanosec=int(round((t - int(t)) * 1e9)))
    y = 0.1 + 0.001 * i
    status = SupervisorStatus(
        phase=SupervisorStatus.PHASE_SLIDE,
        phase_name="SLIDE",
        energy=0.5 * i,
        goal_energy=1.0,
        y=y,
        y_dot=0.01,
        y_goal=0.2,
        normal_force_cmd=3.0 + i,
        reason="test",
    )
    status.header.stamp = stamp
    obj = ObjectState(y=y, y_dot=0.01, valid=True, reason="")
    obj.header.stamp = stamp
    gt = BarGroundTruth(
        y=y + 1e-4, y_dot=0.01, gripper_height=0.5, gripper_velocity=0.0, in_jaws=True
    )
    gt.header.stamp = stamp
    js = JointState(
        name=[f"j{k}" for k in range(7)],
        position=[0.1 * k + t for k in range(7)],
        velocity=[0.0] * 7,
        effort=[0.0] * 7,
    )
    js.header.stamp = stamp
    out = {
        topics.resolve(topics.SUPERVISOR_STATUS): status,
        topics.resolve(topics.OBJECT_STATE): obj,
        topics.resolve(topics.GROUND_TRUTH): gt,
        topics.resolve(topics.JOINT_STATES): js,
    }
    if with_image:
        out[topics.resolve(topics.CAMERA_IMAGE)] = image_msg(i, stamp)
    return out


TOPIC_TYPES = {
    topics.resolve(topics.SUPERVISOR_STATUS): "regrasp_interfaces/msg/SupervisorStatus",
    topics.resolve(topics.OBJECT_STATE): "regrasp_interfaces/msg/ObjectState",
    topics.resolve(topics.GROUND_TRUTH): "regrasp_interfaces/msg/BarGroundTruth",
    topics.resolve(topics.JOINT_STATES): "sensor_msgs/msg/JointState",
    topics.resolve(topics.CAMERA_IMAGE): "sensor_msgs/msg/Image",
}


class Publishers:
    def __init__(self, node):
        from sensor_msgs.msg import Image, JointState

        from regrasp_interfaces.msg import BarGroundTruth, ObjectState, SupervisorStatus

        cls = {
            topics.resolve(topics.SUPERVISOR_STATUS): SupervisorStatus,
            topics.resolve(topics.OBJECT_STATE): ObjectState,
            topics.resolve(topics.GROUND_TRUTH): BarGroundTruth,
            topics.resolve(topics.JOINT_STATES): JointState,
            topics.resolve(topics.CAMERA_IMAGE): Image,
        }
        self.pubs = {
            t: node.create_publisher(
                c,
                t,
                qos.SENSOR_PUBLISHER if t == topics.resolve(topics.CAMERA_IMAGE) else qos.CONTROL,
            )
            for t, c in cls.items()
        }
        self.sent = {t: 0 for t in cls}

    def publish(self, msgs: dict) -> None:
        for t, m in msgs.items():
            self.pubs[t].publish(m)
            self.sent[t] += 1


def spin_until(executor, predicate, timeout_s: float = 10.0) -> bool:
    return node_main.spin_until(executor, predicate, timeout_s)


def run_graph(ctx, recorder, rounds: int, image_every: int = 1) -> Publishers:
    """Publish `rounds` rounds through real publishers while the recorder spins alongside."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    node = Node("bags_test_publishers", context=ctx)
    pubs = Publishers(node)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    ex.add_node(recorder)
    try:
        assert spin_until(
            ex, lambda: all(p.get_subscription_count() >= 1 for p in pubs.pubs.values())
        ), "the recorder never matched the publishers"
        for i in range(rounds):
            pubs.publish(make_messages(i, with_image=(i % image_every == 0)))
            # Let the recorder keep up, as a lockstep graph would.
            assert spin_until(
                ex,
                lambda: all(recorder.counts().get(t, 0) == n for t, n in pubs.sent.items()),
                timeout_s=5.0,
            ), f"recorder behind at round {i}: {recorder.counts()}"
    finally:
        ex.remove_node(recorder)
        ex.remove_node(node)
        node.destroy_node()
        ex.shutdown()
    return pubs

"""The robot model for ROS tools: /robot_description, /tf_static and /tf (as robot_state_publisher,
which has no PyPI wheel), the same in simulation and on the hardware.

Publishes `robot_description` (std_msgs/String, transient local: latched) with the arm's URDF, the
camera's frames and package:// meshes (regrasp_description.urdf_gen.robot_description);
`tf_static` (transient local) with every fixed joint; and `tf` with every movable joint of the
newest `joint_states` (merged by name: the jaws may come from another publisher), at most
`tf_rate` per second of the node's clock, stamped with the joint state's stamp. The bar's frame
`bar` (its centre, z along it towards the top end) goes on `tf` relative to `gripper_contact` from
the tracker's `regrasp/object_state` (y is the top end above the contact point, so the centre is
y - L/2 above it): what the robot knows, never ground truth. Names are relative (namespaces work).

Parameters: arm (planar3 | iiwa), tf_rate [Hz], and the sections bar and camera (the camera's
distance from the contact point follows them as in the simulator). All are read-only but tf_rate,
which takes effect when set (`ros2 param set /robot_state tf_rate 30`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from regrasp_common import qos, topics
from regrasp_common.diagnostics import OK, WARN, NodeDiagnostics, Status
from regrasp_common.node_main import run_node
from regrasp_common.params import declare_parameters, declare_section
from regrasp_common.spec import spec
from regrasp_common.stamps import now_seconds
from regrasp_common.throttle import Throttle
from regrasp_description import ARMS, TIP_FRAME
from regrasp_description.kinematic_tree import KinematicTree
from regrasp_description.urdf_gen import camera_distance, robot_description
from regrasp_interfaces.msg import ObjectState

NODE_NAME = "robot_state"
BAR_FRAME = "bar"
# Latched, as robot_state_publisher and tf2's static broadcaster offer them.
LATCHED = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
TF_QOS = QoSProfile(
    depth=100,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)


def transform_msg(parent, child, xyz, quat, stamp) -> TransformStamped:
    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id = parent
    t.child_frame_id = child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = (
        float(v) for v in xyz
    )
    r = t.transform.rotation
    r.x, r.y, r.z, r.w = (float(v) for v in quat)
    return t


@dataclass(frozen=True)
class RobotStateParameters:
    """The node's own parameters."""

    arm: str = spec("Arm model", default="planar3", choices=ARMS)
    tf_rate: float = spec(
        "Most /tf messages per second of the node's clock", unit="Hz", lo=1.0, hi=1e4, default=100.0
    )


class RobotStateNode(Node):
    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        own = declare_parameters(self, RobotStateParameters, live={"tf_rate": self._set_tf_rate})
        arm = own.arm
        self.bar = declare_section(self, "bar")
        cam = declare_section(self, "camera")
        distance = camera_distance(self.bar.length, self.bar.radius, cam.fov, cam.framing_margin)
        self.description = robot_description(arm, distance)
        self.tree = KinematicTree.from_urdf(self.description)
        self.positions: dict[str, float] = {}
        self.bar_y: float | None = None
        self.throttle = Throttle(own.tf_rate)
        self.sent = 0

        self.desc_pub = self.create_publisher(String, topics.ROBOT_DESCRIPTION, LATCHED)
        self.static_pub = self.create_publisher(TFMessage, topics.TF_STATIC, LATCHED)
        self.tf_pub = self.create_publisher(TFMessage, topics.TF, TF_QOS)
        self.create_subscription(JointState, topics.JOINT_STATES, self.on_joint_states, qos.CONTROL)
        self.create_subscription(
            ObjectState, topics.OBJECT_STATE, self.on_object_state, qos.CONTROL
        )
        self.desc_pub.publish(String(data=self.description))
        stamp = self.get_clock().now().to_msg()
        self.static_pub.publish(
            TFMessage(transforms=[transform_msg(*t, stamp) for t in self.tree.static_transforms()])
        )
        self.diagnostics = NodeDiagnostics(self)
        self.diagnostics.add("tf", self.status)
        self.get_logger().info(
            f"robot model of '{arm}' ({len(self.tree.movable)} movable, {len(self.tree.fixed)} "
            f"fixed joints, camera {distance:.3f} m from the contact point), /tf at most "
            f"{own.tf_rate} Hz"
        )

    def _set_tf_rate(self, rate: float) -> None:
        """tf_rate set at run time: the /tf throttle takes the new rate from the next message."""
        self.throttle = Throttle(rate)
        self.get_logger().info(f"/tf at most {rate} Hz")

    def on_object_state(self, msg: ObjectState) -> None:
        self.bar_y = float(msg.y) if msg.valid and math.isfinite(msg.y) else None

    def on_joint_states(self, msg: JointState) -> None:
        for name, q in zip(msg.name, msg.position, strict=False):
            self.positions[name] = float(q)
        now = now_seconds(self)
        if not self.throttle.ready(now):
            return
        stamp = msg.header.stamp
        tfs = [transform_msg(*t, stamp) for t in self.tree.transforms(self.positions)]
        if self.bar_y is not None:
            up = self.bar_y - self.bar.length / 2.0
            tfs.append(transform_msg(TIP_FRAME, BAR_FRAME, (0.0, 0.0, up), (0, 0, 0, 1), stamp))
        self.tf_pub.publish(TFMessage(transforms=tfs))
        self.sent += 1

    def status(self) -> Status:
        values = {
            "tf_messages": self.sent,
            "joints_known": len([j for j in self.tree.movable if j.name in self.positions]),
            "joints": len(self.tree.movable),
            "bar_tracked": self.bar_y is not None,
        }
        if values["joints_known"] < values["joints"]:
            return Status(WARN, "no position yet for some joints", values)
        return Status(OK, "publishing", values)


def main(args=None) -> int:
    return run_node(RobotStateNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

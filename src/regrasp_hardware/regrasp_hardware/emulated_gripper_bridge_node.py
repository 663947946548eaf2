"""EmulatedGripperBridgeNode: closes the loop between the emulated MX-106 bus and the simulator.

- Each goal-current write the driver makes on the emulated bus -> the motors' torques through the
  calibration -> the pads' forces (torque / jaws.lever_arm: the jaw joints' efforts, N, the unit
  of gripper_controller/commands) -> std_msgs/Float64MultiArray on `sim_commands_topic` (the
  simulator's remapped jaw command topic), so the simulated jaws feel what the servos would
  produce.
- The simulator's /joint_states (jaw joints only) -> the emulated servos' Present Position/Velocity,
  so the driver reads the simulated jaws back over the bus.
- When the bus has been quiet for KEEPALIVE_S of wall time (the driver died, the bus went silent or
  away), every simulator joint state also brings the motors' present pad forces: a motor keeps
  producing its torque whether or not anyone talks to it, and the simulated jaws feel that (not the
  simulator's own hold on silence).
Only for the emulated demo and tests; in-process with an EmulatedGripperBus (its callbacks run on
the emulator's thread and publish from there).
"""

from __future__ import annotations

import time

from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from regrasp_common import topics
from regrasp_common.qos import CONTROL
from regrasp_hardware.emulated_gripper import SIM_GRIPPER_COMMANDS, EmulatedGripperBus

# Wall time without a goal write after which each simulator joint state brings the motors' forces
# (the simulator's lockstep_timeout: shorter would put extra jaw commands into a slow lockstep).
KEEPALIVE_S = 0.5


class EmulatedGripperBridgeNode(Node):
    def __init__(
        self,
        emulated: EmulatedGripperBus,
        *,
        sim_commands_topic: str = SIM_GRIPPER_COMMANDS,
        sim_joint_states_topic: str = topics.JOINT_STATES,
        **kwargs,
    ):
        super().__init__("emulated_gripper_bridge", **kwargs)
        self.emulated = emulated
        self.joint_names = list(emulated.hw.joint_names)
        self.sim_pub = self.create_publisher(Float64MultiArray, sim_commands_topic, CONTROL)
        self.create_subscription(JointState, sim_joint_states_topic, self._on_joint_states, CONTROL)
        self._closed = False
        self._last_goal = time.monotonic()
        emulated.add_goal_listener(self._on_goal)

    def _on_goal(self, efforts: list[float]) -> None:
        # Runs on the emulator's thread, which may still answer the driver's last writes
        # (torque off at shutdown) after this node is closed.
        if self._closed:
            return
        self._last_goal = time.monotonic()
        self.sim_pub.publish(Float64MultiArray(data=[float(f) for f in efforts]))

    def close(self) -> None:
        self._closed = True

    def _on_joint_states(self, msg: JointState) -> None:
        index = {n: k for k, n in enumerate(msg.name)}
        if not all(n in index for n in self.joint_names) or len(msg.position) < len(msg.name):
            return  # another publisher's JointState (e.g. the arm only)
        pos = [msg.position[index[n]] for n in self.joint_names]
        vel = [
            msg.velocity[index[n]] if len(msg.velocity) == len(msg.name) else 0.0
            for n in self.joint_names
        ]
        self.emulated.feed_jaw_motion(pos, vel)
        if not self._closed and time.monotonic() - self._last_goal > KEEPALIVE_S:
            efforts = self.emulated.jaw_efforts()
            self.sim_pub.publish(Float64MultiArray(data=[float(f) for f in efforts]))

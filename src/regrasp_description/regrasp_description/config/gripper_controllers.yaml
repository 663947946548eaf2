# ros2_control controllers of the two-jaw gripper on ROBOTIS's Dynamixel hardware interface (the
# ros2_control block of urdf/gripper.xacro: `xacro <arm>_gripper.urdf.xacro ros2_control:=true`).
# gripper_controller takes std_msgs/Float64MultiArray on gripper_controller/commands, one effort
# per jaw in the joints' order below, in the unit of a prismatic joint's effort: N, positive
# closes. joint_state_broadcaster publishes the jaws' efforts (N) on joint_states.
controller_manager:
  ros__parameters:
    update_rate: 500  # Hz: the Dynamixel bus cycle (hardware.cycle_rate of config/hardware_mx106.yaml)
    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster
    gripper_controller:
      type: effort_controllers/JointGroupEffortController

gripper_controller:
  ros__parameters:
    joints:
      - jaw_left_joint
      - jaw_right_joint

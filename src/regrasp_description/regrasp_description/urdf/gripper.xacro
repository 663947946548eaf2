<?xml version="1.0"?>
<!-- The two-jaw gripper, its eye-in-hand camera and its ros2_control description: xacro macros
     (xacro from PyPI or ROS). One source for every URDF of regrasp: the simulator's and
     pinocchio's files (urdf/*_gripper.urdf, written by `python -m regrasp_description.urdf_gen`)
     and /robot_description (regrasp_description.urdf_gen.robot_description) expand them.

     Frames (REP 103, z up). `gripper_contact` is the midpoint between the jaw pads: x the approach
     direction, y the closing axis, z up; the bar is held along z. The jaws are prismatic joints
     jaw_left_joint (pad at +y) and jaw_right_joint (pad at -y): position in m, 0 fully open,
     positive closes; effort in N, the pad's force along the joint axis. Each pad's front face
     (towards +x, where the camera looks from) is the pure green contact marker, centred on the
     contact height. SI units throughout. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <xacro:property name="regrasp_dark" value="0.15 0.15 0.17 1"/>
  <xacro:property name="regrasp_green" value="0 1 0 1"/>

  <!-- A solid box's inertia about its centre. -->
  <xacro:macro name="regrasp_box_inertial" params="m sx sy sz cx cy cz">
    <inertial>
      <origin xyz="${cx} ${cy} ${cz}" rpy="0 0 0"/>
      <mass value="${m}"/>
      <inertia ixx="${m * (sy * sy + sz * sz) / 12}" ixy="0" ixz="0"
               iyy="${m * (sx * sx + sz * sz) / 12}" iyz="0"
               izz="${m * (sx * sx + sy * sy) / 12}"/>
    </inertial>
  </xacro:macro>

  <!-- A box link: inertia, one visual, a collision shape when collision is true. -->
  <xacro:macro name="regrasp_box_link" params="name m sx sy sz cx cy cz collision:=false">
    <link name="${name}">
      <xacro:regrasp_box_inertial m="${m}" sx="${sx}" sy="${sy}" sz="${sz}" cx="${cx}" cy="${cy}" cz="${cz}"/>
      <visual>
        <origin xyz="${cx} ${cy} ${cz}" rpy="0 0 0"/>
        <geometry><box size="${sx} ${sy} ${sz}"/></geometry>
        <material name="${name}_mat"><color rgba="${regrasp_dark}"/></material>
      </visual>
      <xacro:if value="${collision}">
        <collision>
          <origin xyz="${cx} ${cy} ${cz}" rpy="0 0 0"/>
          <geometry><box size="${sx} ${sy} ${sz}"/></geometry>
        </collision>
      </xacro:if>
    </link>
  </xacro:macro>

  <!-- One jaw: its prismatic joint on the palm and its link (frame on the pad's inner face
       centre; the pad lies outwards of it). side: 1 for the left jaw (+y), -1 for the right. -->
  <xacro:macro name="regrasp_jaw" params="joint link side wrist_to_contact open_half_width pad_depth pad_thickness pad_height jaw_mass jaw_force_limit jaw_velocity_limit finger_len">
    <joint name="${joint}" type="prismatic">
      <parent link="gripper_palm"/>
      <child link="${link}"/>
      <origin xyz="${wrist_to_contact} ${side * open_half_width} 0" rpy="0 0 0"/>
      <axis xyz="0 ${-side} 0"/>
      <limit lower="0" upper="${open_half_width}" effort="${jaw_force_limit}" velocity="${jaw_velocity_limit}"/>
      <dynamics damping="0" friction="0"/>
    </joint>
    <link name="${link}">
      <xacro:regrasp_box_inertial m="${jaw_mass}" sx="${pad_depth}" sy="${pad_thickness}" sz="${pad_height}"
                                  cx="0" cy="${side * pad_thickness / 2}" cz="0"/>
      <visual>
        <origin xyz="0 ${side * pad_thickness / 2} 0" rpy="0 0 0"/>
        <geometry><box size="${pad_depth} ${pad_thickness} ${pad_height}"/></geometry>
        <material name="${link}_mat"><color rgba="${regrasp_dark}"/></material>
      </visual>
      <visual>
        <origin xyz="${-pad_depth / 2 - finger_len / 2} ${side * pad_thickness / 2} 0" rpy="0 0 0"/>
        <geometry><box size="${finger_len} ${pad_thickness} 0.02"/></geometry>
        <material name="${link}_finger_mat"><color rgba="${regrasp_dark}"/></material>
      </visual>
      <visual>
        <origin xyz="${pad_depth / 2 + 0.0005} ${side * pad_thickness / 2} 0" rpy="0 0 0"/>
        <geometry><box size="0.001 ${pad_thickness} ${pad_height}"/></geometry>
        <material name="${link}_marker_mat"><color rgba="${regrasp_green}"/></material>
      </visual>
      <collision>
        <origin xyz="0 ${side * pad_thickness / 2} 0" rpy="0 0 0"/>
        <geometry><box size="${pad_depth} ${pad_thickness} ${pad_height}"/></geometry>
      </collision>
    </link>
  </xacro:macro>

  <!-- The gripper on `parent` (its frame there: x approach, z up), metres, kg, N, m/s. The
       defaults are regrasp_description.urdf_gen.DEFAULT_JAW's (a test checks that they agree). -->
  <xacro:macro name="regrasp_gripper" params="parent xyz:='0 0 0' rpy:='0 0 0' wrist_to_contact:=0.15 open_half_width:=0.03 pad_depth:=0.03 pad_thickness:=0.012 pad_height:=0.03 jaw_mass:=0.05 jaw_force_limit:=500.0 jaw_velocity_limit:=1.0">
    <!-- the palm box spans x in [0.01, 0.05] of the palm frame -->
    <xacro:property name="finger_len" value="${wrist_to_contact - pad_depth / 2 - 0.05}"/>
    <joint name="gripper_mount_joint" type="fixed">
      <parent link="${parent}"/>
      <child link="gripper_palm"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
    </joint>
    <xacro:regrasp_box_link name="gripper_palm" m="0.3" sx="0.04" sy="${2 * (open_half_width + pad_thickness) + 0.02}" sz="0.04"
                            cx="0.03" cy="0" cz="0"/>
    <joint name="gripper_contact_joint" type="fixed">
      <parent link="gripper_palm"/>
      <child link="gripper_contact"/>
      <origin xyz="${wrist_to_contact} 0 0" rpy="0 0 0"/>
    </joint>
    <link name="gripper_contact">
      <inertial>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <mass value="0.001"/>
        <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/>
      </inertial>
    </link>
    <xacro:regrasp_jaw joint="jaw_left_joint" link="jaw_left" side="1" wrist_to_contact="${wrist_to_contact}"
                       open_half_width="${open_half_width}" pad_depth="${pad_depth}" pad_thickness="${pad_thickness}"
                       pad_height="${pad_height}" jaw_mass="${jaw_mass}" jaw_force_limit="${jaw_force_limit}"
                       jaw_velocity_limit="${jaw_velocity_limit}" finger_len="${finger_len}"/>
    <xacro:regrasp_jaw joint="jaw_right_joint" link="jaw_right" side="-1" wrist_to_contact="${wrist_to_contact}"
                       open_half_width="${open_half_width}" pad_depth="${pad_depth}" pad_thickness="${pad_thickness}"
                       pad_height="${pad_height}" jaw_mass="${jaw_mass}" jaw_force_limit="${jaw_force_limit}"
                       jaw_velocity_limit="${jaw_velocity_limit}" finger_len="${finger_len}"/>
  </xacro:macro>

  <!-- The eye-in-hand camera's frames on gripper_contact (REP 103 / REP 105): it sits `distance`
       m along the approach axis x and looks back at the contact point. camera_link (x forward,
       y left, z up) is gripper_contact turned by pi about z; camera_optical_frame (z forward,
       x right, y down, as sensor_msgs/Image and CameraInfo are) is camera_link turned by rpy
       (-pi/2, 0, -pi/2). Links without inertia: for the robot model and TF, not the simulator
       (PyBullet would give a massless link 1 kg). -->
  <xacro:macro name="regrasp_camera" params="distance">
    <joint name="camera_link_joint" type="fixed">
      <parent link="gripper_contact"/>
      <child link="camera_link"/>
      <origin xyz="${distance} 0 0" rpy="0 0 ${pi}"/>
    </joint>
    <link name="camera_link"/>
    <joint name="camera_optical_frame_joint" type="fixed">
      <parent link="camera_link"/>
      <child link="camera_optical_frame"/>
      <origin xyz="0 0 0" rpy="${-pi / 2} 0 ${-pi / 2}"/>
    </joint>
    <link name="camera_optical_frame"/>
  </xacro:macro>

  <!-- The jaws on ROBOTIS's Dynamixel hardware interface for ros2_control
       (dynamixel_hardware_interface/DynamixelHardware, github.com/ROBOTIS-GIT/dynamixel_hardware_interface):
       two MX-106(2.0) servos in current control (Operating Mode 0), each jaw joint commanded
       and read by effort in N. The interface maps joints and servos by one linear matrix per
       direction for every interface, so this description carries effort only: a joint's N to
       the servo's Goal Current in raw units (3.36 mA each) is lever_arm / (torque_per_amp *
       0.00336) with the servo's direction sign, and Present Current back the inverse. The
       default torque_per_amp is the last point of the default current/torque calibration (6.8
       N m at 5.2 A, regrasp_common.sections.hardware); regrasp's own Dynamixel node uses the
       whole table. Controllers: config/gripper_controllers.yaml (gripper_controller takes
       Float64MultiArray on gripper_controller/commands, one effort per jaw). -->
  <xacro:macro name="regrasp_gripper_ros2_control" params="name:=regrasp_gripper port_name:=/dev/ttyUSB0 baud_rate:=1000000 left_id:=1 right_id:=2 left_direction:=1 right_direction:=-1 lever_arm:=0.05 torque_per_amp:=1.3076923076923077 error_timeout_ms:=500">
    <xacro:property name="n_to_units" value="${lever_arm / (torque_per_amp * 0.00336)}"/>
    <ros2_control name="${name}" type="system">
      <hardware>
        <plugin>dynamixel_hardware_interface/DynamixelHardware</plugin>
        <param name="port_name">${port_name}</param>
        <param name="baud_rate">${baud_rate}</param>
        <param name="dynamixel_model_folder">/param/dxl_model</param>
        <param name="number_of_joints">2</param>
        <param name="number_of_transmissions">2</param>
        <param name="transmission_to_joint_matrix">${left_direction / n_to_units}, 0, 0, ${right_direction / n_to_units}</param>
        <param name="joint_to_transmission_matrix">${left_direction * n_to_units}, 0, 0, ${right_direction * n_to_units}</param>
        <param name="error_timeout_ms">${error_timeout_ms}</param>
        <param name="disable_torque_at_init">false</param>
      </hardware>
      <joint name="jaw_left_joint">
        <command_interface name="effort"/>
        <state_interface name="effort"/>
      </joint>
      <joint name="jaw_right_joint">
        <command_interface name="effort"/>
        <state_interface name="effort"/>
      </joint>
      <gpio name="dxl${left_id}">
        <param name="type">dxl</param>
        <param name="ID">${left_id}</param>
        <command_interface name="Goal Current"/>
        <state_interface name="Present Current"/>
        <state_interface name="Hardware Error Status"/>
        <param name="Operating Mode">0</param>
      </gpio>
      <gpio name="dxl${right_id}">
        <param name="type">dxl</param>
        <param name="ID">${right_id}</param>
        <command_interface name="Goal Current"/>
        <state_interface name="Present Current"/>
        <state_interface name="Hardware Error Status"/>
        <param name="Operating Mode">0</param>
      </gpio>
    </ros2_control>
  </xacro:macro>
</robot>

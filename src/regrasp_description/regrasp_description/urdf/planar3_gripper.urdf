<?xml version="1.0" ?>
<!-- Generated from planar3_gripper.urdf.xacro by regrasp_description.urdf_gen; do not edit. -->
<robot name="planar3_gripper">
  <link name="world"/>
  <joint name="base_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="base_link">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.5"/>
      <mass value="20.0"/>
      <inertia ixx="1.6906666666666668" ixy="0" ixz="0" iyy="1.6906666666666668" iyz="0" izz="0.047999999999999994"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.5"/>
      <geometry>
        <box size="0.12 0.12 1.0"/>
      </geometry>
      <material name="base_link_mat">
        <color rgba="0.15 0.15 0.17 1"/>
      </material>
    </visual>
  </link>
  <joint name="shoulder_joint" type="revolute">
    <parent link="base_link"/>
    <child link="upper_arm"/>
    <origin rpy="0 0 0" xyz="0 0 1.0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="2000.0" lower="-3.141592653589793" upper="3.141592653589793" velocity="20.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin rpy="0 0 0" xyz="0.275 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0018000000000000002" ixy="0" ixz="0" iyy="0.07652500000000001" iyz="0" izz="0.07652500000000001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0.275 0 0"/>
      <geometry>
        <box size="0.55 0.06 0.06"/>
      </geometry>
      <material name="upper_arm_mat">
        <color rgba="0.15 0.15 0.17 1"/>
      </material>
    </visual>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin rpy="0 0 0" xyz="0.55 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="1000.0" lower="-3.141592653589793" upper="3.141592653589793" velocity="20.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin rpy="0 0 0" xyz="0.275 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.051016666666666675" iyz="0" izz="0.051016666666666675"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0.275 0 0"/>
      <geometry>
        <box size="0.55 0.06 0.06"/>
      </geometry>
      <material name="forearm_mat">
        <color rgba="0.15 0.15 0.17 1"/>
      </material>
    </visual>
  </link>
  <joint name="wrist_pitch_joint" type="revolute">
    <parent link="forearm"/>
    <child link="wrist"/>
    <origin rpy="0 0 0" xyz="0.55 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="300.0" lower="-3.141592653589793" upper="3.141592653589793" velocity="20.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="wrist">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00016" ixy="0" ixz="0" iyy="9.999999999999999e-05" iyz="0" izz="9.999999999999999e-05"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.02 0.04 0.04"/>
      </geometry>
      <material name="wrist_mat">
        <color rgba="0.15 0.15 0.17 1"/>
      </material>
    </visual>
  </link>
  <joint name="gripper_mount_joint" type="fixed">
    <parent link="wrist"/>
    <child link="gripper_palm"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="gripper_palm">
    <inertial>
      <origin rpy="0 0 0" xyz="0.03 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003104" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="0.0003104"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0.03 0 0"/>
      <geometry>
        <box size="0.04 0.104 0.04"/>
      </geometry>
      <material name="gripper_palm_mat">
        <color rgba="0.15 0.15 0.17 1"/>
      </material>
    </visual>
  </link>
  <joint name="gripper_contact_joint" type="fixed">
    <parent link="gripper_palm"/>
    <child link="gripper_contact"/>
    <origin rpy="0 0 0" xyz="0.15 0 0"/>
  </joint>
  <link name="gripper_contact">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/>
    </inertial>
  </link>
  <joint name="jaw_left_joint" type="prismatic">
    <parent link="gripper_palm"/>
    <child link="jaw_left"/>
    <origin rpy="0 0 0" xyz="0.15 0.03 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="500.0" lower="0" upper="0.03" velocity="1.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="jaw_left">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.006 0"/>
      <mass value="0.05"/>
      <inertia ixx="4.35e-06" ixy="0" ixz="0" iyy="7.5e-06" iyz="0" izz="4.35e-06"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0.006 0"/>
      <geometry>
        <box size="0.03 0.012 0.03"/>
      </geometry>
      <material name="jaw_left_mat">
        <color rgba="0.15 0.15 0.17 1"/>
      </material>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.0575 0.006 0"/>
      <geometry>
        <box size="0.085 0.012 0.02"/>
      </geometry>
      <material name="jaw_left_finger_mat">
        <color rgba="0.15 0.15 0.17 1"/>
      </material>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0155 0.006 0"/>
      <geometry>
        <box size="0.001 0.012 0.03"/>
      </geometry>
      <material name="jaw_left_marker_mat">
        <color rgba="0 1 0 1"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0.006 0"/>
      <geometry>
        <box size="0.03 0.012 0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="jaw_right_joint" type="prismatic">
    <parent link="gripper_palm"/>
    <child link="jaw_right"/>
    <origin rpy="0 0 0" xyz="0.15 -0.03 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="500.0" lower="0" upper="0.03" velocity="1.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="jaw_right">
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.006 0"/>
      <mass value="0.05"/>
      <inertia ixx="4.35e-06" ixy="0" ixz="0" iyy="7.5e-06" iyz="0" izz="4.35e-06"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 -0.006 0"/>
      <geometry>
        <box size="0.03 0.012 0.03"/>
      </geometry>
      <material name="jaw_right_mat">
        <color rgba="0.15 0.15 0.17 1"/>
      </material>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.0575 -0.006 0"/>
      <geometry>
        <box size="0.085 0.012 0.02"/>
      </geometry>
      <material name="jaw_right_finger_mat">
        <color rgba="0.15 0.15 0.17 1"/>
      </material>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0155 -0.006 0"/>
      <geometry>
        <box size="0.001 0.012 0.03"/>
      </geometry>
      <material name="jaw_right_marker_mat">
        <color rgba="0 1 0 1"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 -0.006 0"/>
      <geometry>
        <box size="0.03 0.012 0.03"/>
      </geometry>
    </collision>
  </link>
</robot>

<?xml version="1.0" ?>
<!-- Generated from iiwa_gripper.urdf.xacro by regrasp_description.urdf_gen; do not edit. -->
<robot name="iiwa_gripper">
  <link name="world"/>
  <joint name="pedestal_joint" type="fixed">
    <parent link="world"/>
    <child link="lbr_iiwa_link_0"/>
    <origin rpy="0 0 0" xyz="0 0 0.6"/>
  </joint>
  <link name="lbr_iiwa_link_0">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.1 0 0.07"/>
      <mass value="5.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_0.obj"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.2 0.2 0.2 1.0"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_0.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="lbr_iiwa_joint_1" type="revolute">
    <parent link="lbr_iiwa_link_0"/>
    <child link="lbr_iiwa_link_1"/>
    <origin rpy="0 0 0" xyz="0 0 0.1575"/>
    <axis xyz="0 0 1"/>
    <limit effort="2000.0" lower="-2.96705972839" upper="2.96705972839" velocity="20.0"/>
    <dynamics damping="0"/>
  </joint>
  <link name="lbr_iiwa_link_1">
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.03 0.12"/>
      <mass value="4"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_1.obj"/>
      </geometry>
      <material name="iiwa_blue">
        <color rgba="0.5 0.7 1.0 1.0"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_1.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="lbr_iiwa_joint_2" type="revolute">
    <parent link="lbr_iiwa_link_1"/>
    <child link="lbr_iiwa_link_2"/>
    <origin rpy="1.57079632679   0 3.14159265359" xyz="0 0 0.2025"/>
    <axis xyz="0 0 1"/>
    <limit effort="2000.0" lower="-2.09439510239" upper="2.09439510239" velocity="20.0"/>
    <dynamics damping="0"/>
  </joint>
  <link name="lbr_iiwa_link_2">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0003 0.059 0.042"/>
      <mass value="4"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.044"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_2.obj"/>
      </geometry>
      <material name="iiwa_blue">
        <color rgba="0.5 0.7 1.0 1.0"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_2.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="lbr_iiwa_joint_3" type="revolute">
    <parent link="lbr_iiwa_link_2"/>
    <child link="lbr_iiwa_link_3"/>
    <origin rpy="1.57079632679 0 3.14159265359" xyz="0 0.2045 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="2000.0" lower="-2.96705972839" upper="2.96705972839" velocity="20.0"/>
    <dynamics damping="0"/>
  </joint>
  <link name="lbr_iiwa_link_3">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.03 0.13"/>
      <mass value="3"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.01"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_3.obj"/>
      </geometry>
      <material name="iiwa_orange">
        <color rgba="1.0 0.423529411765 0.0392156862745 1.0"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_3.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="lbr_iiwa_joint_4" type="revolute">
    <parent link="lbr_iiwa_link_3"/>
    <child link="lbr_iiwa_link_4"/>
    <origin rpy="1.57079632679 0 0" xyz="0 0 0.2155"/>
    <axis xyz="0 0 1"/>
    <limit effort="2000.0" lower="-2.09439510239" upper="2.09439510239" velocity="20.0"/>
    <dynamics damping="0"/>
  </joint>
  <link name="lbr_iiwa_link_4">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.067 0.034"/>
      <mass value="2.7"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.029"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_4.obj"/>
      </geometry>
      <material name="iiwa_blue">
        <color rgba="0.5 0.7 1.0 1.0"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_4.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="lbr_iiwa_joint_5" type="revolute">
    <parent link="lbr_iiwa_link_4"/>
    <child link="lbr_iiwa_link_5"/>
    <origin rpy="-1.57079632679 3.14159265359 0" xyz="0 0.1845 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="2000.0" lower="-2.96705972839" upper="2.96705972839" velocity="20.0"/>
    <dynamics damping="0"/>
  </joint>
  <link name="lbr_iiwa_link_5">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0001 0.021 0.076"/>
      <mass value="1.7"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_5.obj"/>
      </geometry>
      <material name="iiwa_blue">
        <color rgba="0.5 0.7 1.0 1.0"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_5.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="lbr_iiwa_joint_6" type="revolute">
    <parent link="lbr_iiwa_link_5"/>
    <child link="lbr_iiwa_link_6"/>
    <origin rpy="1.57079632679 0 0" xyz="0 0 0.2155"/>
    <axis xyz="0 0 1"/>
    <limit effort="2000.0" lower="-2.09439510239" upper="2.09439510239" velocity="20.0"/>
    <dynamics damping="0"/>
  </joint>
  <link name="lbr_iiwa_link_6">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.0006 0.0004"/>
      <mass value="1.8"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0047"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_6.obj"/>
      </geometry>
      <material name="iiwa_orange">
        <color rgba="1.0 0.423529411765 0.0392156862745 1.0"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_6.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="lbr_iiwa_joint_7" type="revolute">
    <parent link="lbr_iiwa_link_6"/>
    <child link="lbr_iiwa_link_7"/>
    <origin rpy="-1.57079632679 3.14159265359 0" xyz="0 0.081 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="2000.0" lower="-3.05432619099" upper="3.05432619099" velocity="20.0"/>
    <dynamics damping="0"/>
  </joint>
  <link name="lbr_iiwa_link_7">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.02"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_7.obj"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.2 0.2 0.2 1.0"/>
      </material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/iiwa/link_7.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="gripper_mount_joint" type="fixed">
    <parent link="lbr_iiwa_link_7"/>
    <child link="gripper_palm"/>
    <origin rpy="0 -1.5707963267948966 0" xyz="0 0 0.045"/>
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

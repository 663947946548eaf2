<?xml version="1.0"?>
<!-- The planar3 arm with the two-jaw gripper (gripper_contact: x approach, z up at the start pose).

     xacro planar3_gripper.urdf.xacro [camera_distance:=M] [mesh_uri:=URI] [ros2_control:=true] ...

     The simulator's and pinocchio's model is this file expanded with mesh_uri:=../meshes/ and no
     other argument (urdf/planar3_gripper.urdf, written by `python -m regrasp_description.urdf_gen`).
     camera_distance (m, > 0): the eye-in-hand camera's frames too, as /robot_description has
     them (robot_state passes the config's distance); mesh_uri: where meshes/ of this package is
     (package://regrasp_description/meshes/ by default); ros2_control:=true: the jaws' ros2_control
     block for ROBOTIS's Dynamixel hardware interface (gripper.xacro). The jaw_* arguments are the
     gripper's geometry (regrasp_description.urdf_gen.JawGeometry). -->
<robot name="planar3_gripper" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="planar3.xacro"/>
  <xacro:arg name="mesh_uri" default="package://regrasp_description/meshes/"/>
  <xacro:arg name="camera_distance" default="0"/>
  <xacro:arg name="ros2_control" default="false"/>
  <xacro:arg name="port_name" default="/dev/ttyUSB0"/>
  <xacro:arg name="baud_rate" default="1000000"/>
  <xacro:arg name="lever_arm" default="0.05"/>
  <xacro:arg name="wrist_to_contact" default="0.15"/>
  <xacro:arg name="open_half_width" default="0.03"/>
  <xacro:arg name="pad_depth" default="0.03"/>
  <xacro:arg name="pad_thickness" default="0.012"/>
  <xacro:arg name="pad_height" default="0.03"/>
  <xacro:arg name="jaw_mass" default="0.05"/>
  <xacro:arg name="jaw_force_limit" default="500.0"/>
  <xacro:arg name="jaw_velocity_limit" default="1.0"/>

  <xacro:regrasp_planar3/>
  <xacro:regrasp_gripper parent="wrist"
                         wrist_to_contact="$(arg wrist_to_contact)" open_half_width="$(arg open_half_width)"
                         pad_depth="$(arg pad_depth)" pad_thickness="$(arg pad_thickness)" pad_height="$(arg pad_height)"
                         jaw_mass="$(arg jaw_mass)" jaw_force_limit="$(arg jaw_force_limit)"
                         jaw_velocity_limit="$(arg jaw_velocity_limit)"/>
  <xacro:if value="${$(arg camera_distance) > 0}">
    <xacro:regrasp_camera distance="$(arg camera_distance)"/>
  </xacro:if>
  <xacro:if value="$(arg ros2_control)">
    <xacro:regrasp_gripper_ros2_control port_name="$(arg port_name)" baud_rate="$(arg baud_rate)" lever_arm="$(arg lever_arm)"/>
  </xacro:if>
</robot>

<?xml version="1.0"?>
<!-- The planar 3-DOF arm of the paper's Section 5: a shoulder on a 1 m pedestal, two equal 0.55 m
     links and a wrist pitch joint, in the world x-z plane. The joints turn about -y, so a positive
     angle turns x towards z. A simulation of a fast arm: the gripper must reach about 3 m/s and
     150 m/s^2 with the bar (efforts in N m, velocities in rad/s). The arm has no collision shapes.
     Ends in the link `wrist` (x along the forearm at zero angles), where the gripper mounts. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="gripper.xacro"/>

  <xacro:macro name="regrasp_planar3_joint" params="name parent child xyz effort">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${-pi}" upper="${pi}" effort="${effort}" velocity="20.0"/>
      <dynamics damping="0" friction="0"/>
    </joint>
  </xacro:macro>

  <xacro:macro name="regrasp_planar3" params="shoulder_height:=1.0 link_length:=0.55">
    <link name="world"/>
    <joint name="base_joint" type="fixed">
      <parent link="world"/>
      <child link="base_link"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </joint>
    <xacro:regrasp_box_link name="base_link" m="20.0" sx="0.12" sy="0.12" sz="${shoulder_height}"
                            cx="0" cy="0" cz="${shoulder_height / 2}"/>
    <xacro:regrasp_planar3_joint name="shoulder_joint" parent="base_link" child="upper_arm"
                                 xyz="0 0 ${shoulder_height}" effort="2000.0"/>
    <xacro:regrasp_box_link name="upper_arm" m="3.0" sx="${link_length}" sy="0.06" sz="0.06"
                            cx="${link_length / 2}" cy="0" cz="0"/>
    <xacro:regrasp_planar3_joint name="elbow_joint" parent="upper_arm" child="forearm"
                                 xyz="${link_length} 0 0" effort="1000.0"/>
    <xacro:regrasp_box_link name="forearm" m="2.0" sx="${link_length}" sy="0.06" sz="0.06"
                            cx="${link_length / 2}" cy="0" cz="0"/>
    <xacro:regrasp_planar3_joint name="wrist_pitch_joint" parent="forearm" child="wrist"
                                 xyz="${link_length} 0 0" effort="300.0"/>
    <xacro:regrasp_box_link name="wrist" m="0.6" sx="0.02" sy="0.04" sz="0.04" cx="0" cy="0" cz="0"/>
  </xacro:macro>
</robot>

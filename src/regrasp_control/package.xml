<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>regrasp_control</name>
  <version>0.1.0</version>
  <description>The regrasp controller: ROS-free control core (friction, energy controller, clipped LQR, state machine, 1-D plant) and the supervisor, arm controller and gripper torque driver nodes.</description>
  <maintainer email="dev@regrasp.invalid">regrasp developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>regrasp_common</exec_depend>
  <exec_depend>regrasp_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>regrasp_description</exec_depend>
  <exec_depend>regrasp_perception</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- the gains are checked against python-control's lqr/dlqr -->
  <test_depend>python-control-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

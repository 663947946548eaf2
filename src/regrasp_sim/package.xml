<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>regrasp_sim</name>
  <version>0.1.0</version>
  <description>PyBullet simulator of the arm, the torque-driven jaws, the bar and a camera, with a hardware driver's ROS face.</description>
  <maintainer email="dev@regrasp.invalid">regrasp developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>regrasp_common</exec_depend>
  <exec_depend>regrasp_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>regrasp_description</exec_depend>
  <exec_depend>regrasp_perception</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

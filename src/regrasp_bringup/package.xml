<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>regrasp_bringup</name>
  <version>0.1.0</version>
  <description>Entry scripts of the regrasp suite: the regrasp command, in-process and multi-process bringup, demo, recorder, replay and reports.</description>
  <maintainer email="dev@regrasp.invalid">regrasp developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>regrasp_common</exec_depend>
  <exec_depend>regrasp_control</exec_depend>
  <exec_depend>regrasp_perception</exec_depend>
  <exec_depend>regrasp_sim</exec_depend>
  <exec_depend>regrasp_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>regrasp_description</exec_depend>
  <exec_depend>regrasp_hardware</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <!-- apsw, dask, distributed and mcap have no rosdistro key: pip installs them (README's pip
       line; test/regrasp_testing/rosdep.py) -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

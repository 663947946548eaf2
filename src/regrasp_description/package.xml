<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>regrasp_description</name>
  <version>0.1.0</version>
  <description>URDF models of the arms (3-DOF planar, KUKA iiwa 7R) with the two-jaw gripper, read by the simulator and the arm controller alike.</description>
  <maintainer email="dev@regrasp.invalid">regrasp developers</maintainer>
  <license>Apache-2.0</license>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

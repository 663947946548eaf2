"""URDF models of the arms with the gripper, for the simulator and the arm controller."""

"""Control of the regrasp: the ROS-free core (`core/`), the arm and gripper laws, and the nodes."""

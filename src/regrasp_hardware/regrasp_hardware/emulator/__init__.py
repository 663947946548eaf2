"""An emulated Protocol 2.0 bus of MX-106(2.0) servos behind a pseudo-terminal (ROS-free)."""

"""The PyBullet plant and its ROS face (see docs/sim.md)."""

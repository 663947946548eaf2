"""The camera tracker: markers in an image -> the bar's y and its rate (estimation, the pinhole
model in perspective), ROS-free but for tracker_node (docs/perception.md)."""

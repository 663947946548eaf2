"""ROS-free camera source: OpenCV capture from a V4L2 device or a video file, camera_info YAML."""

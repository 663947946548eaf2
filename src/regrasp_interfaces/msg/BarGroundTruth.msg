# Simulator ground truth, for evaluation only: no controller may use it by default.
std_msgs/Header header
# The paper's y and y_dot: the bar's top end relative to the jaws' contact point, along the bar.
float64 y
float64 y_dot
# The gripper's contact point height and vertical velocity in the world frame.
float64 gripper_height
float64 gripper_velocity
# Pose of the bar's centre in the world frame.
geometry_msgs/Pose bar_pose
# False once the bar has left the jaws (dropped).
bool in_jaws

# Vertical state of the gripper (the paper's y_w, in the arm's base frame, z up), from joint states.
std_msgs/Header header
float64 height
float64 velocity
# Pitch of the gripper about the plane's normal, radians (held constant by the arm controller).
float64 pitch
bool valid
string reason

# What the gripper torque driver did with the last normal force command.
std_msgs/Header header
float64 commanded_force
# Normal force the jaws give after the actuator limits, newtons.
float64 applied_force
# Jaw torques sent, N m, one per jaw.
float64[] jaw_torque
bool saturated
# True when no command came within the timeout and the driver holds the last clamping force.
bool holding_on_silence

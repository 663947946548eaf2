# Commanded normal force f_N of the jaws on the bar, newtons. f_N is the paper's normal force:
# the friction it can give is mu * f_N, so each of the two jaws presses with f_N / 2.
std_msgs/Header header
float64 normal_force

# The paper's simulation (Section 5) on a Franka-like arm (realism.arm_profile franka: 1.7 m/s,
# 13 m/s^2, 6500 m/s^3): the controller is told the nominal limits (gripper.max_speed, max_accel,
# brake_accel, max_jerk), so one toss rises at most about 21 mm and the goal y_d = 0.07 m from 0.05 m with a
# 10 mm catch offset takes two tosses planned up front (docs/recovery.md).
# An overlay: config/sim_paper.yaml with what is set below (`base:`); the regrasp commands, the
# nodes and load_config merge it. A tool that reads ROS 2 params files itself takes
# config/ros/sim_franka.yaml, generated from it (`make configs`). Units are SI.
base: sim_paper.yaml
/**:
  ros__parameters:
    task:
      yd: 0.07
    energy:
      offset: 0.01
      delta: 12.0
    gripper:
      max_accel: 13.0
      brake_accel: 13.0
      max_speed: 1.7
      max_jerk: 6500.0              # the profile's jerk limit: fast mode's commands ramp no faster
    supervision:
      tracking_timeout: 0.1
    controller:
      open_loop_accel: 12.0
    recovery:
      max_tosses: 4
    realism:
      arm: true
      arm_profile: franka

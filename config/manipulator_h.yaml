# The paper's hardware experiment (Section 6.2): 0.35 m PMMA bar in 3D-printed fingers on two
# Dynamixel MX-106R, camera feedback with a mean filter.
# An overlay: config/sim_paper.yaml with what is set below (`base:`); the regrasp commands, the
# nodes and load_config merge it. A tool that reads ROS 2 params files itself takes
# config/ros/manipulator_h.yaml, generated from it (`make configs`). Units are SI.
base: sim_paper.yaml
/**:
  ros__parameters:
    bar:
      length: 0.35
      mass: 0.058
      radius: 0.006
    friction:
      mu: 0.404
      nu: 0.39
    task:
      y0: 0.09
      yd: 0.11
    energy:
      offset: 0.07
      gamma: 260.0
    clqr:
      q: [50000.0, 1000.0]
      f_min: 0.05
    tracker:
      marker_length: 0.012     # the simulator's end markers: spheres of the bar's radius on the ends

# The paper's simulation (Section 5) with a camera of a USB kind: 60 Hz, 30 ms from exposure to
# delivery (docs/real_time.md). Everything else as config/sim_paper.yaml. The latency acts on the
# sensor side only (camera.latency: images delivered late with their true exposure stamp); the
# controller is told the same rate and latency (camera.rate, camera.latency: one fact), from which
# the supervisor derives its staleness limit.
# An overlay: config/sim_paper.yaml with what is set below (`base:`); the regrasp commands, the
# nodes and load_config merge it. A tool that reads ROS 2 params files itself takes
# config/ros/sim_camera60_latency30.yaml, generated from it (`make configs`). Units are SI.
base: sim_paper.yaml
/**:
  ros__parameters:
    camera:
      rate: 60.0
      latency: 0.03

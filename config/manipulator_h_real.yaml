# The paper's hardware experiment (Section 6.2) as that hardware would behave: the 0.35 m, 58 g PMMA
# bar (nu 0.39, mu 0.404) in 3D-printed fingers on two Dynamixel MX-106R, a 60 Hz camera with about
# 30 ms latency and a mean filter, a ROBOTIS Manipulator-H-like arm. Every imperfection of the
# `realism` section is on, each with its own switch (docs/hardware_models.md gives the figures and
# their sources). The controller keeps the nominal values: the bar of the paper, the camera's rate,
# the arm's nominal acceleration limit (gripper.max_accel, brake_accel) and nothing else.
# An overlay: config/manipulator_h.yaml with what is set below (`base:`); the regrasp commands, the
# nodes and load_config merge it. A tool that reads ROS 2 params files itself takes
# config/ros/manipulator_h_real.yaml, generated from it (`make configs`). Units are SI.
base: manipulator_h.yaml
/**:
  ros__parameters:
    gripper:
      max_accel: 30.0               # the arm profile's nominal limit (realism.arm_profile)
      brake_accel: 30.0
      # the MX-106 jaws told to open: 4 ms of packet latency, up to a 4 ms bus cycle, then the
      # current loop's 3 ms lag until the force is below the slip (what the controller is told)
      jaw_delay: 0.016
      # the Manipulator-H-like arm answers a command about 16 ms late (its 8 ms cycle and bus) and
      # settles over its drives' 15 ms lag: its nominal answer, half a cycle of setpoint ramp on top
      arm_delay: 0.035
    supervision:
      tracking_timeout: 0.15        # a 60 Hz camera 30 ms late, a dropped frame or two
    plant:
      dt: 0.001                      # the 1-D plant locates its switches inside a step
      camera_noise: 0.0005
      velocity_window: 3
    realism:
      arm_profile: manipulator_h
      arm: true                      # limits, 8 ms command cycle, delay, lag, gain error
      camera_latency: true           # camera.latency on the plant's camera
      camera_jitter: true
      camera_jitter_std: 0.005
      camera_noise: true             # plant.camera_noise / camera.pixel_noise
      camera_blur: true
      camera_exposure: 0.008
      camera_drops: true
      camera_drop_rate: 0.02
      camera_false_detections: true
      camera_false_rate: 0.005
      camera_false_spread: 0.02
      tracker_time: true
      tracker_time_mean: 0.003
      jaw_quantization: true
      jaw_force_step: 0.108          # N per jaw: 3.36 mA x 1.6 N m/A / 0.05 m
      jaw_friction: true
      jaw_deadband: 0.1
      jaw_hysteresis: 0.05
      jaw_lag: true
      jaw_lag_time: 0.003
      jaw_bus: true
      jaw_bus_rate: 250.0
      jaw_bus_latency: 0.004
      bar_friction_profile: true
      bar_friction_variation: 0.1
      bar_friction_wavelength: 0.08
      bar_tilt: true
      bar_tilt_max: 3.0
      tolerances: true               # the parts' figures drawn around what the controller is told
      arm_delay_tolerance: 0.3       # the drive's delay varies with its bus cycle and load
      arm_lag_tolerance: 0.3
      arm_accel_tolerance: 0.1
      jaw_delay_tolerance: 0.3       # USB latency timer, return delay
      jaw_torque_tolerance: 0.1      # torque per current: the calibration's spread
    camera:
      rate: 60.0                     # the simulator, the 1-D plant and the controller alike
      width: 640                     # VGA, as USB cameras at 30-90 frames/s come
      height: 480
      latency: 0.03
      pixel_noise: 2.0               # 8-bit units
    tracker:
      perspective: true        # the bar tilts in the pads' plane, towards or away from the camera
      tilt_filter_window: 600
      tilt_std: 0.035          # about 2 deg: the prior; the bars of this file tilt up to 3 deg
      gap_bias: 0.00342        # python -m regrasp_sim.calibration --config config/manipulator_h_real.yaml
      gap_bias_std: 0.069      # (test_sim_calibration checks both against a new calibration)

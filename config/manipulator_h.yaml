# The paper's hardware experiment (Section 6.2): 0.35 m PMMA bar in 3D-printed fingers on two
# Dynamixel MX-106R, camera feedback with a mean filter.
/**:
  ros__parameters:
    bar:
      length: 0.35
      mass: 0.058
      radius: 0.006
    friction:
      mu: 0.404
      nu: 0.39
      epsilon: 0.005
    task:
      y0: 0.09
      yd: 0.11
    energy:
      offset: 0.07
      delta: 10.0
      gamma: 260.0
    catch:
      normal_force: 9.0
      clamp_duration: 0.2
    clqr:
      q: [50000.0, 1000.0]
      r: 1.0
      f_min: 0.05
    gripper:
      max_normal_force: 60.0
      max_accel: 150.0
    loop:
      control_rate: 1000.0
    supervision:
      tracking_timeout: 0.1
    plant:
      dt: 0.0001
      duration: 5.0
    sim:
      arm: planar3
      physics_dt: 0.001
    camera:
      rate: 200.0
      width: 320
      height: 240
    tracker:
      mean_filter_window: 3
      min_valid_frames: 5
      max_jump: 0.03
      max_speed: 10.0
      marker_length: 0.02
      marker_inset: 0.01
      jaw_occlusion_length: 0.03
      scale_memory: 0.5
      publish_debug_image: false

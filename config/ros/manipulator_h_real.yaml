# Generated from config/manipulator_h_real.yaml and its base files by `make configs`; do not
# edit: change the overlay, then regenerate (test_common_config_overlays checks it).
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
      impulse_duration: 0.001
      release_tolerance: 0.0001
      max_duration: 3.0
    catch:
      normal_force: 9.0
      clamp_duration: 0.2
      arm_velocity: 0.05
      max_flight_time: 0.6
    clqr:
      q:
      - 50000.0
      - 1000.0
      r: 1.0
      f_min: 0.05
    gripper:
      max_normal_force: 60.0
      max_accel: 30.0
      brake_accel: 30.0
      hold_safety_factor: 2.0
      jaw_delay: 0.016
      arm_delay: 0.035
    loop:
      control_rate: 1000.0
    supervision:
      goal_tolerance: 0.002
      hold_tolerance: 0.0002
      rest_speed: 0.005
      settle_time: 0.3
      hold_time: 0.1
      slide_timeout: 3.0
      end_margin: 0.005
      tracking_timeout: 0.15
    plant:
      dt: 0.001
      duration: 5.0
      camera_noise: 0.0005
      velocity_window: 3
    controller:
      variant: regrasp
      open_loop_accel: 20.0
    sim:
      arm: planar3
      physics_dt: 0.001
      control_period: 0.001
      arm_command_interface: velocity
      lockstep: true
      lockstep_timeout: 0.5
      real_time_factor: 1.0
      command_timeout: 0.05
      slip_speed_threshold: 0.005
      bar_guided: true
      bar_section: cylinder
      seed: 0
    jaws:
      lever_arm: 0.05
      torque_limit: 8.4
    camera:
      rate: 60.0
      width: 640
      height: 480
      fov: 50.0
      framing_margin: 0.1
      latency: 0.03
      pixel_noise: 2.0
    tracker:
      mean_filter_window: 3
      min_valid_frames: 5
      max_jump: 0.1
      max_speed: 10.0
      marker_length: 0.012
      marker_inset: 0.0
      jaw_occlusion_length: 0.0
      scale_memory: 0.5
      scale_filter_window: 20
      publish_debug_image: false
      reliable_images: true
      perspective: true
      tilt_filter_window: 600
      tilt_std: 0.035
      gap_bias: 0.00342
      gap_bias_std: 0.069
    realism:
      arm_profile: manipulator_h
      arm: true
      camera_latency: true
      camera_jitter: true
      camera_jitter_std: 0.005
      camera_noise: true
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
      jaw_force_step: 0.108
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
      tolerances: true
      arm_delay_tolerance: 0.3
      arm_lag_tolerance: 0.3
      arm_accel_tolerance: 0.1
      jaw_delay_tolerance: 0.3
      jaw_torque_tolerance: 0.1

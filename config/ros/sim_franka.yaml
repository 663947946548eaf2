# Generated from config/sim_franka.yaml and its base files by `make configs`; do not
# edit: change the overlay, then regenerate (test_common_config_overlays checks it).
/**:
  ros__parameters:
    bar:
      length: 0.4
      mass: 0.156
      radius: 0.01
    friction:
      mu: 0.85
      nu: 0.8
      epsilon: 0.005
    task:
      y0: 0.05
      yd: 0.07
    energy:
      offset: 0.01
      delta: 12.0
      gamma: 40.0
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
      - 5000.0
      - 100.0
      r: 1.0
      f_min: 0.115
    gripper:
      max_normal_force: 60.0
      max_accel: 13.0
      brake_accel: 13.0
      hold_safety_factor: 2.0
      max_speed: 1.7
      max_jerk: 6500.0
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
      tracking_timeout: 0.1
    plant:
      dt: 0.0001
      duration: 5.0
      camera_noise: 0.0
      velocity_window: 1
    controller:
      variant: regrasp
      open_loop_accel: 12.0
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
      rate: 200.0
      width: 320
      height: 240
      fov: 50.0
      framing_margin: 0.1
      latency: 0.0
      pixel_noise: 0.0
    tracker:
      mean_filter_window: 3
      min_valid_frames: 5
      max_jump: 0.1
      max_speed: 10.0
      marker_length: 0.02
      marker_inset: 0.0
      jaw_occlusion_length: 0.0
      scale_memory: 0.5
      scale_filter_window: 20
      publish_debug_image: false
      reliable_images: true
    recovery:
      max_tosses: 4
    realism:
      arm: true
      arm_profile: franka

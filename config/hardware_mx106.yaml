# The paper's gripper (Section 6.2): two Dynamixel MX-106R(2.0) on a U2D2, 3D-printed fingers.
# Pass it after the scenario file:
#   regrasp-dynamixel-gripper --ros-args --params-file config/manipulator_h.yaml \
#       --params-file config/hardware_mx106.yaml
# Units are SI. The servos must already have these ids and baud rate (Dynamixel Wizard); the driver
# writes Operating Mode, Current Limit, Torque Enable, Bus Watchdog and Goal Current only.
/**:
  ros__parameters:
    hardware:
      gripper_port: /dev/ttyUSB0
      gripper_baudrate: 1000000
      gripper_ids: [1, 2]              # [left, right]
      gripper_direction: [1, -1]       # mirrored servos: positive current closes the left one
      gripper_zero_position: [2048, 2048]  # Present Position (ticks) with the jaw fully open
      joint_names: [jaw_left_joint, jaw_right_joint]
      # Steady torque against current, measured at the pad (lever arm x force gauge reading).
      # PLACEHOLDER values shaped like an MX-106 (dead band, then ~1.4 N m/A): measure your own,
      # the datasheet's 8.4 N m / 5.2 A is a transient stall peak (docs/hardware.md).
      calibration_current: [0.0, 0.2, 0.5, 1.0, 2.0, 3.0, 4.0, 5.2]   # A
      calibration_torque: [0.0, 0.05, 0.4, 1.1, 2.5, 3.9, 5.2, 6.8]   # N m
      current_limit: 5.2               # A, written to Current Limit (38)
      cycle_rate: 500.0                # Hz: sync write + sync read of 2 servos fit in ~1 ms at 1 Mbit/s
      cycle_on_command: false
      command_timeout: 0.1             # s
      bus_watchdog: 0.0                # s; off: a servo that loses its host keeps the grip
      release_on_stop: false           # a stopped driver leaves a clamping jaw holding
      max_comm_failures: 3
      packet_latency: 0.001            # s; set /sys/bus/usb-serial/devices/ttyUSB0/latency_timer to 1
      joint_states_topic: joint_states
      camera_source: /dev/video0
      camera_width: 320
      camera_height: 240
      camera_frame_id: camera_optical_frame
      camera_calibration: ""
      camera_loop: false
    jaws:
      lever_arm: 0.05                  # m, servo axis to the pad contact
      torque_limit: 8.4                # N m (MX-106R stall torque at 12 V)

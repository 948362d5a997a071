# Simulator parameters (ROS 2 params file; the simulator node reads it with
# --ros-args --params-file, the rclpy-free cores with SimConfig.from_file()).
# The robot itself (geometry, masses, limits) is in wheelleg_sim/urdf/wheelleg.urdf.
/**:
  ros__parameters:
    # --- Node (wheelleg_sim/sim_node.py) ------------------------------------------
    # Command/state exchange rate [Hz]. DESIGN §5: control at 500 Hz (1 kHz possible);
    # physics_rate must be a whole multiple.
    control_rate: 500.0
    # Lockstep: publish the state of step k, step when the command for k arrives.
    lockstep: true
    # Wall time to wait for that command before stepping without it [s]. Long enough
    # for a loaded 2-core machine (a controller tick takes ~1 ms).
    lockstep_timeout: 0.5
    # Free-running mode only: sim seconds per wall second [-]. The simulator steps one
    # control period per wall tick of 1 / (control_rate * real_time_factor) and never
    # steps faster to catch up (a tick missed by more than a period = an overrun).
    # Before the first command the start state is republished every lockstep_timeout.
    real_time_factor: 1.0
    # /clock publish rate [Hz of sim time]: /clock goes out when sim time crosses a
    # multiple of 1/clock_rate (and for every start state); 0 or >= control_rate =
    # every period. Each /clock costs ~20-40 us per subscriber process in the
    # simulator's publish call (measured); nodes that need sim time only coarsely
    # (planner, scenario player, controller time source) get it at 100 Hz = every 10
    # ms, Gazebo's /clock publish_rate precedent. joint_states/imu stay per period.
    clock_rate: 100.0
    # Sim time after which the node exits [s]; 0 = until stopped (start.sh passes
    # the scenario's duration).
    duration: 0.0
    # PyBullet GUI (needs a display).
    gui: false
    # Frame ids (REP-105): odometry frame, torso frame, IMU frame.
    odom_frame: "odom"
    base_frame: "base_link"
    imu_frame: "imu_link"
    gate:
      # Reuse the last valid command for this long when none or a bad one arrives
      # [s sim]: 10 control periods; then the safe command.
      hold_time: 0.02
      # Hip/knee damping of the safe command [N m s/rad]: stops the legs folding fast
      # without stiff feedback (explicit damping above ~300 is unstable at 1 kHz).
      safe_damping: 20.0
    # Deadline accounting: each period's command is FRESH (answers the newest state),
    # LATE (older, held) or SAFE; published on diagnostics, level judged on a window.
    deadline:
      # Sliding window the level is judged on [s wall]: the diagnostics period (1 Hz).
      window: 1.0
      # WARN when more than this share of the window's periods is not fresh [-]:
      # 1 % = 5 of 500 periods a second; below that a 2-core machine's scheduling
      # hiccups are noise, above it the controller is systematically late.
      warn_ratio: 0.01
      # ERROR when more than this share is not fresh [-] (10 %: the robot is then
      # controlled from old states a tenth of the time), or on any SAFE period while
      # running (the robot was not controlled at all).
      error_ratio: 0.1
    world:
      # Physics step rate [Hz]. DESIGN §5: physics at 1 kHz.
      physics_rate: 1000.0
      # Gravity magnitude along -z of the world [m/s^2]. Standard gravity.
      gravity: 9.81
      # Coulomb friction coefficient wheel/ground and wheel/obstacle [-]. Our choice:
      # rubber on a dry floor; the controller's QP uses mu for |f_x| <= mu f_z (Eq. 13).
      ground_friction: 1.0
      # Torso CoM height at the start = stand height H0 [m]. DESIGN §3 (H0 0.85 m).
      initial_torso_height: 0.85
      # Wheel axle ahead of the hip at the start, torso frame [m]. Computed with
      # Pinocchio from the URDF masses: puts the whole robot's CoM over the axles at
      # H0 (CoM 0.1 mm ahead), so the robot starts balanced (0.0 = axle under the hip).
      initial_wheel_x: 0.032
      # Box obstacles: parallel lists, one entry per box; leave them out (commented)
      # for flat ground (ROS 2 cannot type an empty list). Example, two boxes:
      # obstacle_x: [6.0, 11.0]        # near-edge distance ahead of the start [m]
      #                                # (world origin, below the torso CoM)
      # obstacle_depth: [0.3, 0.3]     # size along x [m]
      # obstacle_width: [1.0, 1.0]     # size along y, centred on y = 0 [m]
      # obstacle_height: [0.3, 0.3]    # size along z, the box stands on the ground [m]
      # IMU noise standard deviations. 0 = ideal sensor (default; the paper's Webots
      # simulation gives no sensor noise).
      imu_gyro_noise: 0.0  # angular velocity [rad/s]
      imu_accel_noise: 0.0  # specific force [m/s^2]
      imu_orientation_noise: 0.0  # orientation, per axis [rad]
      # Seed of the IMU noise generator [-]; runs are reproducible.
      noise_seed: 0

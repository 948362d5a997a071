# Simulator parameters (ROS 2 params file; the simulator node reads it with
# --ros-args --params-file, the rclpy-free cores with SimConfig.from_file()).
# The robot itself (geometry, masses, limits) is in wheelleg_description/urdf/wheelleg.urdf.
/**:
  ros__parameters:
    # --- Node (wheelleg_sim/ros/sim_node.py; when it steps: wheelleg_sim/scheduler.py) --
    # Command/state exchange rate [Hz]: control at 500 Hz (1 kHz possible);
    # physics_rate must be a whole multiple.
    control_rate: 500.0
    # Lockstep: publish the state of step k, step when the command for k arrives.
    lockstep: true
    # Lockstep: wall time to wait for that command while its commander (the publisher
    # that sent the first command) is in the ROS graph, before stepping without it [s].
    # The wait rests on the command's arrival; this bounds only a commander that hangs
    # (alive in the graph, not answering; e.g. SIGSTOP, or SIGKILL until DDS notices).
    # Generous, so that no load a machine survives reaches it: measured on 2 cores
    # (longest wait for an answer, after the first): 8 ms quiet, 48-51 ms for simulator
    # + controller and 116 ms for the whole graph (planner and scenario player at nice
    # 19) with 6 busy-loop processes (each process then gets ~1/4 of a core); 5 s is 40x
    # that. A wait beyond 1 s is a WARN on diagnostics. After a time-out, and while no
    # commander is in the graph, the simulator steps at real time (real_time_factor)
    # with the held, then the safe command, until the commander answers again.
    lockstep_timeout: 5.0
    # Republish the start state this often until the first command comes [s wall]
    # (both modes): more often than the controller's stale_timeout (0.5 s), so that a
    # controller waiting for its first plan never sees its inputs go stale.
    start_state_period: 0.1
    # Look at the publishers of joint_commands (the ROS graph) this often [s wall]: a
    # second publisher is an ERROR on diagnostics and in the log within this time.
    graph_check_period: 0.5
    # One commander: take each joint_commands message with its publisher's GID (rcl's
    # message info; rclpy Jazzy drops it, see wheelleg_ros/gid_inbox.py) and apply
    # only the commander's (what is accepted: wheelleg_sim/command_intake.py).
    # false: publishers are not told apart (reported as such).
    attribute_commands: true
    # Sim seconds per wall second [-]. Free-running: the simulator steps one control
    # period per wall tick of 1 / (control_rate * real_time_factor) and never steps
    # faster to catch up (a tick missed by more than a period = an overrun); > 0.
    # Lockstep: paced at it (a step waits for its wall tick too; late steps are caught
    # up, a schedule 0.1 s behind is re-anchored); 0 = as fast as the answers come
    # (scripts/start.sh passes 0 for a scenario run, 1.0 for --idle); without a
    # commander the simulator steps at it (at 1 if 0). 1.0 here: the node started on
    # its own runs at real time, as Gazebo does.
    real_time_factor: 1.0
    # Lockstep: sim time runs at most this far ahead of the sim time that the planner
    # and the scenario player (the lockstep peers) report they have processed, on
    # lockstep_progress (std_msgs/Header) [s of sim time]: what they send at a sim time
    # (a jump command lead_time = 0.2 s ahead, its plan) is then in the graph before
    # sim time reaches the point it is due at, whatever the machine's load
    # (wheelleg_sim/lockstep_peers.py). 0.05 s = 5 /clock periods at clock_rate 100 Hz:
    # a peer that keeps up never holds the world (it sees /clock every 10 ms); well
    # below the scenario's lead_time. A hung peer is waited for up to lockstep_timeout.
    peer_lag: 0.05
    # Lockstep: the peers sim time waits for before it starts, whether the graph shows
    # them yet or not (discovery can take seconds), comma-separated node names in each
    # robot's namespace, e.g. "planner,scenario" (scripts/start.sh passes the nodes it
    # starts); "" = only the peers found in the graph.
    lockstep_peers: ""
    # History of joint_states, imu/data, ground_truth/odom, /clock and diagnostics
    # [messages]: a reliable keep-last writer keeps the samples a subscriber has not
    # acknowledged only up to its depth (it never blocks; a stalled reader, e.g. the
    # recorder, loses the oldest). Measured in a lockstep run (RTF ~1.5, a reader of
    # depth 5000 SIGSTOPped): depth 100 lost 300-930 of the joint_states over 0.5-1 s
    # stalls, 1000 none (0.5 s and 1 s); 1000 = 2 s at 500 Hz (0.5 s at RTF 4); +1.8 MB
    # resident.
    publisher_depth: 1000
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
    # The robot's URDF [path]: "" = wheelleg_description/urdf/wheelleg.urdf (installed: the
    # package's share). Its text is latched on robot_description, from which the planner
    # and the controller derive their robot-dependent values (start.sh --urdf FILE).
    urdf: ""
    # The robots of the world, side by side (world.robot_spacing apart): [""] = one robot
    # with the node's own topic names (joint_states, ...; --namespace moves it);
    # ["robot1", "robot2", ...] = one robot per name, its topics robot1/joint_states ...
    # and frames robot1/odom ... (scripts/start.sh --robots N passes them).
    robot_namespaces: [""]
    # Frame ids: config/robot.yaml (odom_frame, base_frame, imu_frame, world_frame); with
    # several robots each is prefixed "<name>/" (robot_state_publisher's frame_prefix
    # convention), and /tf_static gives world_frame -> <name>/odom at each start.
    gate:
      # Reuse the last valid command for this long when none or a bad one arrives
      # [s sim]: 10 control periods; then the safe command.
      hold_time: 0.02
      # (the safe command's hip/knee damping: config/robot.yaml safe_damping)
    # Deadline accounting: each period's command is FRESH (answers the newest state),
    # LATE (older, held) or SAFE; published on diagnostics (wheelleg_sim/robot_report.py),
    # level judged on a window.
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
    camera:
      # A depth camera on the torso, as an Intel RealSense D435 publishes its depth stream
      # (wheelleg_sim/depth_camera.py): camera/depth/image_rect_raw (16UC1, mm, 0 = no
      # data) and camera/depth/camera_info; camera_link and camera_depth_optical_frame on
      # /tf_static. Off unless a scenario needs it (a frame costs ~0.4 ms: boxes and robot
      # rendered, the flat ground intersected exactly; scripts/bench_graph.py --camera).
      enabled: false
      rate: 30.0              # [Hz of sim time]: the D435's 30 fps depth mode
      width: 106              # [px]: the 424 x 240 depth stream with the RealSense SDK's
      height: 60              #   decimation filter (magnitude 4)
      vertical_fov: 1.012291  # [rad] 58 deg, the D435 data sheet's depth FOV (87 x 58 deg;
                              #   square pixels give 88.8 deg horizontally)
      min_range: 0.28         # [m] the data sheet's min-Z at 848 x 480
      max_range: 10.0         # [m] the data sheet's ideal range ("up to 10 m")
      mount_xyz: [0.15, 0.0, 0.1]  # [m] camera_link in base_link: at the torso's front top
      mount_pitch: 0.35       # [rad] 20 deg down: the ground from ~0.8 m to ~9 m ahead of
                              #   a torso at 0.85 m (the lower FOV edge 49 deg down)
      noise: true
      baseline: 0.05          # [m] the D435's stereo baseline (data sheet)
      native_focal: 430.0     # [px] focal length of the 848 x 480 stream (87 deg HFOV)
      subpixel: 0.08          # [px] RealSense's typical subpixel RMS (depth RMS error
                              #   Z^2 x 0.08 / (430 x 0.05) = 1.5 cm at 2 m, < 2 %: data sheet)
      dropout: 0.01           # [-] share of pixels with no depth (stereo holes)
    world:
      # Physics step rate [Hz]: 1 kHz, twice the control rate.
      physics_rate: 1000.0
      # (gravity and the ground friction: config/robot.yaml gravity, ground_friction)
      # Start pose: 0.0 = DERIVED from the robot's URDF
      # (wheelleg_sim.world.SimConfig.with_start_pose, also printed by scripts/robot_check):
      # the torso CoM at the envelope's stand height H0 (config/robot.yaml
      # envelope.design.stand_leg_extension x L + hip drop + wheel radius; 0.85 m on the
      # default robot) and the wheel axles initial_wheel_x ahead of the hips where the whole
      # robot's CoM (Pinocchio, URDF masses) is over them, so that the robot starts
      # balanced (rounded to 1e-3 L; 0.032 m on the default robot). A value > 0 [m]
      # overrides: then initial_wheel_x [m, torso frame] is used as given.
      initial_torso_height: 0.0
      initial_wheel_x: 0.0
      # Box obstacles: parallel lists, one entry per box; leave them out (commented)
      # for flat ground (ROS 2 cannot type an empty list). Example, two boxes:
      # obstacle_x: [6.0, 11.0]        # near-edge distance ahead of the start [m]
      #                                # (world origin, below the torso CoM)
      # obstacle_depth: [0.3, 0.3]     # size along x [m]
      # obstacle_width: [1.0, 1.0]     # size along y, centred on y = 0 [m]
      # obstacle_height: [0.3, 0.3]    # size along z, the box stands on the ground [m]
      # Several robots in one world (scripts/start.sh --robots N): robot k starts
      # (k - 1) x robot_spacing to the left (+y) of robot 1, each in its own lane with its
      # own copy of the boxes [m]. Our choice: 2 m, 4x the track (0.5 m), so that lanes
      # stay apart for 9 s of driving with the yaw drift measured (< 0.01 rad: < 0.15 m
      # at 15 m) and a 1 m wide box of one lane does not reach the next.
      robot_spacing: 2.0
      # --- Sensor errors. Defaults: ideal sensors (the paper's Webots simulation has no
      # sensor noise), so that the paper scenario is unchanged.
      # IMU error model: "ideal" (none) or "bmi088" (the imu_bmi088 block below). Per
      # axis, gyro and accelerometer: true + turn-on bias (drawn per run) + in-run bias
      # random walk + white noise, clipped at full scale; orientation as a 6-axis AHRS
      # gives it (roll/pitch err by the accelerometer bias / g plus low-passed gyro
      # noise, yaw drifts with the gyro's z bias). See world.ImuNoise. What the
      # estimator does about each error: wheelleg_control/estimator.py (EstimatorConfig).
      imu_noise_model: "ideal"
      # Bosch BMI088 (drones, robotics), data sheet BST-BMI088-DS001 (rev. 1.3-1.9),
      # gyroscope and accelerometer tables, typical values. White noise per sample:
      # sigma_d = density * sqrt(f_s), a sample integrating over 1/f_s; at the 500 Hz
      # control rate: gyro 2.443e-4 * sqrt(500) = 5.46e-3 rad/s (0.31 deg/s),
      # accelerometer 1.716e-3 * sqrt(500) = 0.0384 m/s^2 (3.9 mg).
      imu_bmi088:
        # 0.014 deg/s/sqrt(Hz) output noise density [rad/s/sqrt(Hz)]
        gyro_noise_density: 2.443e-4
        # zero-rate offset +-1 deg/s typical (no user offset compensation), taken as
        # the std dev of the per-run turn-on bias [rad/s]
        gyro_bias: 0.01745
        # in-run bias random walk [rad/s/sqrt(s)]: our assumption from the data sheet's
        # offset temperature drift, +-0.015 deg/s/K, for 1 K of warming per 100 s:
        # 2.62e-4 rad/s / sqrt(100 s). (Its bias stability, 2 deg/h = 9.7e-6 rad/s, is
        # smaller.) Over a 9 s run: 7.9e-5 rad/s.
        gyro_bias_walk: 2.6e-5
        # +-2000 deg/s, the widest range [rad/s]
        gyro_range: 34.91
        # 175 ug/sqrt(Hz) output noise density [m/s^2/sqrt(Hz)] (1 g = 9.80665 m/s^2)
        accel_noise_density: 1.716e-3
        # zero-g offset +-20 mg typical, as the turn-on bias std dev [m/s^2]; tilts
        # the AHRS by 0.02 rad
        accel_bias: 0.196
        # in-run bias random walk [m/s^2/sqrt(s)]: our assumption, 0.2 mg/K of offset
        # drift (not a data-sheet figure) for 1 K per 100 s: 1.96e-3 / sqrt(100 s)
        accel_bias_walk: 1.96e-4
        # +-24 g, the widest range [m/s^2] (landings reach ~10 g)
        accel_range: 235.4
        # AHRS tilt correction [s]: 1 / natural frequency of its gravity loop
        # (damping 1, with gyro bias estimation). ROS imu_complementary_filter's
        # default gain_acc 0.01 per sample at 100 Hz is the same 1 s.
        ahrs_time_constant: 1.0
      # Joint encoders: resolution 2 pi / 2^bits on every joint angle, velocities the
      # difference of two readings over the control period (the true rate plus the
      # change of the rounding error: 14 bits (a magnetic absolute encoder, e.g. AMS
      # AS5047P) at 500 Hz: steps of 0.19 rad/s, 29 mm/s of wheel speed; 19 bits (an
      # optical one): 6e-3 rad/s). 0 = exact (default).
      encoder_bits: 0
      # Seed of the sensor noise generators [-]; runs are reproducible, reset() redraws
      # the same turn-on biases.
      noise_seed: 0

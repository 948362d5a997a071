# Recorder node (wheelleg_bag/wheelleg_bag/ros/recorder_node.py): records the graph to a
# rosbag2-layout MCAP bag. Every key is required (wheelleg_bag.recording.RecorderConfig;
# `ros2 param describe /recorder NAME` says what each is, its unit and range).
/**:
  ros__parameters:
    # Bag folder to create [path]; time.strftime fields are expanded at start, relative
    # paths are relative to the working directory. scripts/start.sh passes its own.
    output: "bags/%Y%m%d-%H%M%S"
    # Topics to record: full names matching include_regex ("" = all) and not matching
    # exclude_regex ("" = none), Python re.fullmatch, like rosbag2's --regex/--exclude-regex.
    include_regex: ""
    exclude_regex: ""
    # Topics subscribed at start, before any publisher exists, so that the first messages
    # of a run are not lost while DDS discovery runs (docs/interfaces.md, Topics). Relative
    # names are subscribed in each of `namespaces` (below), absolute ones once. Other
    # topics are found by polling.
    # "transient_local" (third word): latched topics, subscribed reliable/transient local
    # from the start, so their last message comes even if sent before the recorder matched.
    declared_topics:
      - "/clock rosgraph_msgs/msg/Clock"
      - "joint_states sensor_msgs/msg/JointState"
      - "imu/data sensor_msgs/msg/Imu"
      - "joint_commands sensor_msgs/msg/JointState"
      - "ground_truth/odom nav_msgs/msg/Odometry"
      - "odom nav_msgs/msg/Odometry"
      - "payload_estimate std_msgs/msg/Float64 transient_local"
      - "diagnostics diagnostic_msgs/msg/DiagnosticArray"
      - "robot_description std_msgs/msg/String transient_local"
      - "cmd_vel geometry_msgs/msg/Twist"
      - "jump_command wheelleg_msgs/msg/JumpCommand"
      - "body_reference wheelleg_msgs/msg/BodyReference"
      - "jump_status wheelleg_msgs/msg/JumpStatus"
      - "wbc/status wheelleg_msgs/msg/WbcStatus"
      - "body_plan wheelleg_msgs/msg/BodyPlan transient_local"
      - "/tf tf2_msgs/msg/TFMessage"
      - "/tf_static tf2_msgs/msg/TFMessage transient_local"
      - "/world_description std_msgs/msg/String transient_local"
    # MCAP chunk compression: none | zstd. zstd costs ~1 % CPU at the default rate and
    # shrinks the sim's messages ~3x.
    compression: "zstd"
    # Chunk size [bytes]: 768 KiB, the MCAP C++ writer's (and so rosbag2's) default.
    chunk_size: 786432
    # A chunk is closed and the file flushed at least every flush_period [s]: a kill -9
    # loses at most this much (plus the chunk being written). The sim at 500 Hz fills
    # ~0.4 MiB/s, so chunks are closed by time, not size.
    flush_period: 0.5
    # Graph polling period for new topics [s].
    discovery_period: 0.2
    # Keep-last depth of each subscription [messages]: 2 s of a 500 Hz topic. What DDS
    # delivers waits here until the recorder's loop takes it; after a stall of the
    # recorder's process (a starved nice-19 process, a SIGSTOP) its publishers resend
    # everything their histories still hold in one burst, which must fit: a stall of
    # 0.5 s at 500 Hz needs >= 250 (and the publishers a history depth >= 250 as well:
    # what a keep-last writer overwrites before the recorder acknowledges it is lost).
    subscription_depth: 1000
    # Topics published once per control period, stamped with sim time: every missing
    # control period is counted and reported (log, closing line, bag info, metrics).
    # Relative names, matched at the end of a topic's full name (any namespace).
    tick_topics: ["joint_states", "imu/data", "joint_commands", "ground_truth/odom"]
    # Namespaces of the robots [ROS namespaces] in which the relative declared_topics are
    # subscribed at start: "" = the recorder's own (one robot; start.sh --namespace moves
    # the recorder there), e.g. ['/robot1', '/robot2'] for one recorder and one bag of
    # several robots in one world (start.sh --robots N); a relative one is taken inside
    # the recorder's namespace.
    namespaces: [""]

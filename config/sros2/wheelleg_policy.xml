<?xml version="1.0" encoding="UTF-8"?>
<!-- SROS2 access-control policy of the wheelleg graph: which node may publish and
     subscribe what (one robot, no namespace; for a namespace N, put the enclaves under
     /N/... and the profiles under ns="/N"). Not usable with the PyPI wheels: their Fast
     DDS is built without DDS-Security (README, "Security"). On a full Jazzy install:
       ros2 security create_keystore keys
       ros2 security create_permission keys /wheelleg/simulator config/sros2/wheelleg_policy.xml
       (one per enclave), then run every node with the ROS argument enclave /wheelleg/NODE
       and ROS_SECURITY_KEYSTORE=keys ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce.
     The recorder subscribes to everything it records (config/recorder.yaml); the CLI
     tools (scripts/jump and scripts/drive) need an enclave of their own that may publish
     jump_command / cmd_vel and subscribe to jump_status, or call the action jump (the
     planner executes it, and subscribes wbc/status and joint_states while a goal lasts). -->
<policy version="0.2.0">
  <enclaves>
    <enclave path="/wheelleg/simulator">
      <profiles>
        <profile ns="/" node="simulator">
          <topics publish="ALLOW">
            <topic>joint_states</topic>
            <topic>imu/data</topic>
            <topic>ground_truth/odom</topic>
            <topic>/clock</topic>
            <topic>diagnostics</topic>
            <topic>robot_description</topic>
            <topic>/tf_static</topic>
            <topic>camera/depth/image_rect_raw</topic>
            <topic>camera/depth/camera_info</topic>
            <topic>/world_description</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>joint_commands</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/wheelleg/planner">
      <profiles>
        <profile ns="/" node="planner">
          <topics publish="ALLOW">
            <topic>body_plan</topic>
            <topic>body_reference</topic>
            <topic>jump_status</topic>
            <topic>diagnostics</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>robot_description</topic>
            <topic>jump_command</topic>
            <topic>cmd_vel</topic>
            <topic>payload_estimate</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
            <topic>wbc/status</topic>
            <topic>joint_states</topic>
          </topics>
          <actions execute="ALLOW">
            <action>jump</action>
          </actions>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/wheelleg/scenario">
      <profiles>
        <profile ns="/" node="scenario">
          <topics publish="ALLOW">
            <topic>cmd_vel</topic>
            <topic>jump_command</topic>
            <topic>diagnostics</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/clock</topic>
            <topic>body_plan</topic>
            <topic>jump_status</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/wheelleg/path_follower">
      <profiles>
        <profile ns="/" node="path_follower">
          <topics publish="ALLOW">
            <topic>cmd_vel</topic>
            <topic>jump_command</topic>
            <topic>followed_path</topic>
            <topic>lockstep_progress</topic>
            <topic>diagnostics</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>odom</topic>
            <topic>path</topic>
            <topic>jump_status</topic>
            <topic>body_plan</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/wheelleg/obstacle_detector">
      <profiles>
        <profile ns="/" node="obstacle_detector">
          <topics publish="ALLOW">
            <topic>obstacles</topic>
            <topic>obstacle_markers</topic>
            <topic>diagnostics</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>camera/depth/image_rect_raw</topic>
            <topic>camera/depth/camera_info</topic>
            <topic>odom</topic>
            <topic>/tf_static</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/wheelleg/controller">
      <profiles>
        <profile ns="/" node="controller">
          <topics publish="ALLOW">
            <topic>joint_commands</topic>
            <topic>wbc/status</topic>
            <topic>effort_commands</topic>
            <topic>diagnostics</topic>
            <topic>odom</topic>
            <topic>payload_estimate</topic>
            <topic>/tf</topic>
            <topic>/tf_static</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>robot_description</topic>
            <topic>joint_states</topic>
            <topic>imu/data</topic>
            <topic>body_plan</topic>
            <topic>body_reference</topic>
            <topic>/clock</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/wheelleg/recorder">
      <profiles>
        <profile ns="/" node="recorder">
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>joint_states</topic>
            <topic>imu/data</topic>
            <topic>ground_truth/odom</topic>
            <topic>/clock</topic>
            <topic>diagnostics</topic>
            <topic>robot_description</topic>
            <topic>joint_commands</topic>
            <topic>wbc/status</topic>
            <topic>body_plan</topic>
            <topic>body_reference</topic>
            <topic>jump_status</topic>
            <topic>jump_command</topic>
            <topic>cmd_vel</topic>
            <topic>/tf</topic>
            <topic>/tf_static</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>

# tf2_msgs, the interfaces of ros2/geometry2 (Jazzy), for a venv of ROS 2 PyPI wheels that
# has no tf2_msgs. Same definitions, hence the same type hashes (RIHS01) as a full install.
# Built by scripts/bootstrap.sh (step 4); colcon skips this folder (COLCON_IGNORE, see README.md).
cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TF2Error.msg"
  "msg/TFMessage.msg"
  "srv/FrameGraph.srv"
  "action/LookupTransform.action"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wheelleg_bringup</name>
  <version>0.1.0</version>
  <description>Launch files of the wheelleg graph for a full ROS 2 Jazzy install: the paper's scenario (simulator, planner, controller, scenario player, recorder) and an idle robot waiting for cmd_vel and jump commands. The parameter files are the project's config/ (installed by wheelleg_common). For recorded, reproducible runs use scripts/start.sh.</description>
  <maintainer email="dev@wheelleg.invalid">wheelleg developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>wheelleg_bag</exec_depend>
  <exec_depend>wheelleg_common</exec_depend>
  <exec_depend>wheelleg_control</exec_depend>
  <exec_depend>wheelleg_msgs</exec_depend>
  <exec_depend>wheelleg_planner</exec_depend>
  <exec_depend>wheelleg_ros</exec_depend>
  <exec_depend>wheelleg_sim</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ros2launch</exec_depend>
  <test_depend>wheelleg_description</test_depend>
  <test_depend>wheelleg_eval</test_depend>
  <test_depend>wheelleg_testing</test_depend>
  <test_depend>builtin_interfaces</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>nav_msgs</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>std_msgs</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-pybullet</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

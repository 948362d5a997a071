<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wheelleg_bag</name>
  <version>0.1.0</version>
  <description>Recording of every wheelleg run to rosbag2-layout MCAP bags; replay, recover, info and plots of a bag.</description>
  <maintainer email="dev@wheelleg.invalid">wheelleg developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>wheelleg_common</exec_depend>
  <exec_depend>wheelleg_ros</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- mcap, mcap-ros2-support, rosbags, imageio have no rosdep keys: pip (requirements.txt). -->
  <test_depend>wheelleg_msgs</test_depend>
  <test_depend>wheelleg_testing</test_depend>
  <test_depend>builtin_interfaces</test_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>std_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

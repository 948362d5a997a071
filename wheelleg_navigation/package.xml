<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wheelleg_navigation</name>
  <version>0.1.0</version>
  <description>A path follower for wheelleg: regulated pure pursuit on the robot's own odometry, with jumps at marked obstacles.</description>
  <maintainer email="dev@wheelleg.invalid">wheelleg developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>wheelleg_common</exec_depend>
  <exec_depend>wheelleg_msgs</exec_depend>
  <exec_depend>wheelleg_ros</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wheelleg_planner</name>
  <version>0.1.0</version>
  <description>Jump planner of the wheelleg robot (Xin et al. 2023, Eqs. 8-9): obstacle heights into cubic-spline torso and wheel references; node publishing body_reference and jump_status.</description>
  <maintainer email="dev@wheelleg.invalid">wheelleg developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>wheelleg_common</exec_depend>
  <exec_depend>wheelleg_description</exec_depend>
  <exec_depend>wheelleg_msgs</exec_depend>
  <exec_depend>wheelleg_ros</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>wheelleg_testing</test_depend>
  <test_depend>action_msgs</test_depend>
  <test_depend>builtin_interfaces</test_depend>
  <test_depend>python3-pybullet</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

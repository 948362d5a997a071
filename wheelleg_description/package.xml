<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wheelleg_description</name>
  <version>0.1.0</version>
  <description>The wheelleg robot's model, the ROS convention for a robot's description: its URDF, the RobotModel derived from it (geometry, masses, inertias, the leg-momentum factor, reach, natural units and the motion envelope), stances, link transforms, and geometrically scaled copies. No rclpy.</description>
  <maintainer email="dev@wheelleg.invalid">wheelleg developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>wheelleg_common</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pybullet</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wheelleg_eval</name>
  <version>0.1.0</version>
  <description>Evaluation of wheelleg: the in-process loop (simulator, planner and controller cores without DDS), the robustness battery, studies (scripts/sweep) on Dask distributed, scaled robots, the robot check, metrics from bags, the paper's figures and videos. The one package that may use the simulator, the planner and the controller together.</description>
  <maintainer email="dev@wheelleg.invalid">wheelleg developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>wheelleg_bag</exec_depend>
  <exec_depend>wheelleg_common</exec_depend>
  <exec_depend>wheelleg_control</exec_depend>
  <exec_depend>wheelleg_description</exec_depend>
  <exec_depend>wheelleg_navigation</exec_depend>
  <exec_depend>wheelleg_planner</exec_depend>
  <exec_depend>wheelleg_sim</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-pybullet</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- mcap, mcap-ros2-support, rosbags, imageio, dask/distributed (and cloudpickle, its
       serializer, in the tests) have no rosdep keys: pip (requirements.txt). -->
  <test_depend>wheelleg_testing</test_depend>
  <test_depend>wheelleg_msgs</test_depend>
  <test_depend>nav_msgs</test_depend>
  <test_depend>rclpy</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>planetary_ros</name>
  <version>0.1.0</version>
  <description>Emulated two-stage planetary gearbox vibration test rig: rig simulator,
    live spectrum analyser, MCAP bag recorder and player.</description>
  <maintainer email="maintainers@planetary-ros.example.org">planetary_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>planetary_rig_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- numba, mcap, zstandard, rosbags and rich are not declared here (not every one has a
       rosdep key): pip install -r requirements/colcon.txt (README, colcon workspace). -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

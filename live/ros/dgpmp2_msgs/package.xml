<?xml version="1.0"?>
<package format="2">
  <name>dgpmp2_msgs</name>
  <version>0.1.0</version>
  <description>The target picture dgpmp2 run takes over ROS 1: targets in the mission's local frame</description>
  <maintainer email="none@example.com">dgpmp2</maintainer>
  <license>MIT OR Apache-2.0</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>std_msgs</depend>
</package>

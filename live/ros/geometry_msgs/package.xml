<?xml version="1.0"?>
<package format="2">
  <name>geometry_msgs</name>
  <version>1.13.1</version>
  <description>geometry_msgs message definitions (a subset), from ROS 1 (BSD)</description>
  <maintainer email="none@example.com">none</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
</package>

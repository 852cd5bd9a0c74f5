<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>crazyflie_interfaces</name>
  <version>0.1.0</version>
  <description>
    The per-robot message and service types of Crazyswarm2's crazyflie_server (Takeoff, Land,
    GoTo, NotifySetpointsStop, Arm, Status, FullState), written from their field lists so that
    booby_inspection can talk to a crazyflie_server, or to its own stand-in, without
    Crazyswarm2 installed. With Crazyswarm2 installed, use its own package instead.
  </description>
  <maintainer email="dev@booby-inspection.invalid">booby_inspection developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>booby_interfaces</name>
  <version>0.1.0</version>
  <description>
    The coordination messages of booby_inspection's multi-UAV mission (protocol version 1):
    turns and log entries, decisions with their answers ahead, heartbeats, readiness, zone,
    role and plan tables, arrivals, detections, metrics. Semantic checks (ranges, cross-field
    rules) live in booby_inspection.protocol.
  </description>
  <maintainer email="dev@booby-inspection.invalid">booby_inspection developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

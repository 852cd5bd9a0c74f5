<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.0</version>
  <description>
    The one message of ROS 2 Jazzy's tf2_msgs that booby_inspection publishes (TFMessage, on
    /tf and /tf_static), written from its field list so that a machine without a ROS install
    can publish tf. The definition is the same text as Jazzy's, so its type and type hash are
    the same: RViz, Foxglove and tf2 listeners on a ROS machine read it as their own. With
    ROS 2 installed, use the distribution's tf2_msgs instead (it has the other types too).
  </description>
  <maintainer email="dev@booby-inspection.invalid">booby_inspection developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

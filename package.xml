<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>booby_inspection</name>
  <version>0.1.0</version>
  <description>
    Autonomous multi-UAV inspection of indoor pipe networks with the booby-inspired
    heuristic (Aljalaud, Kurdi, Youcef-Toumi 2023): ROS-free planner core, baselines,
    an in-process simulator and ROS 2 nodes (central_control, uav, world, metrics).
  </description>
  <maintainer email="dev@booby-inspection.invalid">booby_inspection developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <!-- The coordination messages: interfaces/booby_interfaces, built beside this package
       (README, "On a machine with ROS 2 Jazzy installed"). -->
  <exec_depend>booby_interfaces</exec_depend>
  <!-- The Crazyswarm2 backend and the stand-in crazyflie_server also need crazyflie_interfaces
       (Crazyswarm2's, or interfaces/crazyflie_interfaces); simulated missions do not. -->
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-sklearn</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- Recording (the record and foxglove options, replay) needs rosbags and foxglove-sdk,
       which have no rosdep keys: pip install rosbags foxglove-sdk (setup.py lists them). -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

cmake_minimum_required(VERSION 3.10...3.28)
project(crazyflie_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Status.msg"
  "msg/FullState.msg"
  "srv/Takeoff.srv"
  "srv/Land.srv"
  "srv/GoTo.srv"
  "srv/NotifySetpointsStop.srv"
  "srv/Arm.srv"
  DEPENDENCIES builtin_interfaces geometry_msgs std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

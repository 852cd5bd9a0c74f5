cmake_minimum_required(VERSION 3.10...3.28)
project(booby_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Answer.msg"
  "msg/Arrival.msg"
  "msg/ArrivalReport.msg"
  "msg/Decision.msg"
  "msg/Detection.msg"
  "msg/Flight.msg"
  "msg/Heartbeat.msg"
  "msg/LogBatch.msg"
  "msg/LogEntry.msg"
  "msg/LogRequest.msg"
  "msg/Loss.msg"
  "msg/Metrics.msg"
  "msg/NamedValue.msg"
  "msg/Op.msg"
  "msg/Plan.msg"
  "msg/PlanTour.msg"
  "msg/Ready.msg"
  "msg/RoleAssignment.msg"
  "msg/Roles.msg"
  "msg/Status.msg"
  "msg/Summary.msg"
  "msg/UavStatus.msg"
  "msg/Verdict.msg"
  "msg/Zones.msg"
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

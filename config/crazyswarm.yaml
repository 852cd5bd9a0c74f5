# Real-time missions with Crazyswarm2 (`booby-inspection mission --backend crazyswarm`): an
# overlay on config/mission.yaml, given as a second --params-file to every node. Units: m, s, J.
/**:
  ros__parameters:
    flight_backend: crazyswarm     # each uav flies its robot through crazyflie_server
    arrival_tolerance: 0.1         # a pose this close to a leg's goal (3-D) is its arrival
    speed_tolerance: 1.5           # world: a leg flown faster than 1.5 x speed is refused
    altitude: 1.0                  # uav: flight altitude above the pipes
    go_to_timeout_factor: 2.0      # uav: a go_to fails after 2 x its duration ...
    go_to_timeout_margin: 3.0      # ... + 3 s: the robot lands, the UAV leaves the mission
    takeoff_duration: 2.0          # uav: take-off and landing time
    report_period: 0.5             # uav: repeat an arrival report the world has not shown
    battery_margin: 100.0          # uav: J kept beyond the flight home and battery_reserve

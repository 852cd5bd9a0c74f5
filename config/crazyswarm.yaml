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
    battery_margin: 100.0          # uav: J the battery guard keeps beyond the way home
    # The plan's reserve beyond the flight home (a mission parameter): what a real aircraft
    # spends that the plan does not count (take-off, landing, hovering while it waits) and
    # what the guard keeps: at least energy_rate x (takeoff_duration + 2 x report_period) +
    # battery_margin, or the guard trips before the plan's own battery swaps.
    battery_reserve: 150.0

# Real-time missions with Crazyswarm2 (`booby-inspection mission --backend crazyswarm`): an
# overlay on config/mission.yaml, given as a second --params-file to every node. Units: m, s, J.
/**:
  ros__parameters:
    flight_backend: crazyswarm     # each uav flies its robot through crazyflie_server
    arrival_tolerance: 0.1         # a pose this close to a leg's goal (3-D) is its arrival
    speed_tolerance: 1.5           # world: a leg flown faster than 1.5 x speed is refused
    go_to_timeout_factor: 2.0      # uav: a go_to fails after 2 x its duration ...
    go_to_timeout_margin: 3.0      # ... + 3 s: the robot lands, the UAV leaves the mission
    report_period: 0.5             # uav: repeat an arrival report the world has not shown
    battery_margin: 100.0          # uav: J the battery guard keeps beyond the way home
    # How late a robot may be on its path (a mission parameter, 0.5 s in simulation): real
    # robots leave after the decision has travelled world -> uav and follow their poses; on a
    # loaded 2-core host the stand-ins ran more than 0.5 s late (two crashes in one run).
    separation_time_margin: 1.0
    # The flight altitude (inspection_altitude), take-off time (takeoff_duration) and climb
    # speed are mission parameters (config/mission.yaml): the plan flies them too.
    # The plan's reserve beyond the flight home (a mission parameter): what a real aircraft
    # spends that the plan does not count (hovering while it waits for the world) and
    # what the guard keeps: at least energy_rate x (takeoff_duration + 2 x report_period) +
    # battery_margin, or the guard trips before the plan's own battery swaps.
    battery_reserve: 150.0

# The leg the engine committed a UAV to (core.mission_log.leg_dict).
string uav                 # UAV name
int32 cell                 # goal cell, -1: home (the depot)
float64 leg_distance       # m
float64 leg_energy         # J
float64 t_depart           # s, sim time (nominal)
float64 t_arrive           # s, sim time (nominal)
float64 battery            # J left at the arrival
float64 capacity           # J, battery capacity
bool via_depot             # through the depot (battery swap)
bool relaunch              # a landed UAV re-tasked after a loss
bool return_home           # the flight home (JSON key `return`)
float64 x                  # m, the goal
float64 y                  # m, the goal

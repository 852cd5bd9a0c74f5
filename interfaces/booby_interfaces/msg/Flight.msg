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
# The airspace's share (docs/core.md "Separation"): the 3-D path the robot flies, its holds
# and its pause on the pad; a flight backend leaves at t_depart, flies path, and leaves the
# pad `pause` s after landing on it.
float64[] path             # m, [x0, y0, z0, x1, y1, z1, ...]: start, swap pad, goal, climbs
float64 hover              # J spent hovering (held) before t_depart
float64 pause              # s landed on the pad at path point pause_at (a swap's 2nd half)
int32 pause_at             # index into the path's points of that pad (-1: none)
float64[<=1] epoch_depart  # wall s of t_depart (real-time missions only)

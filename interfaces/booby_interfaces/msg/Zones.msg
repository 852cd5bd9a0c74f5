# /booby/zones (latched): central_control's zone table.
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
string map                 # the map's name
int32 n_cells              # network cells of the map
int32 k                    # zones
int32[] labels             # zone id of every cell (n_cells values, 0..k-1)
int32[] sizes              # cells per zone (k values)
float64[] centroids        # zone centroids, row-major k x 2 (m)
int64 seed                 # the mission's seed
string checksum            # SHA-256/16 of the int32 labels
string assignment_checksum # SHA-256/16 of the initial assignment's JSON
float64 planning_s         # s of central control's planning (minmax: the plan's)
string[] uavs              # the fleet's names
string planner             # booby | minmax
string plan_checksum       # minmax: the checksum of the plan on /booby/plan ('' none)

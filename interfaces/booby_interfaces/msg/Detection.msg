# /booby/detections: a defect found (world -> metrics, users).
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
string uav                 # the finder's name
int32 uav_index            # its index
int32 cell                 # network cell
int32 row                  # map image row of the cell
int32 col                  # map image column
float64 x                  # m
float64 y                  # m
float64 t                  # s, sim time of the detection
int32 found                # defects found so far
int32 total                # defects hidden in the map

# /booby/metrics (latched): the mission's metrics (metrics -> world at the end, users).
# Units by name: *_time, makespan s; *distance*, *tour* m; *energy* J. NaN: not defined yet.
# Foxglove plots one by its name: /booby/metrics.metrics[:]{name=="total_distance"}.value
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
bool final                 # the mission is over
NamedValue[] metrics       # core.result.MissionResult.metrics()
NamedValue[] bounds        # its lower bounds (MissionResult.bounds())
NamedValue[] bound_ratios  # metric / bound (MissionResult.bound_ratios())
int32 defects_found
string result_file         # where the result was written ('' = nowhere)
int32 rejected             # inputs the metrics node rejected

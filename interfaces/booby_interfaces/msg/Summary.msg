# /booby/world_summary (latched): the world's authoritative record (-> metrics).
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
string result_json         # the MissionResult dict as JSON (a file format: core/result.py)
float64 decision_s         # s the UAVs took to decide, in total
float64 planning_s         # s of planning

# A UAV's answer to one turn (the fields of a decision without its answers ahead).
string uav                 # the UAV's name; must be the name of the topic's UAV
int64 turn                 # seq of the turn entry it answers
int32 target               # a network cell, -1 WAIT, -2 FINISH
Op[] ops                   # board ops (empty for a planner without roles, minmax)
Status[<=1] status         # [role, zone]; empty for a planner without roles (minmax)
float64 decide_s           # wall s the UAV's replica took for the arrival and the decision, 0..3600
bool swap                  # a planned battery swap at the depot before the target (only with a cell)

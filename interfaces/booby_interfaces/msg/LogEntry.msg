# One entry of the totally ordered mission log (core.mission_log); fields a kind does not
# use are left at their defaults and are not part of the entry.
string KIND_TURN=turn
string KIND_DECISION=decision
string KIND_GONE=gone
string KIND_LOST=lost
string KIND_END=end
uint64 seq                 # 0, 1, 2, ... without gaps
string kind                # turn | decision | gone | lost | end
int32 uav                  # UAV index (every kind but end)
string name                # turn: the UAV's name
float64 t                  # s, sim time (turn, gone, lost, end)
Arrival[<=1] arrival       # turn, end: the inspection just before, or empty
bool has_epoch             # turn, real time: `epoch` is set
float64 epoch              # s, wall clock (epoch) of t
bool has_then              # turn: `then` is set
int32[] then               # turn: the UAVs asked next in the same uav process (answers ahead)
int64 turn                 # decision, gone: seq of the turn entry
int32 target               # decision: cell, -1 WAIT, -2 FINISH
Op[] ops                   # decision
Status[<=1] status         # decision: empty for a planner without roles
float64 decide_s           # decision: s, 0..3600
bool swap                  # decision
Flight[<=1] flight         # decision: the committed leg, or empty
float64 lost_at            # lost: s, sim time
float64 unflown            # lost: m
int32 released             # lost: the cell it held, -1 none
Loss[] lost                # end: every loss
int32[] return_uavs        # end: the UAVs flying home, with
Flight[] returns           # end: their flights home (same order)
bool has_wall_s            # end: `wall_s` is set
float64 wall_s             # end: the world's wall s from the start

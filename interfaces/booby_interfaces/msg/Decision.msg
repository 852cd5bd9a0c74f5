# /booby/<uav>/decision and /booby/<uav>/claim: a UAV's answer to its turn (uav -> world,
# and for zone claims -> central_control).
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
Answer answer              # this UAV's answer to its open turn
Answer[] ahead             # answers ahead: the plain WAITs of the UAVs the turn's `then` names, in order

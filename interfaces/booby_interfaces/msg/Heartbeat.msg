# /booby/<uav>/heartbeat: liveness and log acknowledgement (uav -> world, every heartbeat_period).
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
string uav                 # the UAV's name (the topic's UAV)
uint64 n                   # 1, 2, ... heartbeats sent
int64 seq                  # every log entry before this seq is applied; -1: not said
string log                 # the name of its process's log (its host node)

# /booby/<uav>/arrival (real time only): the robot reached its leg's goal (uav -> world).
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
string uav                 # the UAV's name (the topic's UAV)
int32 cell                 # the goal cell
float64 wall               # s, wall clock (epoch) of the arrival
float64 x                  # m, the robot's pose at the goal
float64 y                  # m
float64 z                  # m

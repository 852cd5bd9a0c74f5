# One UAV's initial role and zone, or its current (role, zone) in the role table.
string uav                 # name
string role
int32 zone                 # -1: none

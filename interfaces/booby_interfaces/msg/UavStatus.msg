# /booby/<uav>/status (latched): a UAV's role, zone and mode, when they change.
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
string uav                 # the UAV's name
string role                # primary | secondary | temporary | idle | done | lost | none
int32 zone                 # -1: none
string mode                # default | ars

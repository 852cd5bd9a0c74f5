# /booby/roles (latched): the initial assignment and the current role table.
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
int32 version              # grows on every role change seen in the log
RoleAssignment[] assignment  # central control's initial assignment (primary/secondary)
RoleAssignment[] roles     # the current (role, zone) of every UAV
int32[] primary_of         # the primary of every zone (-1 none); empty for minmax

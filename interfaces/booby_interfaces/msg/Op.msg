# One board op of a decision (core.planners.booby_board.MissionBoard), the JSON
# ["role", uav, role, zone], ["post", kind, uav, zone], ["take", request_id, uav],
# ["withdraw", uav] as one record; fields an op does not use are left at their defaults.
string name        # role | post | take | withdraw
int32 uav          # the deciding UAV's index (an op never acts for another UAV)
string role        # role: primary | secondary | temporary | idle | done | none
string kind        # post: join | temp
int32 zone         # role: -1..k-1; post: 0..k-1
int32 request_id   # take: the request's id (>= 0)

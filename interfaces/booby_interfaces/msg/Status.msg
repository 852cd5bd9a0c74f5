# A UAV's (role, zone) after a decision.
string role        # primary | secondary | temporary | idle | done | none | lost
int32 zone         # -1: no zone

# /booby/claim_verdicts: central_control's verdict on a zone claim (-> world).
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
int64 turn                 # seq of the claim's turn
string uav                 # the claiming UAV's name
bool ok
string reason              # why it was refused ('' when ok)

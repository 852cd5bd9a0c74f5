# /booby/plan (latched, minmax only): central_control's plan (core.published_plan).
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
string planner             # minmax
string params_json         # its minmax.* parameters, a JSON object (they enter the checksum)
PlanTour[] plans           # one per UAV, in fleet order
string checksum            # SHA-256/16 of the JSON of the other fields

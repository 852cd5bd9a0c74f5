# An inspection: UAV `uav` arrived at `cell` and sensed whether it holds a defect.
int32 uav                  # UAV index
int32 cell                 # network cell
bool defect

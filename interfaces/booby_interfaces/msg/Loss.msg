# One loss of the end entry.
int32 uav                  # UAV index
float64 lost_at            # s, sim time
float64 unflown            # m of its leg not flown

# /booby/log and /booby/<uav>/turn: consecutive entries of the mission log (world -> readers).
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
LogEntry[] entries         # in seq order; at most about 48 KB of entries per message

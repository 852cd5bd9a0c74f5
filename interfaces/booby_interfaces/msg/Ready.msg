# /booby/ready (latched, many writers): a node is ready to start.
uint8 VERSION=1
uint8 v                    # protocol version (VERSION)
string node                # uav | central_control | metrics
string uav                 # uav: its name
string checksum            # uav, metrics: the checksum of the zone table it holds
string plan                # uav with a plan (minmax): the checksum of the plan it built from

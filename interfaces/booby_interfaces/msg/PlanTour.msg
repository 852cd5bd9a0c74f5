# One UAV's part of the minmax plan.
int32[] cells              # its cells in order (all tours together: every cell once)
int32[] swaps              # positions of `cells` before which it swaps its battery at the depot

# Sweep profile "quick": every planner and severity, U = 2, 8, 16, 2 runs (90 missions).
# Measured: 5.5 min with --jobs 2 on a busy 2-core machine (about 4 min CPU-bound on two
# free cores; ACO is 80 % of it). Same seeds
# as "paper" (base_seed 1): a quick sweep's runs are a subset of the paper sweep's,
# so `sweep --profile paper --out DIR` on a quick DIR reuses them.
planners: [booby, aco, pso, ota, random]
uavs: [2, 8, 16]
severities: [simple, average, advanced]
runs: 10
base_seed: 1

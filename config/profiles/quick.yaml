# Sweep profile "quick": every planner and severity, U = 2, 8, 16, 10 runs (450 missions).
# 10 runs, because a claim's family of up to 9 settings needs n >= 9 paired runs before any
# verdict can be decided (docs/evaluation.md). Same seeds as "paper" (base_seed 1): a quick
# sweep's runs are a subset of the paper sweep's, so `sweep --profile paper --out DIR` on a
# quick DIR reuses them. Time: see docs/evaluation.md, "Measured on this machine".
planners: [booby, aco, pso, ota, random]
uavs: [2, 8, 16]
severities: [simple, average, advanced]
runs: 10
base_seed: 1

# Sweep profile "paper": the paper's evaluation grid (section 5.2: every experiment
# at least 30 times; Figures 12-16 use U = 2, 4, ..., 16 and the three severities).
# Keys: planners, uavs, severities, runs, base_seed; optional map (nav2 map YAML,
# default: the mission config's map), config (ROS parameter YAML, default: the
# bundled config/mission.yaml) and params (overrides of that file, nested like it,
# e.g. {aco: {patience: 10}}). Run r uses seed base_seed + r for every planner and
# U, so all planners meet the same defect scenarios.
planners: [booby, aco, pso, ota, random]
uavs: [2, 4, 6, 8, 10, 12, 14, 16]
severities: [simple, average, advanced]
runs: 30
base_seed: 1

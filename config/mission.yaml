# Mission parameters, read by every node (ROS parameter file) and by the CLI.
# Units: m, s, J. Paper values: Table 2 (energy), Table 6 (booby), Table 3 (severity).
/**:
  ros__parameters:
    map: maps/sprinkler_floor.yaml     # nav2 map YAML; relative paths: cwd, then package share
    depot: [-1, -1]                    # take-off grid cell [row, col]; -1 -1: the map YAML's depot
    uavs: 8
    severity: advanced                 # a preset of scenarios_file
    seed: 1
    scenarios_file: config/scenarios.yaml
    speed: 1.0                         # m/s
    energy_rate: 5.8                   # mu, J/s
    battery_capacity: 2430.0           # delta_m, J
    battery_reserve: 0.0               # J kept beyond the return-to-depot energy
    dwell_time: 0.0                    # s of inspection per cell
    loss_detection_delay: 2.0          # s until a lost UAV is noticed (heartbeat timeout)
    zones_k: 7                         # k-means zones (0 = choose k automatically)
    zones_k_max: 12
    zones_n_init: 4
    temp_request_threshold: 0.7        # X
    leave_threshold: 0.3
    fitness_w_defects: 2.0             # Eq. 8 w1
    fitness_w_cost: 1.0                # Eq. 8 w2
    planner: booby                     # the ROS mission's planner: booby | minmax (`run` takes --planner)
    # Separation and airspace (docs/core.md "Separation"); defaults: Crazyswarm2's ellipsoid check.
    separation: true                   # deconflict the flights (false: fly as if alone, still measured)
    separation_radius_xy: 0.125        # m, the UAV ellipsoid's horizontal radius
    separation_radius_z: 0.375         # m, its vertical radius (downwash)
    separation_threshold: 1.97         # conflict below this distance scaled by the radii
    separation_time_margin: 0.5        # s a leg's airspace stays held after it is passed
    separation_reserve: 20.0           # s of hover kept in the battery for holds and climbs
    separation_position_margin: 0.03   # m a robot may be off its path: added to the planned clearances
    inspection_altitude: 1.0           # m, hover and cruise altitude under the pipes (the robots' too)
    takeoff_duration: 2.0              # s, a take-off from / landing on a pad (planned and flown)
    climb_speed: 1.0                   # m/s, vertical speed of climbs, take-offs and landings
    airspace_floor: 0.0                # m, the floor (the pads are on it)
    airspace_ceiling: 2.5              # m, highest altitude allowed (crossing layers)
    pad_spacing: 0.5                   # m between simulated pads around the depot cell
    # Baseline planners (paper section 5.1, Tables 4 and 5); see docs/planners.md.
    aco:
      alpha: 1.0                       # pheromone exponent
      beta: 5.0                        # heuristic (1/d) exponent
      rho: 0.5                         # evaporation per iteration
      q: 1.0                           # deposit Q (an ant adds Q / L, L in m)
      ants: 0                          # 0 = U
      candidates: 16                   # candidate list: k nearest cells
      split: giant                     # giant (one tour cut into U pieces) | concurrent
      balance_slack: 1.0               # m, concurrent split only
      max_iterations: 1000
      patience: 30                     # stop after this many iterations without improvement
      balance: flown                   # giant split: flown (swap trips included) | length
    minmax:                            # beyond the paper; see docs/planners.md
      tsp_trials: 3                    # LKH trials for the giant tour (~0.4 s each / 10k cells)
      tours: 2                         # giant tours tried (LKH seeds); the best plan is flown
      search_radius: 0.0               # m searched first around a found defect (0: off)
      tolerance: 0.001                 # relative precision of the min-max split
      rounds: 2                        # trips re-ordered by their own LKH tours, tour split again
    pso:
      particles: 0                     # 0 = U
      init: nn                         # nn (nearest-neighbour seeded) | random (paper)
      max_iterations: 1000
      patience: 30
      balance: flown                   # giant split: flown (swap trips included) | length

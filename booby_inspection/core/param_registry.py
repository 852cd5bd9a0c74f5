"""
The one table of every parameter: name, default (so type), range, unit, doc, readers.

Everything else is derived from :data:`PARAMS`: :class:`~.config.MissionConfig` (the
entries read by :data:`MISSION`, every node and the CLI), the nodes' parameter
declarations with their descriptors (``nodes/parameters.py``: description, range,
read-only), their ``--help``, the config key check (:func:`known_keys`, the "did you
mean" error), what ``mission --node-param`` accepts, the ``mission`` options whose
defaults are a node's (``--turn-timeout`` ...), the planners' parameter defaults
(``aco.*``, ``pso.*``, ``minmax.*``), the README's Configuration table and the node
table of docs/ros_interfaces.md (``scripts/param_tables``; test/ros/test_param_registry.py
checks both files hold what it writes).

**Adding a parameter is one entry** in :data:`PARAMS`: e.g. a world parameter
``Param('pad_margin', 0.5, 'distance kept from a pad', ('world',), lo=0.0, unit='m')``;
the world then has ``self.p.pad_margin``, with its descriptor, ``--help`` line, config
key and ``--node-param`` check; a mission parameter (``readers=MISSION``) becomes a
``MissionConfig`` field (read-only on every node); run ``scripts/param_tables`` to
refresh the tables. A planner parameter (``readers=('aco',)``, name
``aco.NAME``) also needs its field in the planner's dataclass, whose default it gives
(:func:`default`). ROS-free: the rclpy descriptors are built in ``nodes/parameters.py``.
"""

from dataclasses import dataclass
from typing import Dict, Iterable, Optional, Tuple

MISSION = 'mission'     # reader: every node and the CLI (a MissionConfig field, read-only)
NODES = ('world', 'central_control', 'metrics', 'uav', 'crazyflie_server', 'recorder',
         'lander')
PLANNERS = ('aco', 'pso', 'minmax')
FLEET_NODES = ('world', 'central_control', 'metrics', 'uav', 'crazyflie_server', 'recorder')
# Parameters every rclpy node has (not declared by us).
ROS_KEYS = frozenset({'use_sim_time', 'start_type_description_service'})
ROS_PREFIXES = ('qos_overrides.',)


@dataclass(frozen=True)
class Param:
    """
    One parameter.

    :param name: its name (``aco.alpha``: the ``alpha`` of the ``aco:`` section).
    :param default: its default; its type is the parameter's (bool, int, float, str, a
        tuple of ints, a list of str).
    :param doc: what it means (for descriptors, ``--help`` and the docs).
    :param readers: who reads it: :data:`MISSION`, node names, planner names.
    :param lo: least value (numbers), inclusive unless ``above``.
    :param hi: greatest value (inclusive).
    :param above: the value must be greater than ``lo``.
    :param unit: its unit (m, s, J, m/s, J/s), in messages and tables.
    :param read_only: cannot change once the node runs (mission parameters always).
    :param own: declared by the node's own code, not with the node's PARAMS (fleet_file,
        uav_name, uav_names).
    :param note: more for the docs' tables (why, measurements), not for ``--help``.

    """

    name: str
    default: object
    doc: str
    readers: Tuple[str, ...]
    lo: Optional[float] = None
    hi: Optional[float] = None
    above: bool = False
    unit: str = ''
    read_only: bool = False
    own: bool = False
    note: str = ''

    @property
    def text(self) -> str:
        """Return the doc with its unit, as descriptors and ``--help`` show it."""
        return f'{self.doc} ({self.unit})' if self.unit else self.doc

    @property
    def kind(self) -> str:
        """Return its type's name: bool, int, float, str, int list, str list."""
        if isinstance(self.default, tuple):
            return 'int list'
        if isinstance(self.default, list):
            return 'str list'
        return type(self.default).__name__

    def range_error(self, value) -> Optional[str]:
        """Return why ``value`` is out of range (a message naming it), or None if in range."""
        if self.lo is None and self.hi is None or isinstance(value, (bool, str, tuple, list)):
            return None
        unit = f' {self.unit}' if self.unit else ''
        low_ok = self.lo is None or (value > self.lo if self.above else value >= self.lo)
        high_ok = self.hi is None or value <= self.hi
        if low_ok and high_ok:
            return None
        if self.hi is None:
            return f'{self.name} must be {">" if self.above else ">="} {self.lo:g}{unit}, ' \
                   f'got {value}'
        if self.lo is None:
            return f'{self.name} must be <= {self.hi:g}{unit}, got {value}'
        return f'{self.name} must be in {"(" if self.above else "["}{self.lo:g}, ' \
               f'{self.hi:g}]{unit}, got {value}'


def _mission(name, default, doc, **kw):
    return Param(name, default, doc, (MISSION,), read_only=True, **kw)


_MINMAX = ('minmax', 'central_control')      # central_control plans minmax over ROS
_SEARCH = 'stop rule and cut of the giant tour (paper section 5.1): '

PARAMS: Tuple[Param, ...] = (
    # -- the mission (config/mission.yaml, every node and the CLI) ------------------------
    _mission('map', 'maps/sprinkler_floor.yaml', 'nav2 map YAML; relative paths: current '
             'folder, then the package share'),
    _mission('depot', (-1, -1), 'the depot cell [row, col], around which every UAV has its '
             "own pad (pad_spacing); [-1, -1] uses the map YAML's own depot key (the bundled "
             'maps carry their riser)'),
    _mission('uavs', 8, 'fleet size U (the first U robots of the fleet file)', lo=1),
    _mission('severity', 'advanced', 'defect preset of scenarios_file (simple, average, '
             'advanced: paper Table 3)'),
    _mission('seed', 1, 'scenario and planner seed (defects, zones, agents)', lo=0),
    _mission('scenarios_file', 'config/scenarios.yaml', 'defect presets (YAML)'),
    _mission('speed', 1.0, 'flight speed', lo=0.0, above=True, unit='m/s'),
    _mission('energy_rate', 5.8, 'energy rate mu while flying or hovering (paper Table 2)',
             lo=0.0, above=True, unit='J/s'),
    _mission('battery_capacity', 2430.0, 'battery capacity delta_m', lo=0.0, above=True,
             unit='J'),
    _mission('battery_reserve', 0.0, 'energy kept beyond the energy needed to return to the '
             'depot (less than battery_capacity)', lo=0.0, unit='J'),
    _mission('dwell_time', 0.0, 'time spent inspecting a cell on arrival', lo=0.0, unit='s'),
    _mission('loss_detection_delay', 2.0, "sim time from a UAV's loss until the fleet learns "
             'of it', lo=0.0, unit='s'),
    _mission('zones_k', 7, 'k-means zones; 0 chooses k automatically up to zones_k_max', lo=0),
    _mission('zones_k_max', 12, 'largest k tried by automatic zoning', lo=2),
    _mission('zones_n_init', 4, 'k-means restarts', lo=1),
    _mission('temp_request_threshold', 0.7, 'X: uninspected fraction above which a primary '
             'asks for temporaries', lo=0.0, hi=1.0),
    _mission('leave_threshold', 0.3, 'uninspected fraction below which a primary may leave '
             'its zone', lo=0.0, hi=1.0),
    _mission('fitness_w_defects', 2.0, 'Eq. 8 weight of the defects found', lo=0.0),
    _mission('fitness_w_cost', 1.0, 'Eq. 8 weight of the distance cost (per m)', lo=0.0),
    # -- separation and airspace (core/separation.py, docs/core.md "Separation") ----------
    _mission('separation', True, 'deconflict the flights; false flies as if alone, from the '
             'same pads (the separation is still measured: closest approach, conflicts)'),
    _mission('separation_radius_xy', 0.125, "a UAV's ellipsoid, horizontal radius "
             "(Crazyswarm2's check_ellipsoid_collisions radii)", lo=0.0, above=True, hi=10.0,
             unit='m'),
    _mission('separation_radius_z', 0.375, "a UAV's ellipsoid, vertical radius (Crazyswarm2)",
             lo=0.0, above=True, hi=10.0, unit='m'),
    _mission('separation_threshold', 1.97, 'two UAVs conflict below this distance scaled by '
             "the radii (Crazyswarm2's threshold): 0.246 m side by side, 0.739 m one above "
             'the other', lo=0.0, above=True, hi=10.0),
    _mission('separation_time_margin', 0.5, "time a leg's airspace stays held after the UAV "
             'passed it (how late a robot may be)', lo=0.0, hi=60.0, unit='s'),
    _mission('separation_reserve', 20.0, 'flight time the battery rule keeps for the '
             "airspace's holds and climbs", lo=0.0, hi=600.0, unit='s'),
    Param('inspection_altitude', 1.0, 'hover and cruise altitude, under the pipes (the '
          "robots' flight altitude)", (MISSION, 'lander'), read_only=True, lo=0.0, unit='m'),
    _mission('airspace_floor', 0.0, 'the floor (the pads are on it)', unit='m'),
    _mission('airspace_ceiling', 2.5, 'the highest altitude allowed; crossing layers '
             '(separation_threshold x separation_radius_z apart) fit between the inspection '
             'altitude and the ceiling', unit='m'),
    _mission('separation_position_margin', 0.03, 'how far a robot may be off its planned '
             'position: added to the clearances the plan keeps (side by side and between '
             'crossing layers; the flown check uses the ellipsoid itself)', lo=0.0, hi=1.0,
             unit='m', note='a Crazyflie under motion capture holds its setpoint within about '
             '2 cm hovering and several cm while it flies; the stand-in robots of the '
             'real-time test fly a median 1 mm, p99 1.2 cm, at most 3.7 cm off their path '
             '(docs/crazyswarm.md)'),
    Param('takeoff_duration', 2.0, 'take-off and landing time from and to a pad (the '
          "plan's and the robot's: crazyswarm takeoff / land); 0: instant, at the "
          "inspection altitude (the paper's model)", (MISSION, 'lander'), read_only=True,
          lo=0.0, unit='s'),
    _mission('climb_speed', 1.0, 'vertical speed: the crossing layers climb and descend at '
             'the smaller of it and speed; a take-off or landing lasts at least the altitude '
             'over it (the stand-in robots fly at most this fast vertically)', lo=0.0,
             above=True, unit='m/s'),
    _mission('pad_spacing', 0.5, 'distance between the pads laid out around the depot cell, '
             "one per UAV; 0 (only with separation false): all at the depot, the paper's model",
             lo=0.0, unit='m'),
    # -- shared by several nodes -----------------------------------------------------------
    Param('planner', 'booby', 'the planner the fleet flies: booby or minmax (central_control '
          'plans once and publishes /booby/plan; mission --planner); the nodes fly no other',
          ('world', 'central_control', 'metrics'), read_only=True,
          note='set it in `config/mission.yaml` under `/**`; the runner passes its `--planner` '
          'to every node, and refuses a config whose sections name different ones; the world '
          'refuses a zone table of another planner, and world and metrics label the result '
          'with it'),
    Param('fleet_file', 'config/crazyflies.yaml', 'crazyflies.yaml-style fleet file (robots: '
          '{cf1: ...})', FLEET_NODES, read_only=True, own=True),
    Param('exit_on_end', True, 'end the node after the mission',
          ('world', 'central_control', 'metrics', 'uav')),
    Param('flight_backend', 'sim', 'sim: the world simulates every flight (sim time); '
          'crazyswarm: each uav flies its robot through crazyflie_server and reports its '
          "arrivals (real time, use_sim_time false; metrics then also measures the robots' "
          'separation from their /<cf>/pose)', ('world', 'uav', 'metrics'), read_only=True),
    Param('arrival_tolerance', 0.1, "crazyswarm: a reported pose this close to a leg's goal is "
          'its arrival', ('world', 'uav'), lo=0.001, unit='m', read_only=True),
    Param('retry_period', 1.0, 'wall s a log gap may last before a replay is requested',
          ('central_control', 'metrics'), lo=0.01),
    # -- world -----------------------------------------------------------------------------
    Param('turn_timeout', 10.0, 'wall s a UAV may take to answer its turn; a UAV that '
          'heartbeats but does not answer is then lost', ('world',), lo=0.0,
          note='a `gone` entry: hung software is as good as a dead aircraft; the mission '
          'aborts only if it was the last UAV'),
    Param('heartbeat_timeout', 2.0, 'wall s without a heartbeat after which a UAV is lost '
          '(while others are heard)', ('world',), lo=0.0),
    Param('retry_period', 1.0, 'wall s without an answer before a turn is sent again',
          ('world',), lo=0.01),
    Param('start_timeout', 120.0, 'wall s to wait for every node to be ready', ('world',),
          lo=0.0),
    Param('start_delay', 1.0, 'wall s between "every node ready" and the start, so observers '
          '(RViz, loggers) discover the publishers', ('world',), lo=0.0),
    Param('expect_metrics', True, 'wait for the metrics node before starting / ending',
          ('world',)),
    Param('clock_period', 0.1, 'least wall s between /clock messages; 0 = every event (each '
          'costs every node ~0.4 ms of CPU)', ('world',), lo=0.0,
          note="in rclpy's time source: 50 Hz took 3 % of a core per idle uav node here, "
          '10 Hz 1.5 %'),
    Param('log_period', 0.2, 'least wall s between /booby/log batches, and between the '
          "background batches on every UAV's turn topic", ('world',), lo=0.0,
          note='every uav process reads them; before one applied log per uav process, each '
          "UAV's turn topic got them again; U = 16 then, A/B in one hour: 0.05 s gave a 25.9 "
          '/ 22.4 s mission phase and 3.06 / 2.72 ms of CPU per decision, 0.2 s 19.4 / 19.7 s '
          'and 2.25 / 2.34 ms, 0.5 s 27.8 s, 1.0 s 31.0 s'),
    Param('coverage_every', 200, 'publish the coverage grid every this many arrivals',
          ('world',), lo=1),
    Param('real_time_factor', 0.0, 'sim s per wall s the mission may run at most (0 = as fast '
          'as the UAVs answer)', ('world',), lo=0.0),
    Param('end_ack_timeout', 3.0, 'wall s the node waits at the end for every reader of the '
          'coverage, markers, detections and summary to acknowledge them', ('world',), lo=0.0,
          note='under load a datagram dropped on loopback is only sent again while the writer '
          "lives (a user's subscriber once missed the final coverage grid)"),
    Param('speed_tolerance', 1.5, 'crazyswarm: a reported leg may be flown at most this many '
          'times faster than the mission speed (else the report is refused)', ('world',),
          lo=1.0),
    Param('arrival_timeout', 15.0, 'crazyswarm: a leg with no valid arrival report 2 x its '
          'duration + this many s after it left makes its UAV lost', ('world',), lo=0.0),
    Param('journal', '', 'file the world writes every log entry to before it publishes it '
          "('': none)", ('world',), read_only=True, note='the runner: `OUT/journal.log`'),
    Param('resume', False, 'go on with the mission of the journal (a restarted world)',
          ('world',), read_only=True, note='docs/robustness.md'),
    Param('journal_fsync_period', 1.0, 'least s between two fsync of the journal (0: every '
          'write)', ('world',), lo=0.0),
    # -- metrics ---------------------------------------------------------------------------
    Param('result_file', 'booby_result.json', "result JSON written at the end ('' = none)",
          ('metrics',), read_only=True),
    # -- uav -------------------------------------------------------------------------------
    Param('uav_name', 'cf1', "this UAV's name in the fleet file", ('uav',), read_only=True,
          own=True),
    Param('uav_names', [''], 'on the command line only: the UAVs of one uav process (a '
          'uav_<name> node each)', ('uav',), own=True,
          note='nodes/uav_group.py; per-UAV parameters then take the node-name form '
          '`-p uav_cf2:NAME:=VALUE`'),
    Param('heartbeat_period', 0.2, 'wall s between heartbeats on /booby/<uav>/heartbeat',
          ('uav',), lo=0.01, note='sent by a watchdog thread beside the executors, one per uav '
          'process for all its UAVs, so a long callback does not silence them'),
    Param('pose_period', 0.1, 'least wall s between /<uav>/pose messages (the latest arrival; '
          '/<uav>/path has every one)', ('uav',), lo=0.01),
    Param('end_linger', 1.0, 'wall s the node stays after the mission before it ends, so '
          'subscribers get the final path, pose and status (then up to as long again until '
          'its readers acknowledged them)', ('uav',), lo=0.0),
    Param('stall_report', 5.0, 'wall s a callback may run before its stack is logged',
          ('uav',), lo=0.0),
    Param('go_to_timeout_factor', 2.0, 'crazyswarm: a go_to fails after this many times its '
          'duration...', ('uav',), lo=1.0),
    Param('go_to_timeout_margin', 3.0, '...plus this many s (then this UAV leaves the mission)',
          ('uav',), lo=0.0),
    Param('report_period', 0.5, 'crazyswarm: wall s between repeats of an arrival report the '
          'world has not shown yet', ('uav',), lo=0.05),
    Param('battery_margin', 100.0, 'crazyswarm: J kept beyond the flight home and the reserve; '
          'below that the robot goes home and leaves the mission', ('uav',), lo=0.0),
    Param('drain_window', 6.0, 'crazyswarm: s of flight over which the battery drain is '
          'measured (longer: steadier on a noisy voltage, slower to notice)', ('uav',), lo=1.0),
    Param('leave_timeout', 60.0, 'crazyswarm: wall s a UAV that leaves the mission waits for '
          'its robot to be home or down before the node ends', ('uav',), lo=0.0),
    # -- lander ----------------------------------------------------------------------------
    Param('robots', [''], 'the robots to land (names in crazyflies.yaml)', ('lander',)),
    Param('link_timeout', 10.0, 's to wait for the services, pose and status of each robot '
          '(a new process discovers them in a few s on a busy host)', ('lander',), lo=0.0),
    # -- crazyflie_server (the stand-in) ---------------------------------------------------
    Param('max_speed', 2.0, 'horizontal speed limit of the robots', ('crazyflie_server',),
          lo=0.01, unit='m/s'),
    Param('physics_rate', 50.0, 'robot model steps per s', ('crazyflie_server',), lo=1.0),
    Param('pose_rate', 20.0, '/<cf>/pose messages per s and robot', ('crazyflie_server',),
          lo=0.1),
    Param('status_rate', 2.0, '/<cf>/status messages per s and robot', ('crazyflie_server',),
          lo=0.1),
    Param('faults', '', 'NAME:drop@S or NAME:freeze@S, comma-separated: a fault S s after '
          "that robot's take-off (empty: none)", ('crazyflie_server',)),
    Param('trace_file', '', 'CSV of every robot pose and energy, one line per pose message '
          "('' = none)", ('crazyflie_server',)),
    Param('drain', '', 'NAME:FACTOR, comma-separated: the battery of that robot drains FACTOR '
          'times faster than energy_rate (empty: none)', ('crazyflie_server',)),
    Param('crashes', True, "two airborne robots inside each other's ellipsoid (the mission's "
          "separation rule, Crazyswarm2's by default) both fall and are gone (false: they fly "
          'through each other)', ('crazyflie_server',), read_only=True),
    # -- recorder --------------------------------------------------------------------------
    Param('bag', '', "bag folder to write (rosbag2, MCAP storage; must not exist; '' = none)",
          ('recorder',), read_only=True),
    Param('foxglove_port', -1, 'serve the topics live over the Foxglove WebSocket protocol on '
          '127.0.0.1 at this port (0 = any free port, -1 = no server)', ('recorder',), lo=-1,
          hi=65535, read_only=True),
    Param('discovery_period', 1.0, 'wall s between looks for mission topics not yet recorded',
          ('recorder',), lo=0.05, read_only=True),
    Param('drain_time', 0.5, 'wall s without a message that ends the drain after SIGINT',
          ('recorder',), lo=0.0, read_only=True),
    Param('drain_limit', 2.0, 'wall s after SIGINT when the drain ends even if messages still '
          'come (a server streaming poses never falls silent)', ('recorder',), lo=0.0,
          read_only=True),
    # -- planners (docs/planners.md; the in-process run, the sweep) ------------------------
    Param('aco.alpha', 1.0, 'ACO pheromone exponent', ('aco',)),
    Param('aco.beta', 5.0, 'ACO heuristic (1 / distance) exponent', ('aco',)),
    Param('aco.rho', 0.5, 'ACO evaporation rate per iteration, in (0, 1]', ('aco',)),
    Param('aco.q', 1.0, 'ACO deposit constant Q (an ant deposits Q / L, L its cost in m)',
          ('aco',), unit='m'),
    Param('aco.ants', 0, 'ACO ants per iteration; 0 means U (the fleet size)', ('aco',)),
    Param('aco.candidates', 16, 'ACO candidate-list size k (nearest cells)', ('aco',)),
    Param('aco.balance_slack', 1.0, 'ACO tour-length window within which UAVs extend together',
          ('aco',), unit='m'),
    Param('aco.split', 'giant', 'ACO construction: giant (one giant tour, cut) or concurrent',
          ('aco',)),
    Param('aco.max_iterations', 1000, 'ACO ' + _SEARCH + 'iteration cap', ('aco',)),
    Param('aco.patience', 30, 'ACO ' + _SEARCH + 'iterations without improvement', ('aco',)),
    Param('aco.balance', 'flown', 'ACO ' + _SEARCH + 'flown (balance the flown lengths) or '
          'length', ('aco',)),
    Param('pso.particles', 0, 'PSO swarm size; 0 means U (the fleet size)', ('pso',)),
    Param('pso.init', 'nn', 'PSO start: nn (nearest-neighbour seeded) or random', ('pso',)),
    Param('pso.max_iterations', 1000, 'PSO ' + _SEARCH + 'iteration cap', ('pso',)),
    Param('pso.patience', 30, 'PSO ' + _SEARCH + 'iterations without improvement', ('pso',)),
    Param('pso.balance', 'flown', 'PSO ' + _SEARCH + 'flown (balance the flown lengths) or '
          'length', ('pso',)),
    Param('minmax.tsp_trials', 3, 'minmax: LKH trials for the giant tour (about 0.4 s each per '
          '10,000 cells)', _MINMAX, read_only=True),
    Param('minmax.tours', 2, 'minmax: giant tours tried (LKH seeds); the best plan is flown',
          _MINMAX, read_only=True),
    Param('minmax.search_radius', 0.0, 'minmax: m searched first around a found defect (0: '
          'off)', _MINMAX, read_only=True),
    Param('minmax.tolerance', 1e-3, 'minmax: relative precision of the min-max split', _MINMAX,
          read_only=True),
    Param('minmax.rounds', 2, 'minmax: times the trips are re-ordered by their own LKH tours',
          _MINMAX, read_only=True),
)


def mission_params() -> Tuple[Param, ...]:
    """Return the mission parameters (MissionConfig's fields, in order)."""
    return tuple(p for p in PARAMS if MISSION in p.readers)


def node_params(node: str, own: bool = False) -> Tuple[Param, ...]:
    """
    Return the parameters node ``node`` declares besides the mission ones, in table order.

    :param own: also those its code declares itself (fleet_file, uav_name, uav_names).
    """
    return tuple(p for p in PARAMS if node in p.readers and (own or not p.own))


def planner_params(planner: str) -> Tuple[Param, ...]:
    """Return the ``<planner>.*`` parameters."""
    return tuple(p for p in PARAMS if p.name.startswith(planner + '.'))


def default(name: str, reader: Optional[str] = None):
    """Return the default of parameter ``name`` (of ``reader``, when several have the name)."""
    return get(name, reader).default


def get(name: str, reader: Optional[str] = None) -> Param:
    """Return the entry ``name`` (read by ``reader``, if given); KeyError if there is none."""
    for p in PARAMS:
        if p.name == name and (reader is None or reader in p.readers):
            return p
    raise KeyError(name)


def known_keys() -> frozenset:
    """Return every parameter name a config file may hold (flat, ``aco.alpha`` style)."""
    return frozenset(p.name for p in PARAMS) | ROS_KEYS


def check_unique(params: Iterable[Param] = PARAMS) -> Dict[str, Tuple[str, ...]]:
    """Return {name: readers} after checking no reader has two entries of one name."""
    seen: Dict[Tuple[str, str], Param] = {}
    for p in params:
        for reader in p.readers:
            if (reader, p.name) in seen:
                raise ValueError(f'{reader} reads two parameters {p.name!r}')
            seen[reader, p.name] = p
    out: Dict[str, Tuple[str, ...]] = {}
    for (reader, name) in seen:
        out[name] = out.get(name, ()) + (reader,)
    return out

"""Node parameters: declared with descriptors (text, range, read-only), read from config/ YAML."""

import dataclasses
from dataclasses import dataclass
import functools
import os
from types import SimpleNamespace

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from .. import ros_protocol as rp
from ..core.config import MissionConfig, resolve_path

# What each mission parameter means (units); the defaults are MissionConfig's own.
PARAM_TEXT = {
    'map': 'nav2 map YAML (relative: cwd, then package share)',
    'depot': "take-off grid cell [row, col]; [-1, -1]: the map YAML's depot",
    'uavs': 'fleet size U (the first U robots of the fleet file)',
    'severity': 'defect severity preset of scenarios_file',
    'seed': 'mission seed (defects, zones, agents)',
    'scenarios_file': 'severity presets YAML',
    'speed': 'flight speed (m/s)',
    'energy_rate': 'energy rate mu while flying (J/s)',
    'battery_capacity': 'battery capacity delta_m (J)',
    'battery_reserve': 'energy kept beyond the return-to-depot energy (J)',
    'dwell_time': 'inspection time per cell (s)',
    'loss_detection_delay': 'sim s from a UAV loss until the fleet learns of it',
    'zones_k': 'k-means zones (0 = automatic)',
    'zones_k_max': 'largest k tried by automatic zoning',
    'zones_n_init': 'k-means restarts',
    'temp_request_threshold': 'X: uninspected fraction above which temporaries are asked',
    'leave_threshold': 'uninspected fraction below which a primary may leave',
    'fitness_w_defects': 'Eq. 8 weight of defects found',
    'fitness_w_cost': 'Eq. 8 weight of distance cost (per m)',
}


def _mission_params():
    """Return {name: (default, text)} of every MissionConfig field (config/mission.yaml keys)."""
    out = {}
    for field in dataclasses.fields(MissionConfig):
        default = field.default
        out[field.name] = (list(default) if isinstance(default, tuple) else default,
                           PARAM_TEXT[field.name])   # KeyError: a new field needs its text
    return out


# Mission parameters every node declares, with units.
MISSION_PARAMS = _mission_params()


def declare(node, name, default, description, *, lo=None, hi=None, read_only=False):
    """
    Declare one parameter with a descriptor; returns its value (non-blocking).

    :param lo: least value (numbers; with ``hi``, the descriptor's range).
    :param hi: greatest value.
    :param read_only: the value cannot change after start-up.

    """
    descriptor = ParameterDescriptor(description=description, read_only=read_only)
    if lo is not None or hi is not None:
        if isinstance(default, bool) or not isinstance(default, (int, float)):
            raise TypeError(f'parameter {name}: a range needs a number default')
        if isinstance(default, int):
            descriptor.integer_range = [IntegerRange(
                from_value=int(-2 ** 63 if lo is None else lo),
                to_value=int(2 ** 63 - 1 if hi is None else hi), step=0)]
        else:
            descriptor.floating_point_range = [FloatingPointRange(
                from_value=float(-1e300 if lo is None else lo),
                to_value=float(1e300 if hi is None else hi), step=0.0)]
    node.declare_parameter(name, default, descriptor)
    return node.get_parameter(name).value


@dataclass(frozen=True)
class Param:
    """One node parameter: name, default, meaning (with units), range, read-only."""

    name: str
    default: object
    text: str
    lo: float = None
    hi: float = None
    read_only: bool = False


def declare_params(node, params):
    """Declare every :class:`Param` of ``params`` on ``node``; return their values by name."""
    return SimpleNamespace(**{p.name: declare(node, p.name, p.default, p.text, lo=p.lo, hi=p.hi,
                                              read_only=p.read_only) for p in params})


EXIT_ON_END = Param('exit_on_end', True, 'end the node after the mission')
FLIGHT_BACKEND = Param('flight_backend', 'sim', 'sim: the world simulates every flight (sim '
                       'time); crazyswarm: each uav flies its robot through crazyflie_server '
                       'and reports its arrivals (real time, use_sim_time false)', read_only=True)


def is_real_time(flight_backend):
    """Whether ``flight_backend`` (a parameter value) means a real-time mission; checks it."""
    from ..core.errors import ConfigError
    if flight_backend not in ('sim', 'crazyswarm'):
        raise ConfigError(f'flight_backend {flight_backend!r}: sim or crazyswarm')
    return flight_backend == 'crazyswarm'


ARRIVAL_TOLERANCE = Param('arrival_tolerance', 0.1, 'crazyswarm: a reported pose this close to '
                          "a leg's goal is its arrival (m)", lo=0.001, read_only=True)
PLANNER = Param('planner', 'booby', 'the planner the fleet flies: booby, or minmax '
                '(central_control plans once and publishes /booby/plan); the nodes fly no '
                'other', read_only=True)
RETRY_PERIOD = Param('retry_period', 1.0,
                     'wall s a log gap may last before a replay is requested', lo=0.01)


def declare_mission_config(node):
    """Declare every mission parameter (read-only) on ``node``; return their MissionConfig."""
    values = {name: declare(node, name, default, text, read_only=True)
              for name, (default, text) in MISSION_PARAMS.items()}
    values['depot'] = list(values['depot'])
    return with_depot(MissionConfig.from_params(values))


def declare_fleet(node, n_uavs):
    """Declare ``fleet_file``; return the names of its first ``n_uavs`` robots (blocks on I/O)."""
    path = declare(node, 'fleet_file', 'config/crazyflies.yaml',
                   'crazyflies.yaml-style fleet file (robots: {cf1: ...})', read_only=True)
    return rp.load_fleet(resolve_path(path), n_uavs)


def with_depot(config):
    """``config`` with a concrete depot: (-1, -1) is replaced by the map YAML's ``depot``."""
    from ..core.errors import MapError
    from ..core.map_io import read_map_depot
    if config.depot[0] >= 0 and config.depot[1] >= 0:
        return config
    depot = read_map_depot(resolve_path(config.map))
    if depot is None:
        raise MapError(f'map {config.map} has no depot key: set the depot parameter')
    return dataclasses.replace(config, depot=tuple(depot))


def load_mission_map(config):
    """
    Load the PipeMap of ``config.map`` (blocks on file I/O).

    Without the occupancy-map warning (``mission`` gives it before the nodes start, and
    a uav process does without scipy); an origin yaw is still warned of. The nodes of one
    process share one PipeMap while its YAML is unchanged (a group process loaded it once
    per UAV).
    """
    path = resolve_path(config.map)
    try:
        stat = os.stat(path)
    except OSError:
        stat = None     # load_map reports it
    return _load_map(path, stat and stat.st_mtime_ns, stat and stat.st_size)


@functools.lru_cache(maxsize=4)
def _load_map(path, mtime_ns, size):
    from ..core.map_io import load_map
    return load_map(path, lint=False)


def robot_pads(config, pipe_map, names):
    """
    Return {robot: (x, y) m} of each robot's pad: where it stands, swaps and lands.

    The core's pads (``core.pads.mission_pads``, the engine's own) where the core has
    them, else the depot for every robot (a core without pads: the fleet shares the
    depot). The stand-in server puts its robots there; a real-time uav flies home there.
    """
    depot = tuple(float(v) for v in pipe_map.cell_to_xy(*config.depot))
    try:
        from ..core.pads import mission_pads
    except ImportError:
        return {name: depot for name in names}
    pads = mission_pads(pipe_map, depot, len(names), config)
    return {name: (float(x), float(y)) for name, (x, y) in zip(names, pads)}

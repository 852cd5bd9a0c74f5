"""
Node parameters: the registry's entries declared with descriptors (text, range, read-only).

The entries (name, default, range, unit, doc, readers) are in
:mod:`booby_inspection.core.param_registry`; this module builds their rclpy
``ParameterDescriptor`` s and declares them (a node's own: ``declare_params(self,
node_params('world'))``).
"""

import dataclasses
import functools
import os
from types import SimpleNamespace

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from .. import ros_protocol as rp
from ..core.config import MissionConfig, resolve_path
from ..core.param_registry import get, mission_params, node_params, Param

__all__ = ['declare', 'declare_fleet', 'declare_mission_config', 'declare_param',
           'declare_params', 'is_real_time', 'load_mission_map', 'MISSION_PARAMS', 'node_params',
           'Param', 'with_depot']

# Mission parameters every node declares (read-only), from the registry.
MISSION_PARAMS = mission_params()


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


def declare_param(node, param: Param):
    """Declare registry entry ``param`` on ``node`` with its descriptor; return its value."""
    default = list(param.default) if isinstance(param.default, tuple) else param.default
    return declare(node, param.name, default, param.text, lo=param.lo, hi=param.hi,
                   read_only=param.read_only)


def declare_params(node, params):
    """Declare every registry entry of ``params`` on ``node``; return their values by name."""
    return SimpleNamespace(**{p.name: declare_param(node, p) for p in params})


def is_real_time(flight_backend):
    """Whether ``flight_backend`` (a parameter value) means a real-time mission; checks it."""
    from ..core.errors import ConfigError
    if flight_backend not in ('sim', 'crazyswarm'):
        raise ConfigError(f'flight_backend {flight_backend!r}: sim or crazyswarm')
    return flight_backend == 'crazyswarm'


def declare_mission_config(node):
    """Declare every mission parameter (read-only) on ``node``; return their MissionConfig."""
    values = {p.name: declare_param(node, p) for p in MISSION_PARAMS}
    return with_depot(MissionConfig.from_params(values))


def declare_fleet(node, n_uavs):
    """Declare ``fleet_file``; return the names of its first ``n_uavs`` robots (blocks on I/O)."""
    path = declare_param(node, get('fleet_file'))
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

    The core's pads (``core.pads.mission_pads``, the engine's own). The stand-in server
    puts its robots there; a real-time uav flies home there.
    """
    from ..core.pads import mission_pads
    depot = tuple(float(v) for v in pipe_map.cell_to_xy(*config.depot))
    pads = mission_pads(pipe_map, depot, len(names), config)
    return {name: (float(x), float(y)) for name, (x, y) in zip(names, pads)}

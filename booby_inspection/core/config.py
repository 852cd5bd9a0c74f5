"""
Mission configuration: one ROS-parameter YAML file read by the CLI and by every node.

The file has the ROS 2 parameter layout (``/**: ros__parameters: {...}`` and/or
``<node_name>: ros__parameters: {...}``); the core reads the same keys the nodes
declare, so a mission run in-process and over ROS uses identical settings.
"""

from dataclasses import asdict, dataclass, fields
import math
import os


from .errors import ConfigError
from .yaml_file import read_yaml

PACKAGE = 'booby_inspection'


def package_share():
    """Return the folder that holds config/ and maps/: the ROS share dir, else the source tree."""
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    if os.path.isdir(os.path.join(here, 'config')):
        return here
    try:  # installed by colcon / apt: share/booby_inspection
        from ament_index_python.packages import get_package_share_directory
        return get_package_share_directory(PACKAGE)
    except Exception:  # noqa: B902 - any failure means "not installed that way"
        return here


def resolve_path(path, base=None):
    """Resolve a data path: absolute, relative to cwd if it exists, else to the package share."""
    path = os.path.expanduser(os.fspath(path))
    if os.path.isabs(path):
        return path
    if base is not None and os.path.exists(os.path.join(base, path)):
        return os.path.join(base, path)
    if os.path.exists(path):
        return os.path.abspath(path)
    return os.path.join(package_share(), path)


def default_config_path():
    """Return the bundled mission config: share/booby_inspection/config/mission.yaml."""
    return os.path.join(package_share(), 'config', 'mission.yaml')


def load_ros_params(path, node_name=None):
    """
    Flat ``{name: value}`` from a ROS parameter YAML (``/**`` merged with ``node_name``).

    Every top-level key must be a node section (``/**`` or a node name) holding a
    ``ros__parameters`` mapping, as rcl requires; a parameter that no node or planner
    reads is an error (:func:`.config_keys.check_keys`).

    :raises ConfigError: naming the file and the offending key.
    """
    from .config_keys import check_keys
    doc = read_yaml(path, ConfigError, 'config file')
    if not isinstance(doc, dict) or not doc:
        raise ConfigError(f'config {path} must map node names to ros__parameters '
                          "(e.g. '/**: {ros__parameters: {uavs: 4}}')")
    for key, section in doc.items():
        if not isinstance(section, dict) or not isinstance(section.get('ros__parameters'), dict):
            raise ConfigError(f'config {path}: top-level key {key!r} is not a node section '
                              "with a ros__parameters mapping (expected '/**:' or a node "
                              "name, then 'ros__parameters:', then the parameters)")
        check_keys(path, flatten(section['ros__parameters']))
    params = {}
    for key in ['/**'] + ([node_name, '/' + node_name] if node_name else []):
        if key in doc:
            params.update(flatten(doc[key]['ros__parameters']))
    return params


def flatten(tree, prefix=''):
    """Return a nested mapping as flat ``{'a.b': value}`` (how ROS names nested parameters)."""
    out = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            out.update(flatten(value, name + '.'))
        else:
            out[name] = value
    return out


def coerce(value, default, name, what='config value'):
    """
    Convert ``value`` to the type of ``default`` (tuple of ints, bool, int, float or str).

    An int parameter rejects a float with a fractional part.

    :raises ConfigError: naming ``name`` when the value does not fit.
    """
    try:
        if isinstance(default, tuple):
            if isinstance(value, (str, bytes)) or any(isinstance(v, bool) for v in value):
                raise TypeError
            return tuple(_integer(v) for v in value)
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise TypeError
            return value
        if isinstance(value, bool) and isinstance(default, (int, float)):
            raise TypeError     # True is not a number of UAVs
        if isinstance(default, int):
            return _integer(value)
        if isinstance(default, float):
            number = float(value)
            if not math.isfinite(number):
                raise ValueError
            return number
        return str(value)
    except (TypeError, ValueError, OverflowError):
        kind = 'finite float' if isinstance(default, float) else type(default).__name__
        raise ConfigError(f'{what} {name}={value!r} is not a valid {kind}') from None


def _integer(value):
    """Return ``value`` as an int; ValueError unless a whole number that fits 64 bits (ROS)."""
    if isinstance(value, float) and not value.is_integer():
        raise ValueError
    number = int(value)
    if not -2 ** 63 <= number < 2 ** 63:
        raise ValueError
    return number


@dataclass
class MissionConfig:
    """Every setting of a mission. Units: m, s, J. Defaults are the paper's (Tables 2, 6)."""

    map: str = 'maps/sprinkler_floor.yaml'  # noqa: A003
    depot: tuple = (-1, -1)              # grid (row, col) of the take-off cell; -1 -1: the map's
    uavs: int = 8
    severity: str = 'advanced'
    seed: int = 1
    scenarios_file: str = 'config/scenarios.yaml'
    speed: float = 1.0                   # m/s
    energy_rate: float = 5.8             # mu, J/s while flying or hovering
    battery_capacity: float = 2430.0     # delta_m, J
    battery_reserve: float = 0.0         # J kept beyond the energy to reach the depot
    dwell_time: float = 0.0              # s spent inspecting a cell on arrival
    loss_detection_delay: float = 2.0    # s from a UAV's loss until the fleet knows of it
    zones_k: int = 7                     # k-means zones; 0 means "auto"
    zones_k_max: int = 12                # upper k tried by auto
    zones_n_init: int = 4                # k-means restarts
    temp_request_threshold: float = 0.7  # X: uninspected fraction above which temps are asked
    leave_threshold: float = 0.3         # uninspected fraction below which a primary may leave
    fitness_w_defects: float = 2.0       # Eq. 8 weight of D_num
    fitness_w_cost: float = 1.0          # Eq. 8 weight of Cost (m)
    # Separation and airspace (core/separation.py, docs/core.md "Separation"): one block.
    separation: bool = True              # deconflict the flights (False: measure only)
    separation_radius_xy: float = 0.125  # m, ellipsoid's horizontal radius (Crazyswarm2)
    separation_radius_z: float = 0.375   # m, ellipsoid's vertical radius (Crazyswarm2)
    separation_threshold: float = 1.97   # conflict below this scaled distance (Crazyswarm2)
    separation_time_margin: float = 0.5  # s a leg's volume is held past its nominal arrival
    separation_reserve: float = 20.0     # s of hover the battery rule keeps for holds, climbs
    inspection_altitude: float = 1.0     # m, hover and cruise altitude, under the pipes
    airspace_floor: float = 0.0          # m, the floor (the pads are on it)
    airspace_ceiling: float = 2.5        # m, highest altitude allowed (crossing layers)
    pad_spacing: float = 0.5             # m between simulated pads; 0: all at the depot

    def validate(self):
        """Raise ConfigError on impossible values; return self."""
        checks = [
            (self.uavs >= 1, f'uavs must be >= 1, got {self.uavs}'),
            (self.seed >= 0, f'seed must be >= 0, got {self.seed}'),
            (self.speed > 0, f'speed must be > 0 m/s, got {self.speed}'),
            (self.energy_rate > 0, f'energy_rate must be > 0 J/s, got {self.energy_rate}'),
            (self.battery_capacity > 0, 'battery_capacity must be > 0 J'),
            (0 <= self.battery_reserve < self.battery_capacity,
             'battery_reserve must be in [0, battery_capacity)'),
            (self.dwell_time >= 0, 'dwell_time must be >= 0 s'),
            (self.loss_detection_delay >= 0, 'loss_detection_delay must be >= 0 s'),
            (self.zones_k >= 0, 'zones_k must be >= 1, or 0 for auto'),
            (self.zones_k_max >= 2, 'zones_k_max must be >= 2'),
            (self.zones_n_init >= 1, f'zones_n_init must be >= 1, got {self.zones_n_init}'),
            (self.fitness_w_defects >= 0 and self.fitness_w_cost >= 0,
             'fitness_w_defects and fitness_w_cost must be >= 0'),
            (0 <= self.temp_request_threshold <= 1, 'temp_request_threshold must be in [0, 1]'),
            (0 <= self.leave_threshold <= 1, 'leave_threshold must be in [0, 1]'),
            (len(tuple(self.depot)) == 2, 'depot must be [row, col]'),
            (0 < self.separation_radius_xy <= 10 and 0 < self.separation_radius_z <= 10,
             'separation_radius_xy and separation_radius_z must be in (0, 10] m'),
            (0 < self.separation_threshold <= 10, 'separation_threshold must be in (0, 10]'),
            (0 <= self.separation_time_margin <= 60,
             'separation_time_margin must be in [0, 60] s'),
            (0 <= self.separation_reserve <= 600, 'separation_reserve must be in [0, 600] s'),
            (self.airspace_floor < self.inspection_altitude <= self.airspace_ceiling,
             'the airspace needs airspace_floor < inspection_altitude <= airspace_ceiling (m)'),
            (self.pad_spacing >= self.separation_threshold * self.separation_radius_xy or (
                self.pad_spacing == 0 and not self.separation),
             'pad_spacing must be at least separation_threshold x separation_radius_xy (m), '
             "or 0 (every UAV at the depot, the paper's model) with separation false"),
        ]
        for ok, message in checks:
            if not ok:
                raise ConfigError(message)
        return self

    @classmethod
    def from_params(cls, params):
        """Build from a flat parameter dict; unknown keys are ignored (they belong to nodes)."""
        known = {f.name: f for f in fields(cls)}
        values = {}
        for name, value in params.items():
            if name not in known:
                continue
            values[name] = coerce(value, known[name].default, name)
        return cls(**values).validate()

    @classmethod
    def load(cls, path=None, node_name=None, **overrides):
        """Load from a ROS parameter YAML (the bundled one by default), then apply overrides."""
        params = load_ros_params(path or default_config_path(), node_name)
        params.update({k: v for k, v in overrides.items() if v is not None})
        return cls.from_params(params)

    def as_dict(self):
        """Plain dict (JSON-ready)."""
        out = asdict(self)
        out['depot'] = list(self.depot)
        return out

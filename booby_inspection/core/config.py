"""
Mission configuration: one ROS-parameter YAML file read by the CLI and by every node.

The file has the ROS 2 parameter layout (``/**: ros__parameters: {...}`` and/or
``<node_name>: ros__parameters: {...}``); the core reads the same keys the nodes
declare, so a mission run in-process and over ROS uses identical settings.
"""

from dataclasses import asdict, field, fields, make_dataclass
import math
import os
from typing import Any, TYPE_CHECKING

from .errors import ConfigError
from .param_registry import mission_params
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


class _MissionMethods:
    """What MissionConfig does; its fields are the mission entries of the parameter registry."""

    def validate(self):
        """Raise ConfigError on impossible values (the registry's ranges and more); return self."""
        for param in mission_params():
            why = param.range_error(getattr(self, param.name))
            if why is not None:
                raise ConfigError(why)
        if not self.battery_reserve < self.battery_capacity:
            raise ConfigError('battery_reserve must be in [0, battery_capacity)')
        if len(tuple(self.depot)) != 2:
            raise ConfigError('depot must be [row, col]')
        if not self.airspace_floor < self.inspection_altitude <= self.airspace_ceiling:
            raise ConfigError('the airspace needs airspace_floor < inspection_altitude <= '
                              'airspace_ceiling (m)')
        if not (self.pad_spacing >= self.separation_threshold * self.separation_radius_xy
                or (self.pad_spacing == 0 and not self.separation)):
            raise ConfigError('pad_spacing must be at least separation_threshold x '
                              'separation_radius_xy (m), or 0 (every UAV at the depot, the '
                              "paper's model) with separation false")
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


_DOC = """
    Every setting of a mission. Units: m, s, J. Defaults are the paper's (Tables 2, 6).

    One field per mission entry of :data:`.param_registry.PARAMS` (name, default, range,
    unit and meaning are there): ``map``, ``depot`` (grid (row, col) of the take-off
    cell; (-1, -1): the map's), ``uavs``, ``severity``, ``seed``, ``speed`` (m/s),
    ``energy_rate`` (J/s), ``battery_capacity`` and ``battery_reserve`` (J), ...
    """

if TYPE_CHECKING:
    class MissionConfig(_MissionMethods):
        """What a type checker sees: the fields come from the registry at run time."""

        def __init__(self, **values: Any) -> None: ...

        def __getattr__(self, name: str) -> Any: ...
else:
    MissionConfig = make_dataclass(
        'MissionConfig', [(p.name, type(p.default), field(default=p.default))
                          for p in mission_params()],
        bases=(_MissionMethods,), namespace={'__module__': __name__, '__doc__': _DOC})

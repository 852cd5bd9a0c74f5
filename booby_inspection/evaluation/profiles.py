"""
Sweep profiles: the grid of an evaluation (planners x U x severities x runs) and its seeds.

A profile is a plain YAML file, ``config/profiles/<name>.yaml`` for the bundled
ones (``paper``, ``quick``) or any path::

    planners: [booby, aco, pso, ota, random]
    uavs: [2, 4, 6, 8, 10, 12, 14, 16]
    severities: [simple, average, advanced]
    runs: 30
    base_seed: 1
    map: maps/sprinkler_floor.yaml     # optional; default: the mission config's map
    config: config/mission.yaml        # optional ROS parameter YAML
    params: {aco: {patience: 30}}      # optional overrides of that file, nested like it

Run ``r`` (0-based) has seed ``base_seed + r`` for every planner, U and
severity: all planners meet the same defect scenarios (paired comparison), and
growing ``runs`` or the grid later keeps every seed already used.
"""

from dataclasses import dataclass, field
import os

from ..core.config import flatten, package_share
from ..core.errors import ConfigError
from ..core.planners.registry import PLANNERS
from ..core.yaml_file import read_yaml

KEYS = ('planners', 'uavs', 'severities', 'runs', 'base_seed', 'map', 'config', 'params')


@dataclass(frozen=True)
class Task:
    """
    One mission of a sweep: its key fields and the seed it is flown with.

    :ivar planner: planner name (registry).
    :ivar uavs: fleet size U.
    :ivar severity: defect preset name.
    :ivar run: run index, 0-based.
    :ivar seed: mission seed (defects, zones, roles, planner rng).

    """

    planner: str
    uavs: int
    severity: str
    run: int
    seed: int

    @property
    def key(self):
        """Return the unique name of this run, e.g. ``booby_U08_simple_r003``."""
        return run_key(self.planner, self.uavs, self.severity, self.run)


def run_key(planner, uavs, severity, run):
    """Return the store key of one run (file-name safe, sorts by U and run)."""
    return f'{planner}_U{int(uavs):02d}_{severity}_r{int(run):03d}'


@dataclass
class Profile:
    """
    A sweep grid; see the module docstring for the YAML form.

    :ivar name: profile name (file stem).
    :ivar planners: planner names, in report order.
    :ivar uavs: fleet sizes U.
    :ivar severities: defect preset names.
    :ivar runs: runs per (planner, U, severity) cell.
    :ivar base_seed: seed of run 0; run r uses ``base_seed + r``.
    :ivar map: nav2 map YAML or None (the mission config's map).
    :ivar config: ROS parameter YAML or None (the bundled config/mission.yaml).
    :ivar params: flat parameter overrides (``aco.patience``...).
    :ivar path: the file it was read from, if any.

    """

    name: str
    planners: list
    uavs: list
    severities: list
    runs: int
    base_seed: int = 1
    map: str = None  # noqa: A003
    config: str = None
    params: dict = field(default_factory=dict)
    path: str = None

    def seed(self, run):
        """Return the mission seed of run index ``run``."""
        return int(self.base_seed) + int(run)

    def tasks(self):
        """Return every Task of the grid, planner-major, in a stable order."""
        return [Task(p, u, s, r, self.seed(r))
                for p in self.planners for u in self.uavs for s in self.severities
                for r in range(self.runs)]

    def describe(self):
        """Return a one-line summary of the grid."""
        return (f'profile {self.name}: {len(self.planners)} planners x {len(self.uavs)} U x '
                f'{len(self.severities)} severities x {self.runs} runs = '
                f'{len(self.planners) * len(self.uavs) * len(self.severities) * self.runs} '
                'missions')

    def as_dict(self):
        """Return the profile as a JSON-ready dict."""
        return {'name': self.name, 'planners': list(self.planners), 'uavs': list(self.uavs),
                'severities': list(self.severities), 'runs': self.runs,
                'base_seed': self.base_seed, 'map': self.map, 'config': self.config,
                'params': dict(self.params)}


def profiles_dir():
    """Return the folder of the bundled profiles (config/profiles under the package share)."""
    return os.path.join(package_share(), 'config', 'profiles')


def bundled_profiles():
    """Return the names of the bundled profiles, sorted."""
    try:
        names = os.listdir(profiles_dir())
    except OSError:
        return []
    return sorted(n[:-5] for n in names if n.endswith('.yaml'))


def load_profile(name_or_path):
    """
    Load a profile by bundled name (``paper``) or by YAML path (blocks on file I/O).

    :raises ConfigError: for an unknown name, an unreadable file or a bad value.
    """
    text = os.fspath(name_or_path)
    # A bundled name stays a name even when the working folder holds a file or
    # folder of that name (``--out quick``); paths are spelt with a suffix or a
    # separator, or name an existing file.
    path_like = text.endswith(('.yaml', '.yml')) or os.sep in text
    if path_like or (os.path.isfile(text) and text not in bundled_profiles()):
        path = text
    else:
        path = os.path.join(profiles_dir(), text + '.yaml')
        if not os.path.exists(path):
            raise ConfigError(f'unknown sweep profile {text!r}; bundled: '
                              f'{", ".join(bundled_profiles()) or "none"} (or give a YAML path)')
    doc = read_yaml(path, ConfigError, 'sweep profile')
    name = os.path.splitext(os.path.basename(path))[0]
    return profile_from_dict(doc, name=name, path=os.path.abspath(path))


def profile_from_dict(doc, name='custom', path=None):
    """
    Build and check a Profile from its YAML mapping.

    :raises ConfigError: on a missing key, an unknown key or planner, or a bad value.
    """
    where = f'sweep profile {path or name}'
    if not isinstance(doc, dict):
        raise ConfigError(f'{where} must be a mapping of {", ".join(KEYS)}')
    unknown = sorted(set(doc) - set(KEYS))
    if unknown:
        raise ConfigError(f'{where}: unknown key(s) {", ".join(map(str, unknown))}; '
                          f'known: {", ".join(KEYS)}')
    missing = [k for k in ('planners', 'uavs', 'severities', 'runs') if k not in doc]
    if missing:
        raise ConfigError(f'{where}: missing key(s) {", ".join(missing)}')
    planners = _str_list(doc['planners'], 'planners', where)
    bad = [p for p in planners if p not in PLANNERS]
    if bad:
        raise ConfigError(f'{where}: unknown planner(s) {", ".join(bad)}; known: '
                          f'{", ".join(sorted(PLANNERS))}')
    severities = _str_list(doc['severities'], 'severities', where)
    try:
        uavs = [int(u) for u in doc['uavs']]
        runs = int(doc['runs'])
        base_seed = int(doc.get('base_seed', 1))
    except (TypeError, ValueError):
        raise ConfigError(f'{where}: uavs must be a list of integers, runs and base_seed '
                          'integers') from None
    if not uavs or min(uavs) < 1 or len(set(uavs)) != len(uavs):
        raise ConfigError(f'{where}: uavs must be distinct integers >= 1, got {uavs}')
    if runs < 1:
        raise ConfigError(f'{where}: runs must be >= 1, got {runs}')
    params = doc.get('params') or {}
    if not isinstance(params, dict):
        raise ConfigError(f'{where}: params must be a mapping (nested like mission.yaml)')
    base = os.path.dirname(path) if path else None
    return Profile(name=name, planners=planners, uavs=sorted(uavs), severities=severities,
                   runs=runs, base_seed=base_seed, map=_opt_path(doc.get('map'), base),
                   config=_opt_path(doc.get('config'), base), params=flatten(params),
                   path=path)


def _str_list(value, key, where):
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)) or not value:
        raise ConfigError(f'{where}: {key} must be a non-empty list')
    out = [str(v) for v in value]
    if len(set(out)) != len(out):
        raise ConfigError(f'{where}: {key} has duplicates: {out}')
    return out


def _opt_path(value, base):
    """Keep a path relative to the profile's folder when it exists there (else as given)."""
    if value is None:
        return None
    value = str(value)
    if base and not os.path.isabs(value) and os.path.exists(os.path.join(base, value)):
        return os.path.join(base, value)
    return value

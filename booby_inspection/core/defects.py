"""
Hidden-defect scenarios: seeded hotspots of corrosion on the pipe network (paper Table 3).

A severity preset gives the number of hotspots, the defects per hotspot and the hotspot
radius (cells). Drawing a scenario, all from one numpy Generator seeded with ``seed``:

1. Hotspot centres are distinct random network cells, drawn uniformly among the network
   cells whose radius holds at least ``defects_per_hotspot`` network cells still free
   (so a centre can always take its count; overlapping hotspots share no defect cell).
2. Each defect is a draw from an isotropic multivariate normal around the centre with
   covariance ``diag(sigma^2, sigma^2)``, ``sigma = radius / 2`` cells per axis (about 86 %
   of draws fall inside the radius); draws outside the radius are rejected, the rest
   snapped to the nearest network cell, which must lie within the radius and be free
   (else the draw is rejected too).
3. After ``DRAW_FACTOR * defects_per_hotspot`` draws, a hotspot still short of its count
   takes the free network cells within its radius nearest to its centre first.

Distances are between cell centres in grid cells (rows, columns).
"""

from dataclasses import dataclass
import json
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, TYPE_CHECKING, Union

import numpy as np
from numpy.typing import ArrayLike

from .arrays import BoolArray, FloatArray, IntArray
from .errors import ScenarioError
from .yaml_file import read_yaml

if TYPE_CHECKING:       # annotations only: scipy is imported where it is used
    from scipy.spatial import cKDTree

    from .pipe_map import PipeMap

Preset = Dict[str, int]     #: {hotspots, defects_per_hotspot, radius_cells}
PathLike = Union[str, 'os.PathLike[str]']

DEFAULT_PRESETS = {
    'simple': {'hotspots': 3, 'defects_per_hotspot': 10, 'radius_cells': 30},
    'average': {'hotspots': 9, 'defects_per_hotspot': 20, 'radius_cells': 30},
    'advanced': {'hotspots': 27, 'defects_per_hotspot': 30, 'radius_cells': 30},
}
PRESET_KEYS = ('hotspots', 'defects_per_hotspot', 'radius_cells')
SIGMA_PER_RADIUS = 0.5     # sigma of the normal per axis, as a fraction of the radius
DRAW_FACTOR = 20           # random draws per wanted defect before the nearest-first fill
CENTRE_TRIES = 50          # random centre draws before searching all eligible centres


def load_presets(path: Optional[PathLike] = None) -> Dict[str, Preset]:
    """
    Severity presets ``{name: {hotspots, defects_per_hotspot, radius_cells}}``.

    :param path: a YAML file with a ``severities:`` mapping; None gives the built-in
        paper presets. Presets in the file are added to (or replace) the built-in ones.

    :raises ScenarioError: for an unreadable file or a preset with missing/invalid values.

    """
    presets = {name: dict(p) for name, p in DEFAULT_PRESETS.items()}
    if path is None:
        return presets
    doc = read_yaml(path, ScenarioError, 'scenario presets file')
    if not isinstance(doc, dict) or not isinstance(doc.get('severities'), dict):
        raise ScenarioError(f'presets file {path} needs a "severities:" mapping')
    for name, preset in doc['severities'].items():
        presets[str(name)] = _check_preset(name, preset, path)
    return presets


def _check_preset(name: object, preset: object, source: object) -> Preset:
    if not isinstance(preset, dict):
        raise ScenarioError(f'{source}: severity {name!r} must map {", ".join(PRESET_KEYS)}')
    missing = [k for k in PRESET_KEYS if k not in preset]
    if missing:
        raise ScenarioError(f'{source}: severity {name!r} lacks key(s): {", ".join(missing)}')
    out: Preset = {}
    for key in PRESET_KEYS:
        value = preset[key]
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ScenarioError(f'{source}: severity {name!r} {key} must be an integer >= 1, '
                                f'got {value!r}')
        out[key] = value
    return out


@dataclass
class DefectScenario:
    """
    Hidden defects on a map's network cells.

    :ivar severity: preset name.
    :ivar seed: seed of the numpy Generator that drew it.
    :ivar radius_cells: hotspot radius (cells).
    :ivar hotspots: int array (H,) of hotspot-centre network cell indices.
    :ivar defects: int array (D,) of defect network cell indices, sorted, unique.
    :ivar defect_hotspot: int array (D,): for each defect, its hotspot's position in hotspots.
    :ivar n_cells: network cells N of the map it was drawn on (0 if unknown).
    :ivar map_name: name of that map.

    """

    severity: str
    seed: int
    radius_cells: int
    hotspots: IntArray
    defects: IntArray
    defect_hotspot: IntArray
    n_cells: int = 0
    map_name: str = ''

    def __post_init__(self) -> None:
        self.hotspots = _indices(self.hotspots, 'hotspots')
        self.defects = _indices(self.defects, 'defects')
        self.defect_hotspot = _indices(self.defect_hotspot, 'defect_hotspot')
        if self.defects.shape != self.defect_hotspot.shape:
            raise ScenarioError('scenario: defects and defect_hotspot differ in length')
        if self.defects.size and np.any(np.diff(self.defects) <= 0):
            raise ScenarioError('scenario: defects must be sorted and distinct cell indices')
        if self.defect_hotspot.size and (self.defect_hotspot.min() < 0
                                         or self.defect_hotspot.max() >= self.hotspots.size):
            raise ScenarioError('scenario: defect_hotspot refers to a missing hotspot')
        if self.n_cells and (np.any(self.defects < 0) or np.any(self.defects >= self.n_cells)
                             or np.any(self.hotspots < 0)
                             or np.any(self.hotspots >= self.n_cells)):
            raise ScenarioError(f'scenario: cell index outside 0..{self.n_cells - 1}')

    def mask(self, n_cells: int) -> BoolArray:
        """Bool array (n_cells,): True on defect cells (the ``is_defect`` lookup)."""
        if self.defects.size and self.defects.max() >= n_cells:
            raise ScenarioError(f'scenario has defect cell {int(self.defects.max())} but the '
                                f'map has only {n_cells} network cells')
        out = np.zeros(int(n_cells), dtype=bool)
        out[self.defects] = True
        return out

    def counts(self) -> IntArray:
        """Defects per hotspot, int array (H,)."""
        return np.bincount(self.defect_hotspot, minlength=self.hotspots.size)

    def to_dict(self) -> Dict[str, Any]:
        """JSON-ready dict."""
        return {
            'severity': self.severity, 'seed': int(self.seed),
            'radius_cells': int(self.radius_cells), 'n_cells': int(self.n_cells),
            'map_name': self.map_name, 'hotspots': self.hotspots.tolist(),
            'defects': self.defects.tolist(), 'defect_hotspot': self.defect_hotspot.tolist(),
        }

    @classmethod
    def from_dict(cls, data: object) -> 'DefectScenario':
        """Inverse of ``to_dict``; ScenarioError for missing or invalid fields."""
        keys = ('severity', 'seed', 'radius_cells', 'hotspots', 'defects', 'defect_hotspot')
        if not isinstance(data, dict):
            raise ScenarioError('scenario must be a JSON object')
        missing = [k for k in keys if k not in data]
        if missing:
            raise ScenarioError(f'scenario lacks key(s): {", ".join(missing)}')
        try:
            return cls(severity=str(data['severity']), seed=int(data['seed']),
                       radius_cells=int(data['radius_cells']), hotspots=data['hotspots'],
                       defects=data['defects'], defect_hotspot=data['defect_hotspot'],
                       n_cells=int(data.get('n_cells', 0)),
                       map_name=str(data.get('map_name', '')))
        except (TypeError, ValueError, OverflowError):
            raise ScenarioError('scenario fields must be numbers, and hotspots, defects and '
                                'defect_hotspot lists of cell indices (64-bit integers)') \
                from None

    def check_map(self, pipe_map: 'PipeMap') -> 'DefectScenario':
        """Raise ScenarioError unless this scenario fits ``pipe_map``'s network; return self."""
        if self.n_cells and self.n_cells != pipe_map.n_cells:
            raise ScenarioError(f'scenario was drawn on a map of {self.n_cells} network cells, '
                                f'this map has {pipe_map.n_cells}')
        self.mask(pipe_map.n_cells)
        return self


def _indices(values: ArrayLike, what: str) -> IntArray:
    """Return ``values`` as an int64 array (N,); ScenarioError unless all are indices >= 0."""
    try:
        arr = np.asarray(values)
        if arr.size and arr.dtype.kind not in 'iu':
            if arr.dtype.kind != 'f' or not np.all(np.isfinite(arr)):
                raise ValueError
            if np.any(arr != np.round(arr)) or np.any(np.abs(arr) >= 2 ** 53):
                raise ValueError
        arr = arr.astype(np.int64).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        raise ScenarioError(f'scenario: {what} must be a list of cell indices (integers), '
                            f'got {str(values)[:60]}') from None
    if arr.size and arr.min() < 0:
        raise ScenarioError(f'scenario: {what} must be cell indices >= 0, got {int(arr.min())}')
    return arr


def save_scenario(scenario: DefectScenario, path: PathLike) -> PathLike:
    """Write the scenario as JSON; returns the path."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    with open(path, 'w', encoding='utf-8') as f:
        json.dump(scenario.to_dict(), f)
    return path


def load_scenario(path: PathLike) -> DefectScenario:
    """Read a scenario JSON file; ScenarioError with a one-line reason if unusable."""
    try:
        with open(path, encoding='utf-8') as f:
            data = json.load(f)
    except FileNotFoundError:
        raise ScenarioError(f'scenario file not found: {path}') from None
    except RecursionError:
        raise ScenarioError(f'cannot read scenario {path}: nested too deeply') from None
    except (OSError, ValueError) as exc:
        raise ScenarioError(f'cannot read scenario {path}: {" ".join(str(exc).split())}') from None
    try:
        return DefectScenario.from_dict(data)
    except ScenarioError as exc:
        raise ScenarioError(f'{path}: {exc}') from None


def resolve_preset(severity: str, presets: Optional[Mapping[str, object]] = None) -> Preset:
    """Return the preset dict for ``severity``; ScenarioError listing the known ones if unknown."""
    presets = DEFAULT_PRESETS if presets is None else presets
    if severity not in presets:
        raise ScenarioError(f'unknown severity {severity!r}; known: {", ".join(sorted(presets))}')
    return _check_preset(severity, presets[severity], 'presets')


def make_scenario(pipe_map: 'PipeMap', severity: str = 'advanced', seed: int = 0,
                  presets: Optional[Mapping[str, object]] = None) -> DefectScenario:
    """
    Draw a defect scenario on ``pipe_map`` (see the module docstring for the method).

    :param pipe_map: the PipeMap.
    :param severity: a preset name of ``presets``.
    :param seed: integer seed; the same map, severity and seed give the same scenario.
    :param presets: ``{name: preset}`` as from ``load_presets``; None for the paper's.

    :raises ScenarioError: for an unknown severity or one the map cannot hold.

    """
    preset = resolve_preset(severity, presets)
    n_hot, per_hot, radius = (preset[k] for k in PRESET_KEYS)
    n = pipe_map.n_cells
    if n_hot * per_hot > n:
        raise ScenarioError(f'severity {severity!r} needs {n_hot * per_hot} defects but map '
                            f'{pipe_map.name!r} has only {n} network cells')
    rng = np.random.default_rng(int(seed))
    cells = pipe_map.cells.astype(float)
    from scipy.spatial import cKDTree     # here: scipy.signal and .spatial cost ~1 s
    tree = cKDTree(cells)
    free = np.ones(n, dtype=bool)
    hotspots: List[int] = []
    defects: List[int] = []
    owner: List[int] = []
    for k in range(n_hot):
        centre = _draw_centre(rng, pipe_map, tree, free, hotspots, per_hot, radius, severity, k)
        chosen = _draw_defects(rng, cells, tree, free, centre, per_hot, radius)
        free[chosen] = False
        hotspots.append(centre)
        defects.extend(chosen)
        owner.extend([k] * len(chosen))
    order = np.argsort(defects)
    return DefectScenario(severity=severity, seed=int(seed), radius_cells=radius,
                          hotspots=np.array(hotspots, dtype=np.int64),
                          defects=np.array(defects, dtype=np.int64)[order],
                          defect_hotspot=np.array(owner, dtype=np.int64)[order],
                          n_cells=n, map_name=pipe_map.name)


def _free_within(tree: 'cKDTree', free: BoolArray, cell_xy: ArrayLike,
                 radius: float) -> IntArray:
    ball = np.array(tree.query_ball_point(cell_xy, radius + 1e-9), dtype=np.int64)
    return ball[free[ball]]


def _draw_centre(rng: np.random.Generator, pipe_map: 'PipeMap', tree: 'cKDTree',
                 free: BoolArray, taken: Sequence[int], per_hot: int, radius: int,
                 severity: str, k: int) -> int:
    """Draw a random network cell, not yet a centre, whose radius holds per_hot free cells."""
    n = pipe_map.n_cells
    for _ in range(CENTRE_TRIES):
        c = int(rng.integers(n))
        if c not in taken and _free_within(tree, free, pipe_map.cells[c], radius).size >= per_hot:
            return c
    # Rare (a sparse or crowded map): count free cells within the radius of every cell.
    yy, xx = np.mgrid[-radius:radius + 1, -radius:radius + 1]
    disc = (yy ** 2 + xx ** 2 <= radius ** 2).astype(float)
    grid = np.zeros(pipe_map.shape)
    grid[pipe_map.cells[free, 0], pipe_map.cells[free, 1]] = 1.0
    from scipy.signal import fftconvolve  # to import, which a CLI error need not pay
    counts = np.rint(fftconvolve(grid, disc, mode='same'))[pipe_map.cells[:, 0],
                                                           pipe_map.cells[:, 1]]
    ok = counts >= per_hot
    ok[list(taken)] = False
    if not ok.any():
        most = int(counts.max())
        raise ScenarioError(f'map {pipe_map.name!r} cannot hold severity {severity!r}: hotspot '
                            f'{k + 1} needs {per_hot} free network cells within {radius} cells, '
                            f'at most {most} are')
    return int(rng.choice(np.flatnonzero(ok)))


def _draw_defects(rng: np.random.Generator, cells: FloatArray, tree: 'cKDTree',
                  free: BoolArray, centre: int, per_hot: int, radius: int) -> List[int]:
    """``per_hot`` distinct free network cells within ``radius`` of ``centre`` (cells)."""
    mean = cells[centre]
    sigma = SIGMA_PER_RADIUS * radius
    cov = np.diag([sigma ** 2, sigma ** 2])
    chosen: List[int] = []
    picked = set()

    budget = DRAW_FACTOR * per_hot
    while len(chosen) < per_hot and budget > 0:
        batch = min(budget, 2 * per_hot)
        budget -= batch
        points = rng.multivariate_normal(mean, cov, size=batch)
        inside = np.hypot(*(points - mean).T) <= radius
        _, nearest = tree.query(points[inside])
        for c in np.atleast_1d(nearest):
            c = int(c)
            if (free[c] and c not in picked
                    and np.hypot(*(cells[c] - mean)) <= radius + 1e-9):
                chosen.append(c)
                picked.add(c)
                if len(chosen) == per_hot:
                    break
    if len(chosen) < per_hot:  # nearest-first fill from the free cells within the radius
        pool = [c for c in _free_within(tree, free, mean, radius) if c not in picked]
        dist = np.hypot(*(cells[pool] - mean).T)
        for i in np.lexsort((pool, dist))[:per_hot - len(chosen)]:
            chosen.append(int(pool[i]))
    return chosen

"""
MissionResult: what a mission did, the paper's five metrics, and lower bounds.

One schema for the in-process simulator and the ROS ``metrics`` node. Units:
seconds (s), metres (m), joules (J). Metrics (paper section 5.2):

- ``mean_detection_time``: mean over defects of the time of their first inspection;
- ``total_distance``: sum of the UAVs' tour lengths (battery-swap trips included,
  the final flight back to the depot excluded; it is in ``return_distance``);
- ``max_tour_length``: the longest single tour;
- ``running_time``: planner time (initialisation + every decision, wall clock),
  with ``running_cpu_time`` the planner's own CPU time over the same calls
  (thread CPU clock; NaN where not measured) and ``wall_time`` the whole run;
- ``avg_energy``: total consumed energy over the tours / U.

Beside them, the separation flown (``separation``, :mod:`.separation_check`): the
closest approach of two airborne UAVs (``closest_approach``, m, and
``closest_fraction``, as a fraction of the ellipsoid's threshold: below 1 is a
conflict) and the number of ``conflicts`` (0 when deconflicted), per pair when not 0.

Lower bounds, so a reader sees how far a plan is from the physical limit
(proofs in docs/bounds.md; ``network_bounds`` holds those computed from the
network by :func:`~.bounds.network_bounds`):

- ``total_distance``: the largest of the Held-Karp bound (a degree-constrained
  MST with Lagrangian penalties), the battery-trip bound and the old bound;
- ``makespan``: max(total bound / U, farthest cell's distance) / v;
- ``mean_detection_time``: the bound on the mean inspection time over all cells,
  which bounds the expected mean detection time of a planner blind to the defects
  (a planner that searches around found defects may beat it);
- ``mean_inspection_time``: the same bound, against the mean over all cells of
  their inspection time (a bound for every planner);
- ``old_total_distance`` = (N - U) * cell size, ``old_makespan`` = that / U / v and
  ``old_mean_detection_time`` = mean over defects of depot-to-defect distance / v,
  the weaker bounds of earlier versions.
"""

from dataclasses import asdict, dataclass, field
import json
import math
from typing import Dict, List, Optional

import numpy as np

SCHEMA_VERSION = 1
METRIC_NAMES = ('mean_detection_time', 'total_distance', 'max_tour_length',
                'running_time', 'avg_energy')
# Metrics measured by a clock, not computed from the flights: they differ between two
# flights of the same mission (and the ROS mission has no planner CPU time: NaN).
TIMING_METRICS = frozenset({'running_time', 'running_cpu_time', 'wall_time',
                            'mean_decision_us'})


@dataclass
class UavTour:
    """One UAV's mission: inspected cells in order with their times, and its totals."""

    name: str
    cells: list = field(default_factory=list)        # network indices, in inspection order
    times: list = field(default_factory=list)        # s, inspection time of each cell
    waypoints: list = field(default_factory=list)    # cells flown to, -1 = depot (swap trips)
    distance: float = 0.0                            # m, tour (without the final return)
    energy: float = 0.0                              # J, consumed over the tour
    swaps: int = 0                                   # battery swaps at the depot
    return_distance: float = 0.0                     # m, final flight back to the depot
    roles: list = field(default_factory=list)        # [time s, role, zone] on each change
    lost_at: Optional[float] = None                  # s, when the UAV was lost (None: never)
    # every committed leg, the flight home included: [cell (-1: home), via pad, distance m,
    # J hovered before leaving, m climbed and descended to the pad, m after it (all of a
    # leg without a swap)]: the airspace's share
    legs: list = field(default_factory=list)


@dataclass
class MissionResult:
    """A mission's record and metrics; ``to_json``/``from_json`` round-trip it."""

    planner: str
    map_name: str
    n_cells: int
    n_uavs: int
    severity: str
    seed: int
    cell_size: float
    speed: float
    depot: list
    defects: list          # [{'cell', 'row', 'col', 'time', 'uav'}]
    tours: list            # [UavTour]
    planning_time: float   # s, planner initialisation
    decision_time: float   # s, sum of per-decision planner time
    decisions: int
    wall_time: float       # s, whole run
    makespan: float        # s, time of the last inspection
    config: dict = field(default_factory=dict)
    schema: int = SCHEMA_VERSION
    network_bounds: dict = field(default_factory=dict)   # bounds.network_bounds(): m, s
    planner_cpu_time: float = float('nan')   # s, planner's own CPU time (thread clock)
    # the flown separation (core/separation_check.py): closest_m, closest_fraction,
    # conflicts, pairs in conflict; empty in results older than it
    separation: dict = field(default_factory=dict)
    pads: list = field(default_factory=list)     # [x, y] m of each UAV's pad

    # -- metrics -------------------------------------------------------------
    @property
    def running_time(self) -> float:
        """Planner time (s): initialisation plus all decisions."""
        return self.planning_time + self.decision_time

    def metrics(self) -> Dict[str, float]:
        """Return the five paper metrics plus makespan and counts, as a dict."""
        times = [d['time'] for d in self.defects]
        found = [t for t in times if t is not None and not math.isnan(t)]
        distances = [t.distance for t in self.tours]
        total = float(sum(distances))
        inspected = [t for tour in self.tours for t in tour.times]
        return {
            'mean_detection_time': float(np.mean(found)) if found else float('nan'),
            'total_distance': total,
            'max_tour_length': float(max(distances)) if distances else 0.0,
            'running_time': self.running_time,
            'running_cpu_time': _nan_if_none(self.planner_cpu_time),
            'avg_energy': float(sum(t.energy for t in self.tours)) / max(1, self.n_uavs),
            'makespan': self.makespan,
            'wall_time': self.wall_time,
            'defects_found': len(found),
            'defects_total': len(times),
            'battery_swaps': int(sum(t.swaps for t in self.tours)),
            'return_distance': float(sum(t.return_distance for t in self.tours)),
            'mean_decision_us': 1e6 * self.decision_time / max(1, self.decisions),
            'mean_inspection_time': float(np.mean(inspected)) if inspected else float('nan'),
            'closest_approach': _nan_if_none(self.separation.get('closest_m')),
            'closest_fraction': _nan_if_none(self.separation.get('closest_fraction')),
            'conflicts': int(self.separation.get('conflicts', 0)),
        }

    def bounds(self) -> Dict[str, float]:
        """
        Lower bounds of total distance (m), makespan (s) and detection times (s).

        Records without ``network_bounds`` (older files) fall back to the old bounds.
        """
        dist = max(0, self.n_cells - self.n_uavs) * self.cell_size
        depot_detect = [d['depot_distance'] / self.speed for d in self.defects]
        old = {
            'old_total_distance': dist,
            'old_makespan': dist / max(1, self.n_uavs) / self.speed,
            'old_mean_detection_time': float(np.mean(depot_detect)) if depot_detect else 0.0,
        }
        net = self.network_bounds or {}
        out = {
            'total_distance': max(dist, net.get('total_distance', 0.0)),
            'makespan': max(old['old_makespan'], net.get('makespan', 0.0)),
            'mean_detection_time': net.get('mean_inspection_time',
                                           old['old_mean_detection_time']),
        }
        for key in ('total_distance_held_karp', 'total_distance_trips',
                    'mean_inspection_time'):
            if key in net:
                out[key] = net[key]
        out.update(old)
        return out

    def bound_ratios(self) -> Dict[str, float]:
        """
        Metric / lower bound for each bound (>= 1; 1 is the physical limit).

        Keys are the bounds' names; ``old_*`` and the parts of the total distance
        bound (``total_distance_held_karp``, ``total_distance_trips``) divide the
        metric they bound.
        """
        m = self.metrics()
        out = {}
        for name, bound in self.bounds().items():
            metric = name[len('old_'):] if name.startswith('old_') else name
            if metric.startswith('total_distance'):
                metric = 'total_distance'
            out[name] = m[metric] / bound if bound > 0 else float('nan')
        return out

    def differences(self, other: 'MissionResult', rel_tol: float = 1e-9,
                    abs_tol: float = 1e-6) -> List[str]:
        """
        Return how this record differs from ``other`` (a list of lines; empty: the same).

        Compared: the defects found, and per tour the cells, times, waypoints and swaps
        exactly, the distance, energy and return distance within the tolerances.
        Timings (planner, wall) are not compared.
        """
        diffs = []
        if len(self.defects) != len(other.defects):
            diffs.append(f'{len(self.defects)} defects recorded, the other has '
                         f'{len(other.defects)}')
        for mine, theirs in zip(self.tours, other.tours):
            for key in ('cells', 'times', 'waypoints', 'swaps'):
                if getattr(mine, key) != getattr(theirs, key):
                    diffs.append(f'{mine.name}: {key} differ')
            for key in ('distance', 'energy', 'return_distance'):
                a, b = getattr(mine, key), getattr(theirs, key)
                if not math.isclose(a, b, rel_tol=rel_tol, abs_tol=abs_tol):
                    diffs.append(f'{mine.name}: {key} {a} != {b}')
        return diffs

    # -- persistence ---------------------------------------------------------
    def to_dict(self) -> dict:
        """JSON-ready dict (record, metrics, bounds)."""
        out = asdict(self)
        out['metrics'] = self.metrics()
        out['bounds'] = self.bounds()
        out['bound_ratios'] = self.bound_ratios()
        return out

    def to_json(self, path: str) -> str:
        """Write the result as JSON to ``path`` (blocks on file I/O)."""
        with open(path, 'w', encoding='utf-8') as f:
            json.dump(strict_json(self.to_dict()), f, indent=1)
        return path

    @classmethod
    def from_dict(cls, data: dict) -> 'MissionResult':
        """Rebuild from :meth:`to_dict` output (derived keys are ignored)."""
        data = dict(data)
        if data.get('schema') != SCHEMA_VERSION:
            raise ValueError(f'unsupported MissionResult schema {data.get("schema")!r}')
        for key in ('metrics', 'bounds', 'bound_ratios'):
            data.pop(key, None)
        data['tours'] = [UavTour(**t) for t in data['tours']]
        for d in data['defects']:
            if d.get('time') is None:
                d['time'] = float('nan')
        return cls(**data)

    @classmethod
    def from_json(cls, path: str) -> 'MissionResult':
        """Load a result written by :meth:`to_json`."""
        with open(path, encoding='utf-8') as f:
            return cls.from_dict(json.load(f))


def strict_json(obj):
    """Convert NaN -> None and numpy scalars -> Python, recursively, for strict JSON."""
    if isinstance(obj, dict):
        return {k: strict_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict_json(v) for v in obj]
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return None if math.isnan(obj) else float(obj)
    return obj


def _nan_if_none(value):
    """Return ``value`` as a float, NaN for None (a JSON null read back)."""
    return float('nan') if value is None else float(value)

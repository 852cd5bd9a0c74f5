"""
Separation measured from the robots' own positions: closest approach and conflicts (ROS-free).

The rule is the core's separation model (:class:`~.separation.SeparationModel`, one place
for it): Crazyswarm2's ``check_ellipsoid_collisions`` by default, every robot an
axis-aligned ellipsoid of radii (rx, ry, rz) m, two robots in conflict when the distance
between their centres, each axis divided by its radius (the *scaled distance*), is below
``threshold``; the closest approach of a step is
:func:`~.separation.closest_approach`'s.

Only airborne robots conflict (both higher than ``airborne_z``): robots on the ground are
parked. Between two samples a robot moves on a straight line (the stand-in's robots do;
real ones between two 20 Hz poses nearly so), so the closest approach of a pair is found
on each segment of their relative motion, not only at the samples.

Used by the stand-in server (a crash: :func:`colliding_pairs`, each physics step) and by
a real-time mission's metrics node (:func:`trace_separation` over ``/<cf>/pose``). Units:
m, s.
"""

from dataclasses import asdict, dataclass
import itertools
import json
from typing import Dict, List, Mapping, Sequence, Tuple

import numpy as np

from .separation import closest_approach, SeparationModel

_DEFAULT = SeparationModel()
CRAZYSWARM2_RADII = tuple(float(v) for v in _DEFAULT.radii)  # m, x y z (the model's defaults)
CRAZYSWARM2_THRESHOLD = _DEFAULT.threshold                   # scaled distance
AIRBORNE_Z = 0.05                            # m: lower than this a robot is on the ground
# Where a real-time mission's result file carries it: result.json "metrics" -> this key.
RESULT_KEY = 'separation_from_poses'


def mission_rule(config) -> Tuple[Tuple[float, float, float], float]:
    """
    Return (radii (x, y, z) m, threshold) of a mission's separation rule.

    The core's :class:`~.separation.SeparationModel` of the MissionConfig (its
    ``separation_radius_xy``, ``separation_radius_z`` and ``separation_threshold``).
    """
    model = SeparationModel.from_config(config)
    return tuple(float(v) for v in model.radii), float(model.threshold)


def _radii(radii: Sequence[float]) -> np.ndarray:
    out = np.asarray(radii, dtype=float).reshape(3)
    if not np.all(out > 0):
        raise ValueError(f'ellipsoid radii must be > 0 m, got {list(radii)}')
    return out


def segment_minimum(d0: np.ndarray, d1: np.ndarray) -> np.ndarray:
    """
    Return the least norm along each straight segment ``d0[i]`` -> ``d1[i]`` (n x 3 arrays).

    For relative positions (scaled or in m) at both ends of a time step, this is the
    closest the pair came during that step (:func:`~.separation.closest_approach`).
    """
    d0, d1 = np.atleast_2d(d0), np.atleast_2d(d1)
    return closest_approach(d0, d1, np.zeros_like(d0), np.zeros_like(d1))[0]


def colliding_pairs(before: Mapping[str, Sequence[float]], after: Mapping[str, Sequence[float]],
                    radii: Sequence[float] = CRAZYSWARM2_RADII,
                    threshold: float = CRAZYSWARM2_THRESHOLD,
                    airborne_z: float = AIRBORNE_Z) -> List[Tuple[str, str, float]]:
    """
    Return (a, b, least scaled distance) of every airborne pair that conflicted in one step.

    :param before: {robot: (x, y, z) m} at the start of the step.
    :param after: {robot: (x, y, z) m} at its end (the same robots).

    A robot is airborne in the step when it is above ``airborne_z`` m at either end.
    """
    r = _radii(radii)
    names = [n for n in after if max(before[n][2], after[n][2]) > airborne_z]
    if len(names) < 2:
        return []
    p0 = np.array([before[n] for n in names], dtype=float) / r
    p1 = np.array([after[n] for n in names], dtype=float) / r
    ia, ib = np.triu_indices(len(names), k=1)
    least = segment_minimum(p0[ib] - p0[ia], p1[ib] - p1[ia])
    return [(names[a], names[b], float(s)) for a, b, s in zip(ia, ib, least) if s < threshold]


@dataclass
class PairSeparation:
    """
    The separation of one pair over a mission.

    :ivar closest_m: least distance while both were airborne (m).
    :ivar closest_scaled: least scaled distance (ellipsoid radii; below the threshold: a
        conflict).
    :ivar conflicts: times the pair entered a conflict.
    :ivar first_conflict_t: time of the first (s, the traces' clock; None: none).

    """

    closest_m: float
    closest_scaled: float
    conflicts: int
    first_conflict_t: float = None


def _pair(ta, pa, tb, pb, r, threshold, airborne_z):
    lo, hi = max(ta[0], tb[0]), min(ta[-1], tb[-1])
    if hi <= lo:
        return None
    t = np.union1d(ta[(ta >= lo) & (ta <= hi)], tb[(tb >= lo) & (tb <= hi)])
    a = np.column_stack([np.interp(t, ta, pa[:, k]) for k in range(3)])
    b = np.column_stack([np.interp(t, tb, pb[:, k]) for k in range(3)])
    up = (a[:, 2] > airborne_z) & (b[:, 2] > airborne_z)
    seg = up[:-1] | up[1:]          # a step in which both were airborne at one end
    if len(t) < 2 or not seg.any():
        return None
    d = b - a
    metres = segment_minimum(d[:-1][seg], d[1:][seg])
    scaled = segment_minimum((d / r)[:-1][seg], (d / r)[1:][seg])
    inside = np.zeros(len(t) - 1, dtype=bool)
    inside[seg] = scaled < threshold
    starts = np.flatnonzero(inside & ~np.concatenate(([False], inside[:-1])))
    return PairSeparation(float(metres.min()), float(scaled.min()), int(len(starts)),
                          float(t[starts[0]]) if len(starts) else None)


def trace_separation(traces: Mapping[str, Tuple[Sequence[float], Sequence[Sequence[float]]]],
                     radii: Sequence[float] = CRAZYSWARM2_RADII,
                     threshold: float = CRAZYSWARM2_THRESHOLD,
                     airborne_z: float = AIRBORNE_Z) -> Dict[str, object]:
    """
    Return the closest approach and the conflicts of every pair of time-stamped pose traces.

    :param traces: {robot: (times s ascending, [(x, y, z) m])}; a robot is interpolated
        linearly between its samples, and counted only between its first and last.
    :returns: a JSON-ready dict: ``closest_m`` (least distance of two airborne robots, m),
        ``closest_scaled`` (least scaled distance), ``closest_fraction`` (that / the
        threshold: 1 = the ellipsoids touch the threshold, below 1 a conflict),
        ``closest_pair``, ``conflicts`` (over all pairs), ``pairs`` ({"a-b": PairSeparation
        dict} of the pairs in conflict), ``radii_m``, ``threshold``, ``robots``, ``samples``,
        ``span_s`` (the first and last sample time, s; None without samples).
        ``closest_*`` are None when no two robots were airborne together.
    """
    r = _radii(radii)
    series = {}
    for name, (times, poses) in traces.items():
        t = np.asarray(times, dtype=float)
        p = np.asarray(poses, dtype=float).reshape(-1, 3)
        if len(t) >= 2:
            order = np.argsort(t, kind='stable')
            series[name] = (t[order], p[order])
    pairs = {}
    for a, b in itertools.combinations(sorted(series), 2):
        sep = _pair(*series[a], *series[b], r, threshold, airborne_z)
        if sep is not None:
            pairs[f'{a}-{b}'] = sep
    closest = min(pairs.items(), key=lambda kv: kv[1].closest_scaled, default=None)
    least_m = min((s.closest_m for s in pairs.values()), default=None)
    return {
        'closest_m': least_m,
        'closest_scaled': closest[1].closest_scaled if closest else None,
        'closest_fraction': closest[1].closest_scaled / threshold if closest else None,
        'closest_pair': closest[0].split('-') if closest else None,
        'conflicts': int(sum(s.conflicts for s in pairs.values())),
        'pairs': {k: asdict(s) for k, s in pairs.items() if s.conflicts},
        'radii_m': [float(v) for v in r],
        'threshold': float(threshold),
        'robots': len(series),
        'samples': int(sum(len(t) for t, _ in series.values())),
        'span_s': [float(min(t[0] for t, _ in series.values())),
                   float(max(t[-1] for t, _ in series.values()))] if series else None,
    }


def format_separation(sep: Mapping[str, object]) -> str:
    """Return one summary line of a :func:`trace_separation` dict."""
    if sep.get('closest_m') is None:
        return 'separation from poses: no two robots were airborne together'
    pairs = ', '.join(f'{k} {v["conflicts"]}' for k, v in sorted(sep['pairs'].items()))
    return (f'separation from poses: closest {sep["closest_m"]:.3f} m '
            f'({"-".join(sep["closest_pair"])} {sep["closest_scaled"]:.2f} radii, '
            f'{sep["closest_fraction"]:.2f} x the {sep["threshold"]:g} threshold), '
            f'{sep["conflicts"]} conflicts' + (f' ({pairs})' if pairs else ''))


def read_separation(result_path: str):
    """Return the separation from poses of a result file (None: it has none); blocks on I/O."""
    with open(result_path, encoding='utf-8') as f:
        return json.load(f).get('metrics', {}).get(RESULT_KEY)

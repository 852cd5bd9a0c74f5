"""
Proven lower bounds of a mission's total distance, makespan and inspection times.

Units: metres (m), seconds (s), joules (J). Every bound holds for any plan the
simulator can fly on the network (each cell inspected once, the battery rule of
:meth:`~.energy.EnergyModel.plan_move`) in a mission without UAV losses; the
proofs are in docs/bounds.md. They depend on the network, the depot, the fleet
size and the energy model only, so :func:`network_bounds` caches them.

- :func:`held_karp_bound`: every depot swap leg i -> depot -> j shortcut to i -> j
  turns a plan into at most U paths from the depot covering each cell once, a
  spanning tree with cell degrees <= 2 and depot degree <= U; a minimum spanning
  tree with Lagrangian degree penalties (Held-Karp) bounds that from below.
- :func:`battery_trip_bound`: a battery trip reaching beyond radius r holds a
  limited number of cells beyond r, so enough trips cross each circle of radius r;
  the radial crossings integrate to a distance.
- :func:`inspection_time_bound`: the fleet's k-th inspection and each cell's
  inspection cannot come earlier than the geometry allows.
"""

from collections import OrderedDict
import hashlib
import math
from typing import Dict

import numpy as np

from .mst import dense_prim, sparse_mst

_CACHE: 'OrderedDict[tuple, Dict[str, float]]' = OrderedDict()
_CACHE_SIZE = 32


def held_karp_bound(xy: np.ndarray, depot_xy, n_uavs: int, iterations: int = 120,
                    neighbours: int = 10) -> float:
    """
    Lagrangian (Held-Karp) lower bound (m) of the total flown distance of U UAVs.

    Nodes are the depot and the N cells; degree limits are 2 per cell and
    ``min(U, N)`` at the depot. For penalties pi >= 0, the MST of the weights
    ``d(i, j) + pi_i + pi_j`` minus ``sum(b_i * pi_i)`` is a lower bound. The
    penalties follow subgradient steps on a sparse candidate graph (each cell's
    ``neighbours`` nearest cells plus every depot edge); the returned value is
    the exact MST of the complete graph (dense Prim) at the best penalties, so it
    is a valid bound whatever the candidate graph missed.

    :param xy: float array (N, 2), cell centres (m).
    :param depot_xy: (x, y) of the depot (m).
    :param n_uavs: fleet size U >= 1.
    """
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    n = xy.shape[0]
    if n == 0:
        return 0.0
    pts = np.vstack([np.asarray(depot_xy, dtype=float).reshape(1, 2), xy])
    limit = np.full(n + 1, 2.0)
    limit[0] = float(min(max(1, int(n_uavs)), n))
    edges_i, edges_j, weights = _candidate_edges(pts, neighbours)
    pi = np.zeros(n + 1)
    best_value, best_pi = -math.inf, pi.copy()
    value, degree = sparse_mst(n + 1, edges_i, edges_j, weights, pi)
    value -= float(limit @ pi)
    scale = max(1e-9, float(np.median(weights)))
    step = 0.5 * scale
    for _ in range(iterations):
        if value > best_value:
            best_value, best_pi = value, pi.copy()
        grad = degree - limit
        grad[(pi <= 0.0) & (grad < 0.0)] = 0.0
        if not grad.any():
            break           # a degree-feasible tree: the bound is optimal for the tree
        pi = np.maximum(0.0, pi + step * grad)
        step *= 0.96
        value, degree = sparse_mst(n + 1, edges_i, edges_j, weights, pi)
        value -= float(limit @ pi)
    if value > best_value:
        best_pi = pi
    return max(0.0, dense_prim(pts, best_pi) - float(limit @ best_pi))


def _candidate_edges(pts, neighbours):
    from scipy.spatial import cKDTree
    n = pts.shape[0]
    k = min(n - 1, neighbours + 1)
    _, idx = cKDTree(pts[1:]).query(pts[1:], k=k)
    cols = np.asarray(idx).reshape(n - 1, k).ravel() + 1
    rows = np.repeat(np.arange(1, n), k)
    keep = rows != cols
    a = np.concatenate([np.minimum(rows, cols)[keep], np.zeros(n - 1, dtype=np.int64)])
    b = np.concatenate([np.maximum(rows, cols)[keep], np.arange(1, n)])
    code = np.unique(a * n + b)
    a, b = code // n, code % n
    return a, b, np.hypot(*(pts[a] - pts[b]).T)


def battery_trip_bound(back: np.ndarray, cell_size: float, n_uavs: int, trip_length: float,
                       dwell_length: float = 0.0) -> float:
    """
    Radial lower bound (m) of the total distance from the battery's reach.

    A battery trip (depot to depot, the simulator's rule keeps every trip, the
    last one included, closable) is at most ``trip_length`` m long counting
    ``dwell_length`` m per inspected cell. One holding m cells beyond radius r is
    longer than 2r + (m - 1) * cell_size, so m <= M(r) and at least
    T(r) = ceil(n(r) / M(r)) trips reach beyond r, n(r) the cells beyond r. Each
    crosses the circle of radius r twice, except the last trip of each UAV (its
    return is not flown in the metric), hence total >= integral of
    2 T(r) - min(U, T(r)) dr.

    :param back: float array (N,), depot-to-cell distances (m).
    :param cell_size: smallest distance between two cells (m).
    :param trip_length: (capacity - reserve) * speed / rate (m).
    :param dwell_length: dwell time * speed (m).
    """
    d = np.sort(np.asarray(back, dtype=float))
    if d.size == 0:
        return 0.0
    step = cell_size + dwell_length
    top = float(d[-1])
    k_max = int(math.floor((trip_length + cell_size) / step)) + 1
    jumps = (trip_length + cell_size - step * np.arange(1, k_max + 1)) / 2.0
    marks = np.unique(np.concatenate([[0.0, top], d, jumps[(jumps > 0) & (jumps < top)]]))
    lo, hi = marks[:-1], marks[1:]
    mid = 0.5 * (lo + hi)
    beyond = d.size - np.searchsorted(d, mid, side='right')
    per_trip = np.floor((trip_length - 2.0 * mid + cell_size) / step)
    if np.any(per_trip[beyond > 0] < 1):
        raise ValueError('a cell lies beyond what one battery trip can reach')
    trips = np.ceil(beyond / np.maximum(per_trip, 1.0))
    crossings = 2.0 * trips - np.minimum(trips, float(n_uavs))
    return float(((hi - lo) * crossings).sum())


def inspection_time_bound(back: np.ndarray, cell_size: float, n_uavs: int, speed: float,
                          dwell: float = 0.0) -> float:
    """
    Lower bound (s) of the mean over all cells of their inspection time.

    The fleet's k-th inspection (k = 1..N, in time order) comes no earlier than
    ``(d_min + cell_size * (ceil(k / U) - 1)) / v + ceil(k / U) * dwell`` (some UAV
    made ceil(k / U) of the first k), and the k-th earliest inspection no earlier
    than the k-th smallest ``d_i / v + dwell``; the mean of the larger of the two,
    paired in sorted order, bounds the mean. For a planner blind to the defects
    it bounds the expected mean detection time of defects placed uniformly.
    """
    d = np.sort(np.asarray(back, dtype=float))
    if d.size == 0:
        return 0.0
    rank = np.ceil(np.arange(1, d.size + 1) / max(1, int(n_uavs)))
    fleet = (d[0] + cell_size * (rank - 1.0)) / speed + rank * dwell
    own = d / speed + dwell
    return float(np.maximum(fleet, own).mean())


def network_bounds(xy: np.ndarray, depot_xy, cell_size: float, n_uavs: int,
                   energy_model, pad_offset: float = 0.0) -> Dict[str, float]:
    """
    All lower bounds of a mission (cached per network, depot, fleet and energy model).

    :param pad_offset: m from the depot to the farthest pad (each UAV starts, swaps and
        lands at its own pad): every depot-to-cell distance is taken ``pad_offset``
        shorter and the Held-Karp bound ``min(U, N) * pad_offset`` lower, so the bounds
        hold from any pad (docs/bounds.md "Pads").

    :returns: dict with ``total_distance_held_karp``, ``total_distance_trips`` (m),
        ``total_distance`` (m, their max), ``makespan`` (s) and
        ``mean_inspection_time`` (s).

    """
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    depot_xy = np.asarray(depot_xy, dtype=float).reshape(2)
    em = energy_model
    rho = max(0.0, float(pad_offset))
    key = (hashlib.sha1(xy.tobytes()).hexdigest(), tuple(depot_xy), float(cell_size),
           int(n_uavs), em.speed, em.rate, em.capacity, em.reserve, em.dwell, rho)
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return dict(_CACHE[key])
    back = np.maximum(0.0, np.hypot(xy[:, 0] - depot_xy[0], xy[:, 1] - depot_xy[1]) - rho)
    n, u = xy.shape[0], max(1, int(n_uavs))
    hk = max(0.0, held_karp_bound(xy, depot_xy, u) - min(u, n) * rho)
    trips = battery_trip_bound(back, cell_size, u, (em.capacity - em.reserve) * em.speed
                               / em.rate, em.dwell * em.speed)
    total = max(hk, trips, max(0, n - u) * cell_size)
    far = float(back.max()) if n else 0.0
    out = {
        'total_distance_held_karp': hk,
        'total_distance_trips': trips,
        'total_distance': total,
        'makespan': max(total / u / em.speed + em.dwell * n / u,
                        far / em.speed + (em.dwell if n else 0.0)),
        'mean_inspection_time': inspection_time_bound(back, cell_size, u, em.speed, em.dwell),
    }
    _CACHE[key] = out
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return dict(out)

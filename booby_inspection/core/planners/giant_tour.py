"""
A short closed tour through the depot and every network cell (ROS-free).

The tour comes from LKH-3, Helsgaun's Lin-Kernighan heuristic, through the
``elkai`` package (a self-contained build of LKH-3 in a Python extension: no
binary to install, no files written). Among the PyPI options it was chosen
because it reaches within a few per cent of the Held-Karp bound on the
11,377-cell default map in about 3 s, where OR-Tools' routing search needs
minutes at that size and matrix-based solvers (fast-tsp, python-tsp) need an
N x N matrix (about 1 GB here). LKH is given a quadrant candidate set (the
alpha-nearness ascent is too slow for this budget), a greedy first tour,
3-opt basic moves and a few trials; the same seed gives the same tour (every
``uav`` node plans alone and must find the plan the others find).

Coordinates are passed in centimetres, rounded (LKH's EUC_2D metric); tours
are scored in metres by the callers, so the rounding only steers the search.
"""

from typing import List, Sequence, Tuple, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .plan_tools import nearest_neighbour_order
from ..arrays import FloatArray, IntArray

if TYPE_CHECKING:       # annotations only
    from ..pipe_map import PipeMap

_SCALE = 100.0          # LKH works on integer distances: metres -> centimetres
_SMALL = 8              # fewer nodes: the nearest-neighbour order is used


def lkh_tour(pts: ArrayLike, trials: int = 3, seed: int = 1,
             candidates: int = 5) -> IntArray:
    """
    Return a closed tour (int array, a permutation of 0..n-1 starting at node 0) through ``pts``.

    :param pts: float array (n, 2), metric points (m); node 0 is the depot.
    :param trials: LKH trials (about 0.4 s each on 10,000 nodes, after a set-up of
        about 1 s); a trial count, not a time limit, so the tour is reproducible.
    :param seed: LKH's random seed.
    :param candidates: candidate edges per node (quadrant neighbours).
    """
    from elkai import _elkai
    xy = np.asarray(pts, dtype=float).reshape(-1, 2)
    n = xy.shape[0]
    params = (f'RUNS = 1\nMAX_TRIALS = {max(1, int(trials))}\nCANDIDATE_SET_TYPE = QUADRANT\n'
              f'MAX_CANDIDATES = {int(candidates)}\nSUBGRADIENT = NO\n'
              'INITIAL_TOUR_ALGORITHM = GREEDY\nMOVE_TYPE = 3\n'
              f'SEED = {int(seed) % 2147483647 or 1}\n'
              'TRACE_LEVEL = 0\nPROBLEM_FILE = :stdin:\n')
    scaled = np.rint((xy - xy.min(axis=0)) * _SCALE).astype(np.int64)
    lines = '\n'.join(f'{i + 1} {x} {y}' for i, (x, y) in enumerate(scaled.tolist()))
    problem = (f'TYPE : TSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EUC_2D\n'
               f'NODE_COORD_SECTION\n{lines}\nEOF\n')
    order = np.asarray(_elkai.solve_problem(params, problem), dtype=np.int64) - 1
    start = int(np.flatnonzero(order == 0)[0])
    return np.roll(order, -start)


def giant_order(pipe_map: 'PipeMap', depot: Sequence[int], depot_xy: ArrayLike,
                trials: int = 3, seed: int = 1) -> IntArray:
    """
    Return every network cell (int array N) in the order of a short tour from the depot.

    The closed tour depot -> cells -> depot is LKH's (nearest-neighbour order for
    fewer than 8 cells); of its two directions, the one whose first cell is the
    nearer to the depot is returned.
    """
    n = pipe_map.n_cells
    if n + 1 < _SMALL:
        return nearest_neighbour_order(pipe_map, depot)
    pts = np.vstack([np.asarray(depot_xy, dtype=float).reshape(1, 2), pipe_map.xy])
    tour = lkh_tour(pts, trials=trials, seed=seed)[1:] - 1
    back = np.hypot(*(pipe_map.xy[tour[[0, -1]]] - np.asarray(depot_xy)).T)
    return tour if back[0] <= back[1] else tour[::-1].copy()


def resolve_trips(order: ArrayLike, xy: FloatArray, depot_xy: ArrayLike,
                  trips: List[Tuple[int, int, bool]], trials: int = 3,
                  seed: int = 1) -> IntArray:
    """
    Return ``order`` with each trip's cells re-ordered by its own LKH tour through the depot.

    :param order: int array, the tour's cells in order.
    :param xy: float array (N, 2), the cell centres (m); ``depot_xy`` the depot's (m).
    :param trips: ``(start, stop, open)`` tour positions; a closed trip (depot -> cells
        -> depot) takes LKH's order when it is shorter; an open trip (its flight home
        not counted) takes it in the direction that ends farther from the depot, when
        that shortens its depot -> cells path. Trips of fewer than 3 cells stay.
    :returns: a new int array with the same cells (each trip keeps its positions).
    """
    tour = np.asarray(order, dtype=np.int64).copy()
    depot = np.asarray(depot_xy, dtype=float).reshape(1, 2)

    def cost(cells: IntArray, is_open: bool) -> float:
        p = np.vstack([depot, xy[cells]] if is_open else [depot, xy[cells], depot])
        return float(np.hypot(*np.diff(p, axis=0).T).sum())

    for k, (i, j, is_open) in enumerate(trips):
        cells = tour[i:j]
        if cells.size < 3:
            continue
        pts = np.vstack([depot, xy[cells]])          # node 0: the depot
        new = cells[lkh_tour(pts, trials=trials, seed=seed + k)[1:] - 1]
        if is_open:
            new = min((new, new[::-1]), key=lambda c: cost(c, True))
        if cost(new, is_open) < cost(cells, is_open) - 1e-9:
            tour[i:j] = new
    return tour

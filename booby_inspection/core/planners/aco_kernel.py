"""
The compiled inner loop of the ACO's giant-tour construction (numba; blocks, CPU-bound).

:func:`construct_giant_tours` lets every ant of one Ant System iteration build a
giant tour over all N cells, step by step, exactly as the former numpy lockstep
loop did (same random draws, same candidate choice, same fallbacks, same
floating-point order), so a seed gives the same plan; it only removes the
per-step Python overhead (about 10 numpy calls per cell per iteration).

Choice of one ant at node i (row i of the candidate table, k slots sorted by
distance): w_j = weight[i, j] if candidate j is unvisited else 0; with the
cumulative sums c_j and one uniform draw u, the slot is the number of c_j <= u c_k
(capped at k - 1). If that slot is visited or the total weight is 0, the nearest
unvisited candidate; if all k are visited, the first unvisited of the 64-nearest
fallback list; if those too, the exact nearest unvisited cell (squared
Euclidean distance, first minimum).

The function is compiled on first call (about 1-2 s; cached on disk in
``__pycache__`` when the folder is writable).
"""

from typing import Any, Callable, Tuple

import numpy as np

from ..arrays import FloatArray, IntArray


def _no_jit(*args: Any, **kwargs: Any) -> Any:
    """Return the function itself (numba missing: the pure-Python loop, very slow)."""
    if args and callable(args[0]):
        return args[0]
    return lambda f: f


njit: Callable[..., Any]
try:
    from numba import njit
except ImportError:  # pragma: no cover - numba is an install requirement
    njit = _no_jit


@njit(cache=True, nogil=True)
def construct_giant_tours(weights: FloatArray, cand: IntArray, fallback: IntArray,
                          xy: FloatArray, xy_ext: FloatArray, draws: FloatArray
                          ) -> Tuple[IntArray, IntArray, IntArray, int]:  # pragma: no cover
    """
    Build one giant tour per ant (compiled; see the module docstring).

    :param weights: float (N + 1, k): tau^alpha * eta^beta of each candidate edge.
    :param cand: int64 (N + 1, k): candidate cells of each node; row N is the depot;
        the value N marks a missing neighbour (always visited).
    :param fallback: int64 (N + 1, kf): the kf nearest cells of each node (same marking).
    :param xy: float (N, 2): cell centres (m).
    :param xy_ext: float (N + 1, 2): cell centres and the depot (m).
    :param draws: float (N, ants): the uniform draws, one per step and ant.
    :returns: ``(cells, prev, slots, n_brute)``: int64 arrays (N, ants) of the cell
        chosen at each step, the node it was chosen from, the candidate slot used
        (-1 for a fallback move), and the number of exact nearest searches.
    """
    n = draws.shape[0]
    n_ant = draws.shape[1]
    k = cand.shape[1]
    kf = fallback.shape[1]
    last = k - 1
    visited = np.zeros((n_ant, n + 1), dtype=np.bool_)
    for a in range(n_ant):
        visited[a, n] = True
    cur = np.full(n_ant, n, dtype=np.int64)
    log_cell = np.empty((n, n_ant), dtype=np.int64)
    log_prev = np.empty((n, n_ant), dtype=np.int64)
    log_slot = np.empty((n, n_ant), dtype=np.int64)
    cw = np.empty(k)
    n_brute = 0
    for step in range(n):
        for a in range(n_ant):
            node = cur[a]
            acc = 0.0
            first_free = -1
            for j in range(k):
                if visited[a, cand[node, j]]:
                    acc += weights[node, j] * 0.0
                else:
                    acc += weights[node, j] * 1.0
                    if first_free < 0:
                        first_free = j
                cw[j] = acc
            tot = cw[last]
            r = draws[step, a] * tot
            slot = 0
            for j in range(k):
                if cw[j] <= r:
                    slot += 1
            if slot > last:
                slot = last
            target = cand[node, slot]
            if visited[a, target] or not tot > 0:
                if first_free >= 0:
                    slot = first_free
                    target = cand[node, slot]
                else:
                    slot = -1
                    target = -1
                    for j in range(kf):
                        c = fallback[node, j]
                        if not visited[a, c]:
                            target = c
                            break
                    if target < 0:
                        px = xy_ext[node, 0]
                        py = xy_ext[node, 1]
                        best = np.inf
                        for c in range(n):
                            if not visited[a, c]:
                                d2 = (xy[c, 0] - px) ** 2 + (xy[c, 1] - py) ** 2
                                if d2 < best:
                                    best = d2
                                    target = c
                        n_brute += 1
            visited[a, target] = True
            log_cell[step, a] = target
            log_prev[step, a] = node
            log_slot[step, a] = slot
            cur[a] = target
    return log_cell, log_prev, log_slot, n_brute

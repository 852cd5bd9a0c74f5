"""
Minimum spanning trees with node penalties, for the Held-Karp bound (ROS-free).

Edge (i, j) weighs ``d(i, j) + pi_i + pi_j`` (m). :func:`sparse_mst` works on a
candidate edge list (scipy's Kruskal/Prim on a sparse graph, milliseconds);
:func:`dense_prim` is the exact MST of the complete Euclidean graph, O(N^2) time
in numpy vector steps and O(N) memory.
"""

from typing import Tuple

import numpy as np

# scipy drops zero-weight entries of a sparse graph: every weight is shifted by this
# (the same for each of the n - 1 tree edges, so the tree does not change).
_SHIFT = 1.0


def sparse_mst(n: int, rows: np.ndarray, cols: np.ndarray, weights: np.ndarray,
               pi: np.ndarray) -> Tuple[float, np.ndarray]:
    """
    MST of the penalised candidate graph: ``(value m, degree of every node)``.

    :param n: node count; ``rows``/``cols``/``weights`` list each undirected edge once.
    :param pi: float array (n,), penalties (m), >= 0.
    :raises ValueError: when the candidate graph is not connected.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import minimum_spanning_tree
    w = weights + pi[rows] + pi[cols] + _SHIFT
    graph = coo_matrix((w, (rows, cols)), shape=(n, n)).tocsr()
    tree = minimum_spanning_tree(graph).tocoo()
    if tree.nnz != n - 1:
        raise ValueError(f'candidate graph is not connected ({tree.nnz} of {n - 1} edges)')
    degree = np.bincount(tree.row, minlength=n) + np.bincount(tree.col, minlength=n)
    return float(tree.data.sum()) - _SHIFT * (n - 1), degree.astype(float)


def dense_prim(pts: np.ndarray, pi: np.ndarray) -> float:
    """
    Exact MST value (m) of the complete graph on ``pts`` with weights d + pi_i + pi_j.

    :param pts: float array (n, 2), node positions (m).
    :param pi: float array (n,), penalties (m).
    """
    pts = np.asarray(pts, dtype=float)
    n = pts.shape[0]
    if n <= 1:
        return 0.0
    x, y = pts[:, 0].copy(), pts[:, 1].copy()
    pen = np.asarray(pi, dtype=float).copy()
    key = np.hypot(x - x[0], y - y[0]) + pen + pen[0]
    # Remove node 0 from the arrays; swap-remove keeps the work O(remaining).
    x, y, pen, key = x[1:], y[1:], pen[1:], key[1:]
    total = 0.0
    while key.size:
        k = int(np.argmin(key))
        total += float(key[k])
        xk, yk, pk = x[k], y[k], pen[k]
        last = key.size - 1
        x[k], y[k], pen[k], key[k] = x[last], y[last], pen[last], key[last]
        x, y, pen, key = x[:last], y[:last], pen[:last], key[:last]
        np.minimum(key, np.hypot(x - xk, y - yk) + pen + pk, out=key)
    return total

"""
Zones: k-means clustering of the network cells' coordinates (paper section 4.3.1).

Clustering uses the map only: defects are unknown a priori (paper section 3.1;
its remark in 5.2.1 that zones follow the defects contradicts that). ``k = 0``
("auto") scores k = 2..k_max with three internal indices and picks the best.
"""

from dataclasses import dataclass
from typing import Dict, Iterable, List, Mapping, Optional, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .arrays import FloatArray, Int32Array, IntArray
from .errors import ConfigError

if TYPE_CHECKING:       # annotations only
    from .pipe_map import PipeMap

#: per k, its three indices: {k: {'silhouette', 'calinski_harabasz', 'davies_bouldin'}}
Scores = Dict[int, Dict[str, float]]


@dataclass
class Zoning:
    """
    A partition of the N network cells into k zones.

    :ivar labels: int array (N,), zone of each cell (0..k-1).
    :ivar sizes: int array (k,), cells per zone.
    :ivar centroids: float array (k, 2), metric centre of each zone (m).
    :ivar members: list of k int arrays, the cells of each zone (ascending).
    :ivar scores: for k = auto, {k: {'silhouette', 'calinski_harabasz', 'davies_bouldin'}}.

    """

    labels: Int32Array
    sizes: IntArray
    centroids: FloatArray
    members: List[IntArray]
    scores: Optional[Scores] = None

    @property
    def k(self) -> int:
        """Return the number of zones."""
        return int(self.sizes.size)


def kmeans_labels(xy: FloatArray, k: int, seed: int, n_init: int = 4) -> Int32Array:
    """K-means labels (N,) of points ``xy`` (m) into ``k`` clusters; deterministic for a seed."""
    k = min(int(k), len(xy))
    if k <= 1:
        return np.zeros(len(xy), dtype=np.int32)
    from sklearn.cluster import KMeans  # lazy: ~0.7 s and ~60 MB that replicas never need
    from threadpoolctl import threadpool_limits
    model = KMeans(n_clusters=k, n_init=n_init, random_state=int(seed) % (2 ** 31))
    # One thread: on 2-D points of this size, thread start-up costs more than it
    # saves (measured 30 ms single-threaded against 50-300 ms with two threads).
    with threadpool_limits(1):
        labels: Int32Array = model.fit_predict(xy).astype(np.int32)
        return labels


def score_k(xy: FloatArray, k_values: Iterable[int], seed: int, n_init: int = 4,
            sample: int = 3000) -> Scores:
    """
    Score each k with three internal indices.

    The indices per k: silhouette (on a seeded sample; higher is better),
    Calinski-Harabasz (higher is better) and Davies-Bouldin (lower is better).
    """
    from sklearn.metrics import (calinski_harabasz_score, davies_bouldin_score,
                                 silhouette_score)
    scores: Scores = {}
    for k in k_values:
        if k < 2 or k >= len(xy):
            continue
        labels = kmeans_labels(xy, k, seed, n_init)
        scores[int(k)] = {
            'silhouette': float(silhouette_score(
                xy, labels, sample_size=min(sample, len(xy)), random_state=int(seed) % 2 ** 31)),
            'calinski_harabasz': float(calinski_harabasz_score(xy, labels)),
            'davies_bouldin': float(davies_bouldin_score(xy, labels)),
        }
    return scores


def best_k(scores: Mapping[int, Mapping[str, float]]) -> int:
    """Return the k with the lowest rank sum over the three indices (ties: higher silhouette)."""
    if not scores:
        raise ConfigError('no k could be scored (the map has too few cells)')
    ks = sorted(scores)

    def ranks(key: str, reverse: bool) -> Dict[int, int]:
        order = sorted(ks, key=lambda k: scores[k][key], reverse=reverse)
        return {k: i for i, k in enumerate(order)}

    sil = ranks('silhouette', True)
    ch = ranks('calinski_harabasz', True)
    db = ranks('davies_bouldin', False)
    return min(ks, key=lambda k: (sil[k] + ch[k] + db[k], -scores[k]['silhouette'], k))


def make_zones(pipe_map: 'PipeMap', k: int = 7, seed: int = 0, n_init: int = 4,
               k_max: int = 12) -> Zoning:
    """Cluster ``pipe_map``'s network cells into zones; ``k = 0`` chooses k automatically."""
    xy = pipe_map.xy
    scores = None
    if k == 0:
        scores = score_k(xy, range(2, k_max + 1), seed, n_init)
        k = best_k(scores)
    labels = kmeans_labels(xy, k, seed, n_init)
    # Relabel so that zone ids are dense and ordered by first cell (stable across runs).
    _, first = np.unique(labels, return_index=True)
    order = np.argsort(first)
    remap = np.empty(labels.max() + 1, dtype=np.int32)
    remap[np.unique(labels)[order]] = np.arange(order.size, dtype=np.int32)
    zoning = zoning_from_labels(pipe_map, remap[labels])
    zoning.scores = scores
    return zoning


def zoning_from_labels(pipe_map: 'PipeMap', labels: ArrayLike) -> Zoning:
    """
    Build the Zoning of ``pipe_map`` whose zone ids are ``labels`` (N,), ids 0..k-1.

    The one place a Zoning is built (by :func:`make_zones`, and by every replica
    from central control's published labels).

    :raises ValueError: for a wrong shape, a negative id or an empty zone.

    """
    given = np.asarray(labels)
    if given.shape != (pipe_map.n_cells,):
        raise ValueError(f'{given.size} zone labels for {pipe_map.n_cells} cells')
    if given.size and (given.min() < 0 or given.max() >= pipe_map.n_cells):
        raise ValueError('zone labels must be ids in 0..k-1 with k at most the cell count')
    ids: Int32Array = given.astype(np.int32)
    xy = pipe_map.xy
    kk = int(ids.max()) + 1
    sizes = np.bincount(ids, minlength=kk)
    if (sizes == 0).any():
        raise ValueError(f'zone {int(np.flatnonzero(sizes == 0)[0])} has no cells')
    centroids = np.stack([xy[ids == z].mean(axis=0) for z in range(kk)])
    members = [np.flatnonzero(ids == z) for z in range(kk)]
    return Zoning(labels=ids, sizes=sizes, centroids=centroids, members=members)

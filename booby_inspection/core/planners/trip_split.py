"""
Cut a giant tour into U pieces of battery trips, swaps where they cost least (ROS-free).

Units: metres (m). A UAV flying a piece may swap its battery before any cell it
chooses (a planned swap, :meth:`~..energy.EnergyModel.plan_move` with
``swap=True``), not only when the battery runs out. A piece ``order[a:b]`` is then
flown as consecutive trips, each depot -> cells -> depot within one battery
except the last, which ends at the piece's last cell (its flight home is not part
of the tour). Its *time* in metres is the flown distance plus ``dwell_m`` per
cell (the dwell as metres of flight).

:func:`split_trip_pieces` finds U contiguous pieces minimising the longest time:
a bisection on the bound M, and for each M a greedy cut that extends every piece
as far as its best trip split keeps it within M (the piece time grows with
the piece, so the greedy cut is the best contiguous one for M). The best split
of a growing piece is Prins' shortest path over the cut points: each cell ``j``
ends a trip from some ``i``. By the triangle inequality a trip ``i..j`` that fits
a battery still fits when it starts later or ends sooner, so the starts that fit
form a window sliding along the tour, and the best start is a sliding-window
minimum (a monotone deque): each attempt is one scalar pass over the tour.
"""

from collections import deque
from dataclasses import dataclass, field
from typing import Deque, Dict, List, Optional, Set, Tuple, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..arrays import FloatArray, IntArray

if TYPE_CHECKING:       # annotations only
    from ..energy import EnergyModel

Trip = Tuple[int, int]      #: (start, stop) tour positions of one battery trip

_MARGIN = 1e-6      # m kept below the battery's reach: the simulator sums legs one by one


@dataclass
class TourCosts:
    """
    The arrays a split reads, for one giant tour.

    :ivar back: m from each tour position's cell to the depot.
    :ivar prefix: m along the tour from position 0 to each position.
    :ivar limit: m one battery flies (reserve and margin taken off).
    :ivar dwell_m: m counted per cell.
    :ivar lists: back, prefix and the trip base ``back[i] - prefix[i] - dwell_m * i``
        as lists (set from the arrays).

    """

    back: FloatArray
    prefix: FloatArray
    limit: float
    dwell_m: float
    lists: Tuple[List[float], List[float], List[float]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        """Keep plain-list copies (back, prefix, trip base) for the scalar split loop."""
        n = self.back.size
        base = self.back - self.prefix[:n] - self.dwell_m * np.arange(n)
        self.lists = (self.back.tolist(), self.prefix.tolist(), base.tolist())

    @classmethod
    def of(cls, order: ArrayLike, xy: FloatArray, depot_xy: ArrayLike,
           energy_model: 'EnergyModel') -> 'TourCosts':
        """Return the costs of tour ``order`` (int array) on cell centres ``xy`` (m)."""
        em = energy_model
        p = xy[np.asarray(order, dtype=np.int64)]
        back = np.hypot(*(p - np.asarray(depot_xy, dtype=float).reshape(2)).T)
        prefix = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
        limit = (em.capacity - em.reserve) * em.speed / em.rate - _MARGIN
        return cls(back, prefix, float(limit), float(em.dwell * em.speed))


def _extend(c: TourCosts, a: int, bound: float, keep: bool) -> Tuple[int, Optional[List[Trip]]]:
    """
    Grow a piece from position ``a`` while its best trip split takes <= ``bound`` m.

    :returns: ``(b, trips)``: the piece is ``[a, b)``; ``trips`` its ``(start, stop)``
        position pairs (only with ``keep``, else None).
    """
    n, limit, dw = c.back.size, c.limit, c.dwell_m
    back, prefix, base = c.lists
    key = {a: base[a]}          # key[i]: best (closed trips covering [a, i)) + base[i]
    window: Deque[int] = deque([a])     # candidate trip starts, keys increasing
    cut: Dict[int, int] = {}
    lo, b = a, a
    for j in range(a, n):
        tail = prefix[j] + dw * (j + 1)
        while base[lo] + tail + back[j] > limit:     # the trip lo..j does not fit
            lo += 1
        while window[0] < lo:
            window.popleft()
        i = window[0]
        if key[i] + tail > bound:                    # the piece [a, j] takes too long
            break
        b = j + 1
        if keep:
            cut[b] = i
        if b < n:
            k = key[i] + tail + back[j] + base[b]
            while window and key[window[-1]] >= k:
                window.pop()
            window.append(b)
            key[b] = k
    if not keep or b == a:
        return b, None
    trips, j = [(cut[b], b)], cut[b]
    while j > a:
        trips.append((cut[j], j))
        j = cut[j]
    return b, trips[::-1]


def _attempt(c: TourCosts, n_parts: int, bound: float,
             keep: bool) -> Optional[List[Optional[List[Trip]]]]:
    """
    Return the greedy pieces' trips within ``bound`` m, or None when they miss cells.

    Without ``keep`` a piece that holds cells is None (only whether they cover the tour counts).
    """
    n, a = c.back.size, 0
    pieces: List[Optional[List[Trip]]] = []
    for _ in range(n_parts):
        if a >= n:
            pieces.append([])
            continue
        b, trips = _extend(c, a, bound, keep)
        if b == a:
            return None
        pieces.append(trips)
        a = b
    return pieces if a >= n else None


def piece_time(c: TourCosts, trips: List[Trip]) -> float:
    """Return a piece's time (m): closed trips, the last one open, plus the dwell."""
    total = 0.0
    for k, (i, j) in enumerate(trips):
        total += c.back[i] + c.prefix[j - 1] - c.prefix[i] + c.dwell_m * (j - i)
        if k < len(trips) - 1:
            total += c.back[j - 1]
    return float(total)


def split_trip_pieces(c: TourCosts, n_parts: int, tolerance: float = 1e-3,
                      start: Optional[float] = None) -> List[List[Trip]]:
    """
    Return ``n_parts`` pieces (lists of trips, ``(start, stop)`` tour positions).

    The pieces cover the tour in order; the longest piece time is within
    ``tolerance`` (relative) of the least a greedy cut reaches. ``start``: a guess
    of that bound (m), e.g. the longest piece of another split; it only saves
    attempts (a bracket of 5 % around it instead of a factor 2). Blocks for about
    0.02 s per attempt on 10,000 cells.

    :raises ValueError: when a cell lies beyond a battery's reach.
    """
    n = c.back.size
    if n == 0:
        return [[] for _ in range(n_parts)]
    if np.any(2.0 * c.back + c.dwell_m > c.limit):
        raise ValueError(f'a cell needs more than the {c.limit:.1f} m a battery flies')
    step = 1.05 if start else 2.0           # the bracket around the first guess
    hi = float(start) if start else float(c.prefix[-1] + 2.0 * c.back.max()) / n_parts
    if _attempt(c, n_parts, hi, False) is None:
        lo, hi = hi, hi * step
        while _attempt(c, n_parts, hi, False) is None:
            lo, hi = hi, hi * step
    else:
        lo = hi / step
        while _attempt(c, n_parts, lo, False) is not None:
            hi, lo = lo, lo / step
    while hi - lo > tolerance * hi:
        mid = 0.5 * (lo + hi)
        if _attempt(c, n_parts, mid, False) is None:
            lo = mid
        else:
            hi = mid
    return _kept(_attempt(c, n_parts, hi, True))


def _kept(pieces: Optional[List[Optional[List[Trip]]]]) -> List[List[Trip]]:
    """Return the pieces of an attempt with ``keep`` that covers the tour."""
    if pieces is None or any(p is None for p in pieces):
        raise ValueError('the split at the bound found no longer covers the tour')
    return [p for p in pieces if p is not None]


def piece_plan(order: ArrayLike, c: TourCosts,
               trips: List[Trip]) -> Tuple[IntArray, Set[int]]:
    """
    Return one UAV's cell sequence for a piece and the positions of its planned swaps.

    The closed trips fly first, by Smith's rule (least time per cell first: it
    brings the cells' mean inspection time down), each in the direction whose
    cells are reached sooner; the open trip stays last, flown towards its far end.
    Every trip but the first starts with a planned swap, so the flown distance is
    the piece's time whatever the order (before the dwell).
    """
    cells_of = np.asarray(order, dtype=np.int64)
    if not trips:
        return cells_of[:0], set()
    back, prefix, dw = c.back, c.prefix, c.dwell_m
    parts: List[Tuple[float, int, IntArray]] = []
    for i, j in trips[:-1]:
        along = prefix[i:j] - prefix[i] + dw * np.arange(1, j - i + 1)
        ahead = float((back[i] + along).sum())
        behind = float((back[j - 1] + along[-1] - along[::-1] + dw).sum())
        length = back[i] + along[-1] + back[j - 1]
        cells = cells_of[i:j] if ahead <= behind else cells_of[i:j][::-1]
        parts.append((length / (j - i), i, cells))
    parts.sort(key=lambda p: (p[0], p[1]))
    i, j = trips[-1]
    seqs = [cells for _, _, cells in parts] + [cells_of[i:j]]
    starts = np.cumsum([0] + [s.size for s in seqs[:-1]])
    return np.concatenate(seqs), {int(s) for s in starts[1:]}

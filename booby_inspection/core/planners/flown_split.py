"""
Cut a giant tour into U pieces balancing the *flown* length, battery swaps included.

Units: metres (m). The flown length of a UAV's sequence is the simulator's
(:func:`.plan_tools.flight_profile`: straight legs plus the detours of the
battery swaps its rule inserts). It is prefix-consistent (flying a prefix
swaps where the whole sequence would), so one profile of the rest of the tour
gives the flown length of every piece starting there; :func:`split_flown` finds
the least max piece length by bisection with a greedy cut per candidate.
"""

from typing import List, Optional, Sequence, Tuple, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .plan_tools import flight_profile, plan_lengths, split_balanced
from ..arrays import FloatArray, IntArray

if TYPE_CHECKING:       # annotations only
    from ..energy import EnergyModel

Cut = Tuple[int, bool]      #: (stop position, flown backwards) of one piece


def prefix_flown(seq_xy: ArrayLike, depot_xy: ArrayLike,
                 energy_model: 'EnergyModel') -> FloatArray:
    """Float array (n,): flown distance (m) from the depot up to each cell of ``seq_xy``."""
    p = np.asarray(seq_xy, dtype=float).reshape(-1, 2)
    if p.shape[0] == 0:
        return np.zeros(0)
    depot = np.asarray(depot_xy, dtype=float).reshape(2)
    _, swaps = flight_profile(p, depot, energy_model)
    back = np.hypot(*(p - depot).T)
    direct = np.empty(p.shape[0])
    direct[0] = back[0]
    direct[1:] = np.hypot(*np.diff(p, axis=0).T)
    if swaps.size:
        direct[swaps] = back[swaps - 1] + back[swaps]
    flown: FloatArray = np.cumsum(direct)
    return flown


def _flown(seq_xy: FloatArray, depot_xy: ArrayLike, energy_model: 'EnergyModel') -> float:
    return flight_profile(seq_xy, depot_xy, energy_model)[0] if len(seq_xy) else 0.0


def _longest_reversed(rest_xy: FloatArray, depot_xy: ArrayLike, energy_model: 'EnergyModel',
                      cap: float, k: int) -> int:
    """Most cells ``m >= k`` of ``rest_xy`` flown backwards within ``cap`` m (gallop, bisect)."""
    def fits(m: int) -> bool:
        return _flown(rest_xy[:m][::-1], depot_xy, energy_model) <= cap

    n = len(rest_xy)
    good, step = k, max(1, k // 16)
    while good + step <= n and fits(good + step):
        good += step
        step *= 2
    bad = min(n + 1, good + step)
    while bad - good > 1:
        mid = (good + bad) // 2
        if fits(mid):
            good = mid
        else:
            bad = mid
    return good


def _greedy(order: IntArray, xy: FloatArray, depot_xy: ArrayLike, energy_model: 'EnergyModel',
            n_parts: int, cap: float, reverse: bool) -> Optional[List[Cut]]:
    """Greedy pieces of flown length <= ``cap`` m: ``[(stop, reversed)]``, or None."""
    cuts: List[Cut] = []
    pos, n = 0, order.size
    for _ in range(n_parts):
        if pos >= n:
            cuts.append((n, False))
            continue
        rest = xy[order[pos:]]
        cum = prefix_flown(rest, depot_xy, energy_model)
        k = int(np.searchsorted(cum, cap, side='right'))
        flip = False
        if reverse and 0 < k < len(rest):
            m = _longest_reversed(rest, depot_xy, energy_model, cap, k)
            flip, k = m > k, m
        if k == 0:
            return None
        pos += k
        cuts.append((pos, flip))
    return cuts if pos >= n else None


def split_flown(order: ArrayLike, xy: FloatArray, depot_xy: ArrayLike,
                energy_model: 'EnergyModel', n_parts: int, tolerance: float = 1e-3,
                reverse: bool = False) -> List[IntArray]:
    """
    Cut ``order`` into ``n_parts`` contiguous pieces minimising the longest flown piece.

    :param order: int array (N,), the giant tour's cells in order.
    :param xy: float array, the network's cell centres (m).
    :param tolerance: relative precision of the bisection on the longest piece.
    :param reverse: a piece may also be flown backwards (from its far end), when that
        lets it take more cells within the bound.
    :returns: list of ``n_parts`` int arrays (pieces may be empty); never longer (flown) than
        :func:`~.plan_tools.split_balanced`'s cut of the same tour.
    """
    cells = np.asarray(order, dtype=np.int64)
    if cells.size == 0 or n_parts <= 1:
        return [cells] + [cells[:0] for _ in range(max(0, n_parts - 1))]
    hi = float(prefix_flown(xy[cells], depot_xy, energy_model)[-1])
    lo = 0.0
    best = _greedy(cells, xy, depot_xy, energy_model, n_parts, hi, reverse)
    if best is None:        # cannot be: at the tour's own flown length one piece holds it all
        raise ValueError('no split of the tour within its own flown length')
    while hi - lo > tolerance * hi:
        mid = 0.5 * (lo + hi)
        cuts = _greedy(cells, xy, depot_xy, energy_model, n_parts, mid, reverse)
        if cuts is None:
            lo = mid
        else:
            hi, best = mid, cuts
    pieces = np.split(cells, [stop for stop, _ in best[:-1]])
    flown = [p[::-1].copy() if flip else p for p, (_, flip) in zip(pieces, best)]
    # The bisection's greedy assumes a piece's flown length grows with its cells, which
    # battery swaps can break by a few metres: keep the length split where it flies shorter.
    by_length = split_balanced(cells, xy, depot_xy, n_parts)
    if (plan_lengths(by_length, xy, depot_xy, energy_model).max()
            < plan_lengths(flown, xy, depot_xy, energy_model).max()):
        return [np.asarray(p, dtype=np.int64) for p in by_length]
    return flown


def rebalance(plans: Sequence[ArrayLike], xy: FloatArray, depot_xy: ArrayLike,
              energy_model: 'EnergyModel') -> List[IntArray]:
    """
    Re-cut a plan made of consecutive pieces of one giant tour by flown length.

    The pieces are joined back into their giant tour and cut again by
    :func:`split_flown` (pieces may be flown from either end); the new plan is
    returned when its longest flown tour is shorter, else the old one.
    """
    old = [np.asarray(p, dtype=np.int64) for p in plans]
    if len(old) <= 1:
        return old
    order = np.concatenate(old)
    new = split_flown(order, xy, depot_xy, energy_model, len(old), reverse=True)

    def longest(pl: List[IntArray]) -> float:
        return max(flight_profile(xy[p], depot_xy, energy_model)[0] if p.size else 0.0
                   for p in pl)

    return new if longest(new) < longest(old) else old

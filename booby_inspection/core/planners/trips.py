"""
Battery trips from a giant tour, and their min-max assignment to the fleet (ROS-free).

Units: metres (m). A *trip* is a contiguous piece ``order[i..j]`` of the giant
tour flown depot -> cells -> depot; its closed length is
``back[i] + path(i..j) + back[j]`` plus ``dwell_m`` per cell (the dwell's energy
as metres of flight). :func:`split_trips` cuts the tour into trips no longer
than a limit with the fewest total metres (Prins' split, a shortest path over
the cut points). :func:`assign_trips` deals trips to U UAVs, longest first to the
least loaded (LPT), then moves and swaps trips off the busiest UAV while that
shortens the longest flown tour; every tour is scored by
:func:`.plan_tools.flight_profile`, i.e. exactly as the simulator flies it (its
battery rule decides where the swaps fall).
"""

from dataclasses import dataclass
from typing import List

import numpy as np

from .plan_tools import flight_profile


@dataclass
class Trip:
    """One battery trip: cells ``order[start:stop]``, closed length (m), end's depot distance."""

    start: int
    stop: int
    length: float
    end_back: float


def split_trips(order, xy, depot_xy, limit: float, dwell_m: float = 0.0) -> List[Trip]:
    """
    Cut ``order`` into trips of closed length <= ``limit`` m with the least total length.

    :param order: int array (N,), the giant tour's cells (depot excluded).
    :param xy: float array, the network's cell centres (m).
    :param limit: m, at most the distance one battery flies.
    :param dwell_m: m counted per inspected cell (dwell time * speed).
    :raises ValueError: when a single cell does not fit in a trip.
    """
    order = np.asarray(order, dtype=np.int64)
    n = order.size
    if n == 0:
        return []
    p = xy[order]
    back = np.hypot(*(p - np.asarray(depot_xy, dtype=float)).T)
    prefix = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    if np.any(2.0 * back + dwell_m > limit + 1e-9):
        raise ValueError(f'a cell needs more than the {limit:.1f} m trip limit')
    step = max(1e-9, float(np.diff(prefix).min()) if n > 1 else 1.0) + dwell_m
    window = int(limit // step) + 2
    best = np.full(n + 1, np.inf)     # best[j]: least total of trips covering order[:j]
    best[0] = 0.0
    cut = np.zeros(n + 1, dtype=np.int64)
    base = back - prefix              # cost(i..j) = base[i] + prefix[j] + back[j] + dwell
    for j in range(n):
        lo = max(0, j - window + 1)
        i = np.arange(lo, j + 1)
        cost = base[lo:j + 1] + prefix[j] + back[j] + dwell_m * (j + 1 - i)
        total = np.where(cost <= limit + 1e-9, best[lo:j + 1] + cost, np.inf)
        k = int(np.argmin(total))
        best[j + 1], cut[j + 1] = total[k], lo + k
    trips = []
    j = n
    while j > 0:
        i = int(cut[j])
        length = back[i] + prefix[j - 1] - prefix[i] + back[j - 1] + dwell_m * (j - i)
        trips.append(Trip(i, j, float(length), float(back[j - 1])))
        j = i
    return trips[::-1]


def tour_of(trips: List[Trip], order) -> np.ndarray:
    """Concatenate the cells of ``trips`` (in that order) into one UAV's sequence."""
    if not trips:
        return np.zeros(0, dtype=np.int64)
    return np.concatenate([order[t.start:t.stop] for t in trips])


def polish_piece(piece, xy, depot_xy, energy_model, dwell_m: float = 0.0) -> np.ndarray:
    """
    Re-fly one UAV's piece of the giant tour with its battery swaps where they cost least.

    The piece is cut into trips by :func:`split_trips` (the swap points a free
    choice would take); the simulator's rule, though, swaps only when it must.
    Each trip in turn is flown forwards or backwards, whichever makes the flown
    length of the sequence so far shorter (reversing a trip moves where the
    battery runs out). The best of this, the piece and the reversed piece is
    returned; the cells are the same, only their order changes.
    """
    piece = np.asarray(piece, dtype=np.int64)
    em = energy_model

    def flown(seq):
        return flight_profile(xy[seq], depot_xy, em)[0] if seq.size else 0.0

    options = [piece, piece[::-1].copy()]
    if piece.size > 2:
        limit = (em.capacity - em.reserve) * em.speed / em.rate
        trips = split_trips(piece, xy, depot_xy, limit, dwell_m)
        if len(trips) > 1:
            seq = np.zeros(0, dtype=np.int64)
            for t in trips:
                cells = piece[t.start:t.stop]
                ahead, back = np.concatenate([seq, cells]), np.concatenate([seq, cells[::-1]])
                seq = ahead if flown(ahead) <= flown(back) else back
            options.append(seq)
    return min(options, key=flown)

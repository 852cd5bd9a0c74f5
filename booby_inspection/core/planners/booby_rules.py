"""
The booby heuristic's equations (paper Eqs. 5-9), with the sign of Eqs. 7 and 9 corrected.

Eqs. 7 and 9 as printed multiply by (1 - U), which maps into [2 - U, 1], not the
[1, U] range the text promises; we use (U - 1) so the range really is [1, U].
"""

import math
from typing import Tuple


def role_split(n_uavs: int) -> Tuple[int, int]:
    """(primaries, secondaries) = (ceil(U/2), floor(U/2)) (Eqs. 5, 6)."""
    n_uavs = int(n_uavs)
    if n_uavs < 1:
        raise ValueError('need at least one UAV')
    return (n_uavs + 1) // 2, n_uavs // 2


def min_max_scale(value: float, lo: float, hi: float, n_uavs: int) -> int:
    """Round((value - lo)/(hi - lo) * (U - 1) + 1), in [1, U]; U when hi == lo."""
    if hi <= lo:
        return int(n_uavs)
    x = (value - lo) / (hi - lo)
    x = min(1.0, max(0.0, x))
    return int(min(n_uavs, max(1, math.floor(x * (n_uavs - 1) + 1 + 0.5))))


def temp_quota(zone_size: int, min_size: int, max_size: int, n_uavs: int) -> int:
    """Temporary requests a primary may send for one zone assignment (Eq. 7, sign corrected)."""
    return min_max_scale(zone_size, min_size, max_size, n_uavs)


def temp_rounds(uninspected: int, zone_size: int, n_uavs: int) -> int:
    """Cells a temporary UAV inspects for one assignment (Eq. 9, Zmin = 0, Zmax = size)."""
    return min_max_scale(uninspected, 0, zone_size, n_uavs)


def join_fitness(defects_found: float, cost_m: float, w_defects: float = 2.0,
                 w_cost: float = 1.0) -> float:
    """Fitness of a join request (Eq. 8): w1 * D_num - w2 * Cost (Cost in m)."""
    return w_defects * defects_found - w_cost * cost_m

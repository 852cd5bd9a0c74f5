"""
The separation a mission flew: closest approach and conflicts, from its legs (ROS-free).

Every UAV's flight is piecewise linear in time: each leg's 3-D path at constant speed
from its ``t_depart`` (the dwell hovering at the end), hovering in place between legs
once airborne, landed on its pad before its first leg, after its flight home and after
a loss (it stops dead: no longer flying). For each pair of UAVs the union of their
breakpoints cuts time into intervals on which both move linearly; on each the closest
approach has a closed form (:func:`~.separation.closest_approach`), so the result is
exact, not sampled. Only moments when both are airborne count.
"""

from typing import Dict, List, Optional, Sequence

import numpy as np

from .separation import closest_approach, SeparationModel


class Track:
    """One UAV's timed 3-D knots (s, m) and whether it is airborne on each interval."""

    def __init__(self):
        self.t: List[float] = []
        self.p: List[Sequence[float]] = []
        self.air: List[bool] = []       # interval k (t[k], t[k+1])
        self.flying = False

    def _knot(self, t, p, air):
        if self.t:
            self.air.append(bool(air))
        self.t.append(float(t))
        self.p.append(tuple(float(v) for v in p))

    def leg(self, t_depart: float, path: Sequence[Sequence[float]], speed: float,
            t_arrive: float, home: bool, pause: float = 0.0, pause_at: int = -1,
            clock: Optional[SeparationModel] = None) -> None:
        """
        Add a leg flown along ``path`` from ``t_depart`` (s) until ``t_arrive`` (s).

        ``pause`` s landed on the pad at ``path[pause_at]`` (a swap leg's wait) are not
        airborne. ``clock``: the model whose :meth:`~.separation.SeparationModel.times`
        times the climbs and take-offs (None: the whole path at ``speed``); a UAV on the
        floor (a take-off's start, a landing's end) is not airborne.
        """
        path = np.asarray(path, dtype=float).reshape(-1, 3)
        if self.t and t_depart > self.t[-1]:
            self._knot(t_depart, self.p[-1], self.flying)       # hovering, or on its pad
        self.flying = True
        if clock is None:
            steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
            times = t_depart + np.concatenate([[0.0], np.cumsum(steps)]) / speed
        else:
            times = t_depart + clock.times(path, speed)
        if pause_at >= 0 and pause > 0:
            times[pause_at + 1:] += pause
        for k, (t, p) in enumerate(zip(times, path)):
            if k or not self.t or self.t[-1] != t or self.p[-1] != tuple(p):
                self._knot(max(t, self.t[-1]) if self.t else t, p, True)
            if k == pause_at and pause > 0:
                self._knot(t + pause, p, False)             # landed on the pad
        if t_arrive > self.t[-1]:
            self._knot(t_arrive, path[-1], True)                 # the dwell
        self.flying = not home

    def stop(self, time: float) -> None:
        """Cut the track at ``time`` (s): the UAV is lost there and flies no more."""
        if not self.t or time >= self.t[-1]:
            self.flying = False
            return
        t = np.asarray(self.t)
        k = int(np.searchsorted(t, time, side='right'))
        if k == 0:
            self.t, self.p, self.air = [], [], []
            self.flying = False
            return
        pos = self.at(np.array([time]))[0]
        air = self.air[k - 1] if k - 1 < len(self.air) else self.flying
        self.t, self.p, self.air = self.t[:k], self.p[:k], self.air[:k - 1]
        if time > self.t[-1]:
            self._knot(time, pos, air)
        self.flying = False

    def at(self, times: np.ndarray) -> np.ndarray:
        """Return the (len, 3) positions (m) at ``times`` (s), within the track."""
        t = np.asarray(self.t)
        p = np.asarray(self.p).reshape(-1, 3)
        return np.stack([np.interp(times, t, p[:, i]) for i in range(3)], axis=1)

    def airborne(self, times: np.ndarray) -> np.ndarray:
        """Return whether the UAV is airborne at ``times`` (s) (interval midpoints)."""
        if len(self.t) < 2:
            return np.zeros(len(times), dtype=bool)
        k = np.searchsorted(np.asarray(self.t), times, side='right') - 1
        ok = (k >= 0) & (k < len(self.air))
        out = np.zeros(len(times), dtype=bool)
        out[ok] = np.asarray(self.air, dtype=bool)[k[ok]]
        return out


def separation_summary(tracks: Sequence[Track], model: SeparationModel,
                       names: Optional[Sequence[str]] = None) -> Dict[str, object]:
    """
    Return the closest approach and the conflicts of ``tracks`` (exact; see the module).

    :returns: ``closest_m`` (smallest 3-D distance, m, NaN: never two airborne),
        ``closest_fraction`` (smallest scaled distance / threshold; below 1: a conflict),
        ``conflicts`` (times a pair entered each other's ellipsoid) and ``pairs`` (one
        ``{a, b, conflicts, closest_m, closest_fraction, time}`` per pair in conflict).
        Non-blocking; O(U^2 x knots).
    """
    names = list(names) if names else [f'cf{i + 1}' for i in range(len(tracks))]
    radii, limit = model.radii, model.threshold
    best_m, best_f, total, pairs = np.inf, np.inf, 0, []
    spans = [(tr.t[0], tr.t[-1]) if len(tr.t) > 1 else None for tr in tracks]
    for i in range(len(tracks)):
        for j in range(i + 1, len(tracks)):
            if spans[i] is None or spans[j] is None:
                continue
            lo, hi = max(spans[i][0], spans[j][0]), min(spans[i][1], spans[j][1])
            if not lo < hi:
                continue
            t = np.unique(np.concatenate([[lo, hi], tracks[i].t, tracks[j].t]))
            t = t[(t >= lo) & (t <= hi)]
            mid = 0.5 * (t[:-1] + t[1:])
            both = tracks[i].airborne(mid) & tracks[j].airborne(mid)
            if not both.any():
                continue
            pi, pj = tracks[i].at(t), tracks[j].at(t)
            dist, _ = closest_approach(pi[:-1], pi[1:], pj[:-1], pj[1:])
            scaled, s = closest_approach(pi[:-1] / radii, pi[1:] / radii, pj[:-1] / radii,
                                         pj[1:] / radii)
            dist, scaled = dist[both], scaled[both]
            best_m = min(best_m, float(dist.min()))
            k = int(scaled.argmin())
            best_f = min(best_f, float(scaled[k]) / limit)
            inside = scaled < limit
            if inside.any():
                idx = np.flatnonzero(both)
                starts = inside & ~np.concatenate([[False], inside[:-1] & (
                    idx[1:] == idx[:-1] + 1)])
                n = int(starts.sum())
                total += n
                at = float(t[idx[k]] + s[idx[k]] * (t[idx[k] + 1] - t[idx[k]]))
                pairs.append({'a': names[i], 'b': names[j], 'conflicts': n,
                              'closest_m': float(dist.min()),
                              'closest_fraction': float(scaled[k]) / limit, 'time': at})
    nan = float('nan')
    return {'closest_m': best_m if np.isfinite(best_m) else nan,
            'closest_fraction': best_f if np.isfinite(best_f) else nan,
            'conflicts': int(total), 'pairs': pairs,
            'radius_xy': model.radius_xy, 'radius_z': model.radius_z,
            'threshold': model.threshold, 'enabled': bool(model.enabled)}

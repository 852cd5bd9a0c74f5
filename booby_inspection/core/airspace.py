"""
The airspace reservation of the mission engine: every leg's swept volume (ROS-free).

Time-independent tube reservation (docs/core.md "Separation"). Each UAV holds

- its current leg's path (a 3-D polyline: its start, the pad of a battery swap, its
  target), swelled by the separation ellipsoid, from the decision until
  ``time_margin`` s after the leg's nominal arrival;
- its hover point, the leg's end at the inspection altitude, until its next leg
  replaces it (none after the flight home: a landed UAV is not airborne).

A new leg may leave only when its swelled path meets no other UAV's held path and no
hover point. It is flown at the lowest cruise layer that lets it arrive first: layer 0
is the straight leg at the inspection altitude; layer k climbs ``k`` layer gaps at its
start, cruises straight and descends at its end, so it passes over hover points (they
are at layer 0, a layer gap below). A held path is released at a known time, and a
leg's own climb and descent lie over its own start and target, which no other UAV's
hover point is near (cells and pads are farther apart than the clearance): so with two
or more layers (the model requires them) every leg finds a departure time, and no UAV
waits for another forever; with one, a hover point on a leg's line would block it.
The departure is decided when the leg is committed, so a driver knows it at once.
"""

import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .separation import segment_distances, SeparationModel


class Airspace:
    """
    What every UAV holds of the airspace, and the check of a new leg (see the module).

    :param model: the SeparationModel.
    :param n_uavs: fleet size U.
    :param piece: m, the longest piece a path is held in (each released once passed).
    :param transit: m, a leg longer than this is a transit: it cruises above layer 0
        (over the hover points and the short hops between cells) when there is a layer.

    """

    def __init__(self, model: SeparationModel, n_uavs: int, piece: float = 1.0,
                 transit: float = 20.0):
        self.model = model.planned()     # the clearances the plan keeps: with the margin
        self.piece = float(piece)
        self.transit = float(transit)
        self.layers = model.layers if model.enabled else 1
        self._pieces: List[Optional[np.ndarray]] = [None] * n_uavs  # scaled (m, 2, 3)
        self._enter: List[Optional[np.ndarray]] = [None] * n_uavs    # s, per piece
        self._release: List[Optional[np.ndarray]] = [None] * n_uavs  # s, per piece
        self._hover: List[Optional[np.ndarray]] = [None] * n_uavs   # scaled (3,)
        self._arrive = [0.0] * n_uavs                               # s, at the hover point

    def path(self, points: Sequence[Sequence[float]], layer: int, up: bool = False,
             down: bool = False) -> np.ndarray:
        """
        Return the 3-D polyline (k, 3), m, of a leg through 2-D ``points`` at ``layer``.

        Layer 0 flies at the inspection altitude; layer k climbs at the start, descends
        at the end and at a swap pad between (and climbs again from it). With take-offs
        in the model (``takeoff_s`` > 0), ``up``: it takes off from the floor at the
        first point, ``down``: it lands on the floor at the last.
        """
        path = self._cruise(points, layer)
        if self.model.columns and (up or down):
            floor = self.model.floor
            parts = [[[path[0][0], path[0][1], floor]]] if up else []
            parts.append(path)
            if down:
                parts.append([[path[-1][0], path[-1][1], floor]])
            path = np.vstack(parts)
        return path

    def _cruise(self, points, layer):
        z0, m = self.model.altitude, self.model
        pts = [np.asarray(p, dtype=float) for p in points]
        if layer == 0:
            return np.array([[p[0], p[1], z0] for p in pts])
        zk = m.layer_z(layer)
        out = [[pts[0][0], pts[0][1], z0], [pts[0][0], pts[0][1], zk]]
        for p in pts[1:-1]:                      # a swap pad: down to land, up again
            out += [[p[0], p[1], zk], [p[0], p[1], z0], [p[0], p[1], zk]]
        out += [[pts[-1][0], pts[-1][1], zk], [pts[-1][0], pts[-1][1], z0]]
        return np.array(out)

    def pieces(self, path: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Cut a 3-D path (m) into pieces of at most ``piece`` m.

        :returns: ``(a, b, s)``: the pieces' ends (m, 3) each and the distance (m) along
            the path where each begins.
        """
        a, b, s, done = [], [], [], 0.0
        for p, q in zip(path[:-1], path[1:]):
            length = float(np.linalg.norm(q - p))
            k = max(1, int(math.ceil(length / self.piece - 1e-9)))
            f = np.linspace(0.0, 1.0, k + 1)[:, None]
            cut = p + (q - p) * f
            a.append(cut[:-1])
            b.append(cut[1:])
            s.append(done + length * f[:-1, 0])
            done += length
        if not a:
            return path[:1], path[:1], np.zeros(1)
        return np.concatenate(a), np.concatenate(b), np.concatenate(s)

    def plan(self, uav: int, points: Sequence[Sequence[float]], now: float,
             speed: float, home: bool = False, up: bool = False) -> Tuple[np.ndarray, float]:
        """
        Return ``(path, t_depart)``: the leg's 3-D path (m) and when it may leave (s).

        Changes nothing (:meth:`commit` does). Separation off: layer 0, leaving ``now``.
        ``home``: the leg lands at its end (no hover there); ``up``: it takes off from its
        start (on its pad). Non-blocking; O(held pieces near the leg).
        """
        if not self.model.enabled:
            return self.path(points, 0, up, home), float(now)
        best = None
        held = self._held(uav, now)
        flat = self._cruise(points, 0)
        first = 1 if self.layers > 1 and _length(flat) > self.transit else 0
        for layer in list(range(first, self.layers)) + list(range(first)):
            if best is not None and layer < first:
                break                   # a transit leg at layer 0 only if none above can
            path = self.path(points, layer, up, home)
            leave = self._earliest(path, held, now, speed, home)
            if math.isinf(leave):
                continue
            arrive = leave + float(self.model.times(path, speed)[-1])
            if best is None or arrive < best[0] - 1e-9:
                best = (arrive, path, leave)
        if best is None:
            raise RuntimeError(f'UAV {uav}: no cruise layer lets its leg leave (the '
                               'pads or cells are closer than the separation clearance)')
        return best[1], best[2]

    def _held(self, uav, now):
        segs, enter, release, hovers, arrive = [], [], [], [], []
        for v, pieces in enumerate(self._pieces):
            if v == uav:
                continue
            if pieces is not None:
                keep = self._release[v] > now
                if keep.any():
                    segs.append(pieces[keep])
                    enter.append(self._enter[v][keep])
                    release.append(self._release[v][keep])
            if self._hover[v] is not None:
                hovers.append(self._hover[v])
                arrive.append(self._arrive[v])
        if segs:
            segs, enter, release = (np.concatenate(segs), np.concatenate(enter),
                                    np.concatenate(release))
        else:
            segs, enter, release = np.zeros((0, 2, 3)), np.zeros(0), np.zeros(0)
        return segs, enter, release, np.asarray(hovers).reshape(-1, 3), np.asarray(arrive)

    def _earliest(self, path, held, now, speed, home=False):
        """
        Return the earliest departure (s, >= now; inf: none) of ``path`` (m).

        Each of its pieces that comes near a held piece of another UAV must be passed
        before that UAV enters it (with the margin) or entered after it is released; its
        end point (a hover from the arrival on) only after every held piece near it is
        released; it passes near another's hover point only before that UAV gets there.
        """
        segs, enter, release, hovers, arrive = held
        m, margin = self.model, self.model.time_margin
        a, b, s0 = self.pieces(path)               # cut in m, checked in scaled units
        t = self._clock(path, np.append(s0, _length(path)), speed)
        t0, t1 = t[:-1], t[1:]                     # each piece's entry and exit
        a, b = m.scale(a), m.scale(b)
        end = b[-1]
        limit = m.threshold
        lo, hi = np.minimum(a, b).min(axis=0) - limit, np.maximum(a, b).max(axis=0) + limit
        bans = []                                   # forbidden departure intervals (lo, hi)
        if len(hovers):
            near = np.flatnonzero(np.all((hovers >= lo) & (hovers <= hi), axis=1))
            if near.size:
                h = hovers[near]
                d = segment_distances(a[:, None], b[:, None], h[None], h[None])
                i, k = np.nonzero(d < limit)
                if i.size:      # pass before it arrives, or never
                    bans.append(np.stack([arrive[near][k] - t1[i] - margin,
                                          np.full(i.size, math.inf)], axis=1))
        if len(segs):
            box_lo = np.minimum(segs[:, 0], segs[:, 1])
            box_hi = np.maximum(segs[:, 0], segs[:, 1])
            near = np.flatnonzero(np.all((box_hi >= lo) & (box_lo <= hi), axis=1))
            if near.size:
                c = segs[near]
                d = segment_distances(a[:, None], b[:, None], c[None, :, 0], c[None, :, 1])
                i, k = np.nonzero(d < limit)       # (my piece, held piece) too close
                if i.size:
                    bans.append(np.stack([enter[near][k] - t1[i] - margin,
                                          release[near][k] - t0[i]], axis=1))
                if not home:    # my hover at the end: arrive only once they are gone
                    hover = segment_distances(end, end, c[:, 0], c[:, 1]) < limit
                    if hover.any():
                        total = float(t1[-1])
                        bans.append(np.stack([np.full(int(hover.sum()), -math.inf),
                                              release[near][hover] - total], axis=1))
        if not bans:
            return float(now)
        bans = np.concatenate(bans)
        t = float(now)
        while True:
            inside = (bans[:, 0] < t - 1e-9) & (bans[:, 1] > t + 1e-9)
            if not inside.any():
                return t
            t = float(bans[inside, 1].max())
            if math.isinf(t):
                return t

    def plan_via(self, uav: int, here, pad, goal, now: float,
                 speed: float, up: bool = False) -> Tuple[np.ndarray, float, float, int]:
        """
        Plan a leg through the UAV's pad (a battery swap), each half on its own.

        The second half may wait on the pad (landed: no hover, no conflict).
        :returns: ``(path, t_depart, pause, pad_index)``: the whole 3-D path (m), when it
            leaves (s), the s it stays on the pad, the pad's index in the path.
        """
        out, leave = self.plan(uav, [here, pad], now, speed, home=True, up=up)
        landed = leave + float(self.model.times(out, speed)[-1])
        back, again = self.plan(uav, [pad, goal], landed, speed, up=True)
        return np.vstack([out, back[1:]]), leave, again - landed, len(out) - 1

    def commit(self, uav: int, path: np.ndarray, now: float, t_depart: float, speed: float,
               home: bool = False, pause: float = 0.0, pause_at: int = -1) -> None:
        """
        Hold ``path`` (m) for ``uav``, decided at ``now``, leaving at ``t_depart`` (s).

        Each piece is held from when the UAV enters it at ``speed`` (m/s; climbs and take-offs
        as :meth:`~.separation.SeparationModel.times` says; the first from
        ``now``: it waits there) until it has passed it plus the margin; the end point
        (unless ``home``: it lands) from the arrival until the UAV's next leg. ``pause`` s
        on the pad at path index ``pause_at`` delay the pieces after it.
        """
        a, b, s0 = self.pieces(path)
        t = self._clock(path, np.append(s0, _length(path)), speed)
        t0, t1 = t[:-1], t[1:]                     # each piece's entry and exit
        if pause_at >= 0 and pause > 0:
            at = _length(path[:pause_at + 1])
            later = np.where(s0 >= at - 1e-9, pause, 0.0)
            t0, t1 = t0 + later, t1 + later
        self._pieces[uav] = np.stack([self.model.scale(a), self.model.scale(b)], axis=1)
        self._enter[uav] = float(t_depart) + t0
        if path[0][2] > self.model.floor + 1e-9:    # it waits in the air (on its pad: down)
            self._enter[uav][0] = min(float(now), float(t_depart))
        self._release[uav] = float(t_depart) + t1 + self.model.time_margin
        self._hover[uav] = None if home else self.model.scale(path[-1])
        self._arrive[uav] = (float(t_depart) + float(self.model.times(path, speed)[-1]) +
                             max(0.0, pause))

    def _clock(self, path, s, speed):
        """Return the s after departure at which a leg along ``path`` is ``s`` m along it."""
        d = np.linalg.norm(np.diff(path, axis=0), axis=1)
        return np.interp(s, np.concatenate([[0.0], np.cumsum(d)]), self.model.times(path, speed))

    def clear(self, uav: int) -> None:
        """Release everything ``uav`` holds (it is lost: no longer flying)."""
        self._pieces[uav] = self._release[uav] = self._enter[uav] = None
        self._hover[uav] = None


def _length(path):
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())

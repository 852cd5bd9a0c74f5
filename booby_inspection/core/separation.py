"""
The separation model: when two airborne UAVs conflict, and the geometry to check it (ROS-free).

Two airborne UAVs *conflict* when each is inside the other's axis-aligned ellipsoid:
with the positions scaled by the radii ``(r_xy, r_xy, r_z)``, their distance is below
``threshold``. The defaults are Crazyswarm2's own collision check,
``check_ellipsoid_collisions`` in ``crazyflie_py/crazyflie_py/util.py`` of
IMRCLab/crazyswarm2 (scaled distance below 1.97), with the radii its collision-avoidance
scripts pass it (``ros_ws/src/crazyswarm/scripts/test_collisionAvoidance.py``:
``RADII = [0.125, 0.125, 0.375]``, ``collisionAvoidance.py``: ``xy_radius * [1, 1, 3]``
with ``xy_radius = 0.125``). So two UAVs at one altitude conflict closer than
1.97 x 0.125 = 0.246 m, one above the other closer than 1.97 x 0.375 = 0.739 m
(the downwash).

Geometry: a flight is a polyline of 3-D points (m); :func:`segment_distances` gives the
exact smallest distance between segments in the scaled space, :func:`closest_approach`
that of two points moving linearly over one interval (closed form), both vectorised.
"""

from dataclasses import dataclass, replace
import math

import numpy as np

from .energy import EnergyModel
from .errors import ConfigError


@dataclass(frozen=True)
class SeparationModel:
    """
    The ellipsoid of a UAV and the airspace's vertical limits. Units: m, s.

    :ivar enabled: deconflict the flights (False: fly as if alone, to measure the price
        of safety; the separation is still measured).
    :ivar radius_xy: horizontal radius of the ellipsoid (m).
    :ivar radius_z: vertical radius of the ellipsoid (m).
    :ivar threshold: two UAVs conflict when their scaled distance is below this.
    :ivar altitude: the inspection altitude, under the pipes (m): UAVs hover and cruise
        there.
    :ivar floor: the lowest altitude of the airspace (m; the pads are on it).
    :ivar ceiling: the highest altitude a UAV may reach (m): the crossing layers above
        ``altitude`` must fit under it.
    :ivar time_margin: s a leg's reserved volume is held beyond its nominal arrival (a
        robot running that much late is still covered).
    :ivar pad_spacing: m between the pads of a simulated fleet; 0 (only with separation
        off): every UAV at the depot, the paper's model.
    :ivar reserve_s: s of flight the battery rule keeps on top of the flight to the pad,
        for the holds (hovering in place) and climbs on the way there.
    :ivar margin: m a robot may be off its planned position: the plan keeps
        ``clearance + margin`` (:meth:`planned`); the flown check the ellipsoid itself.
    :ivar takeoff_s: s of a take-off from, or a landing on, a pad (0: instant at the
        inspection altitude, the paper's model: no take-off or landing in the paths).
    :ivar climb_speed: m/s vertical: a crossing layer's climb and descent fly at the
        smaller of it and the mission speed; a take-off lasts at least its height over it.

    """

    enabled: bool = True
    radius_xy: float = 0.125
    radius_z: float = 0.375
    threshold: float = 1.97
    altitude: float = 1.0
    floor: float = 0.0
    ceiling: float = 2.5
    time_margin: float = 0.5
    pad_spacing: float = 0.5
    reserve_s: float = 20.0
    margin: float = 0.0
    takeoff_s: float = 0.0
    climb_speed: float = math.inf

    def __post_init__(self):
        """Check the parameters."""
        if not (self.radius_xy > 0 and self.radius_z > 0 and self.threshold > 0):
            raise ConfigError('separation radii and threshold must be > 0')
        if not self.floor < self.altitude <= self.ceiling:
            raise ConfigError(f'airspace needs floor < altitude <= ceiling, got '
                              f'{self.floor:g} / {self.altitude:g} / {self.ceiling:g} m')
        if self.enabled and self.layers < 2:
            raise ConfigError(f'airspace_ceiling {self.ceiling:g} m leaves no crossing layer '
                              f'above the inspection altitude {self.altitude:g} m: the separation '
                              f'needs one (ceiling >= {self.layer_z(1):.2f} m)')
        if not self.reserve_s >= 0:
            raise ConfigError('separation_reserve must be >= 0 s')
        if not (self.margin >= 0 and self.takeoff_s >= 0 and self.climb_speed > 0):
            raise ConfigError('separation_position_margin and takeoff_duration must be >= 0, '
                              'climb_speed > 0')
        if not self.time_margin >= 0:
            raise ConfigError('separation_time_margin must be >= 0 s')
        if not (self.pad_spacing >= self.clearance_xy or (
                self.pad_spacing == 0 and not self.enabled)):
            raise ConfigError(f'pad_spacing {self.pad_spacing:g} m is below the horizontal '
                              f'clearance {self.clearance_xy:.3f} m')

    @classmethod
    def from_config(cls, cfg) -> 'SeparationModel':
        """Build from a MissionConfig (its ``separation*`` and airspace fields)."""
        return cls(enabled=bool(cfg.separation), radius_xy=cfg.separation_radius_xy,
                   radius_z=cfg.separation_radius_z, threshold=cfg.separation_threshold,
                   altitude=cfg.inspection_altitude, floor=cfg.airspace_floor,
                   ceiling=cfg.airspace_ceiling, time_margin=cfg.separation_time_margin,
                   pad_spacing=cfg.pad_spacing, reserve_s=cfg.separation_reserve,
                   margin=cfg.separation_position_margin, takeoff_s=cfg.takeoff_duration,
                   climb_speed=cfg.climb_speed)

    def planned(self) -> 'SeparationModel':
        """
        Return the model the plan keeps: each clearance ``margin`` m wider (no margin).

        The radii grow by ``margin / threshold``, so side by side the plan keeps
        ``threshold x radius_xy + margin`` and its crossing layers are
        ``threshold x radius_z + margin`` apart (rounded up to the cm).
        """
        grow = self.margin / self.threshold
        return replace(self, radius_xy=self.radius_xy + grow, radius_z=self.radius_z + grow,
                       margin=0.0)

    @property
    def columns(self) -> bool:
        """Return whether the paths take off from and land on the pads (``takeoff_s`` > 0)."""
        return self.takeoff_s > 0

    def column_s(self) -> float:
        """Return the s of a take-off from the floor to the inspection altitude (or a landing)."""
        return max(self.takeoff_s, (self.altitude - self.floor) / self.climb_speed)

    def times(self, path, speed: float) -> np.ndarray:
        """
        Return the s from the start at which a leg flown along ``path`` (k, 3; m) is at each point.

        Horizontal at ``speed`` m/s; a vertical segment at the smaller of ``speed`` and
        ``climb_speed``; one from or to the floor (a take-off or a landing) in
        :meth:`column_s`. A path without vertical segments: its length over ``speed``,
        bit for bit. Non-blocking.
        """
        path = np.asarray(path, dtype=float).reshape(-1, 3)
        d = np.diff(path, axis=0)
        steps = np.sqrt(np.einsum('ij,ij->i', d, d))
        flat = np.hypot(d[:, 0], d[:, 1])
        up = (flat < 1e-9) & (np.abs(d[:, 2]) > 1e-9)
        if not up.any():
            return np.concatenate([[0.0], np.cumsum(steps)]) / speed
        seg = steps / speed
        seg[up] = np.abs(d[up, 2]) / min(speed, self.climb_speed)
        ground = up & (np.minimum(path[:-1, 2], path[1:, 2]) <= self.floor + 1e-9)
        seg[ground] = self.column_s() * np.abs(d[ground, 2]) / (self.altitude - self.floor)
        return np.concatenate([[0.0], np.cumsum(seg)])

    def extra_s(self, path, speed: float) -> float:
        """Return the s a leg along ``path`` takes beyond its length over ``speed`` (climbs)."""
        path = np.asarray(path, dtype=float).reshape(-1, 3)
        if len(path) < 2:
            return 0.0
        t = self.times(path, speed)[-1]
        steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
        extra = float(t - steps.sum() / speed)
        return extra if abs(extra) > 1e-12 else 0.0

    @property
    def radii(self) -> np.ndarray:
        """Return the ellipsoid's radius along x, y and z (m)."""
        return np.array([self.radius_xy, self.radius_xy, self.radius_z])

    @property
    def clearance_xy(self) -> float:
        """Return the horizontal distance (m) below which two UAVs at one altitude conflict."""
        return self.threshold * self.radius_xy

    @property
    def layer_gap(self) -> float:
        """Return the vertical gap (m) between cruise layers: just over the vertical clearance."""
        return math.ceil(self.threshold * self.radius_z * 100.0 + 1e-9) / 100.0

    @property
    def layers(self) -> int:
        """Return how many cruise layers fit: ``altitude + k * layer_gap <= ceiling``."""
        return 1 + int(math.floor((self.ceiling - self.altitude) / self.layer_gap + 1e-9))

    def layer_z(self, layer: int) -> float:
        """Return the altitude (m) of cruise layer ``layer`` (0: the inspection altitude)."""
        return self.altitude + layer * self.layer_gap

    def scale(self, points) -> np.ndarray:
        """Return 3-D points (..., 3) in m scaled by the radii (the unit of ``threshold``)."""
        return np.asarray(points, dtype=float) / self.radii


def planning_energy(config, pad_offset: float = 0.0, share: float = 1.0,
                    columns: int = 2) -> EnergyModel:
    """
    Return the EnergyModel of a battery rule of a MissionConfig.

    With the separation on, its ``reserve`` also keeps ``share`` x ``separation_reserve``
    s of flight for the airspace's holds and climbs (the flown energy is
    :meth:`EnergyModel.from_config`'s; the lower bounds use that one). The engine's rule
    keeps half (``share`` 0.5) for the way to a pad; the planners' model keeps all of it
    and, with ``pad_offset`` (m, depot to the farthest pad), ``2 * pad_offset`` m more
    (they count from the depot, a trip from and to a pad is at most that longer): the
    other half absorbs the holds and climbs on the way, so a trip a planner plans the
    engine's rule flies as planned. It also keeps ``columns`` take-offs or landings
    (:meth:`SeparationModel.column_s` each, hovering): the planners' trip has both, the
    engine's way to the pad its landing.
    """
    em = EnergyModel.from_config(config)
    extra = em.energy(2.0 * float(pad_offset))
    sep = SeparationModel.from_config(config)
    if sep.columns:
        extra += columns * em.rate * sep.column_s()
    if config.separation:
        extra += share * em.rate * float(config.separation_reserve)
    return replace(em, reserve=em.reserve + extra) if extra else em


def segment_distances(a0, a1, b0, b1) -> np.ndarray:
    """
    Return the smallest distance between segments a0-a1 and b0-b1 (broadcast, (..., 3)).

    Exact (the closest points of two segments, clamped; degenerate segments are points).
    Non-blocking; O(number of pairs).
    """
    a0, a1, b0, b1 = (np.asarray(v, dtype=float) for v in (a0, a1, b0, b1))
    d1, d2, r = a1 - a0, b1 - b0, a0 - b0
    a = np.einsum('...i,...i', d1, d1)
    e = np.einsum('...i,...i', d2, d2)
    f = np.einsum('...i,...i', d2, r)
    c = np.einsum('...i,...i', d1, r)
    b = np.einsum('...i,...i', d1, d2)
    eps = 1e-12
    denom = a * e - b * b
    with np.errstate(divide='ignore', invalid='ignore'):
        s = np.where(denom > eps * np.maximum(a * e, eps), (b * f - c * e) / denom, 0.0)
        s = np.clip(s, 0.0, 1.0)
        s = np.where(a > eps, s, 0.0)
        t = np.where(e > eps, (b * s + f) / e, 0.0)
        # t outside [0, 1]: clamp it and recompute s for that end of b
        t_lo, t_hi = t < 0.0, t > 1.0
        t = np.clip(t, 0.0, 1.0)
        s_lo = np.where(a > eps, np.clip(-c / a, 0.0, 1.0), 0.0)
        s_hi = np.where(a > eps, np.clip((b - c) / a, 0.0, 1.0), 0.0)
    s = np.where(t_lo, s_lo, np.where(t_hi, s_hi, s))
    s = np.where(e > eps, s, s_lo)      # b is a point: the closest point of a to it
    gap = r + d1 * s[..., None] - d2 * t[..., None]
    return np.sqrt(np.einsum('...i,...i', gap, gap))


def closest_approach(p0, p1, q0, q1):
    """
    Return the smallest distance, and when, of two points moving linearly on one interval.

    The points go from ``p0`` to ``p1`` and from ``q0`` to ``q1`` over the same interval
    (broadcast, (..., dims)); returns ``(distance, s)`` with ``s`` in [0, 1] the fraction
    of the interval at the closest approach (closed form). Non-blocking.
    """
    d0 = np.asarray(p0, dtype=float) - np.asarray(q0, dtype=float)
    dv = (np.asarray(p1, dtype=float) - np.asarray(q1, dtype=float)) - d0
    vv = np.einsum('...i,...i', dv, dv)
    with np.errstate(divide='ignore', invalid='ignore'):
        s = np.where(vv > 1e-18, -np.einsum('...i,...i', d0, dv) / vv, 0.0)
    s = np.clip(s, 0.0, 1.0)
    gap = d0 + dv * s[..., None]
    return np.sqrt(np.einsum('...i,...i', gap, gap)), s

"""
Flight and battery model (paper Table 2, Eq. 4).

Flight is a straight line at constant speed v (m/s); energy is mu (J/s) per second
of flight or dwell, so a leg of d metres costs ``mu * d / v`` joules. A UAV never
runs empty: before a move it checks that, after the move (and the dwell at the
target), it could still fly back to the depot with ``reserve`` joules to spare;
if not, it flies to the depot first, swaps its battery (time 0) and then flies
to the target. A planner may also ask for such a swap before a move the battery
would still make (a planned swap). Those trips count in its distance.
"""

from dataclasses import dataclass
import math
from typing import Tuple

from .errors import ConfigError


@dataclass(frozen=True)
class EnergyModel:
    """Speed (m/s), energy rate mu (J/s), battery capacity delta_m (J), reserve (J), dwell (s)."""

    speed: float = 1.0
    rate: float = 5.8
    capacity: float = 2430.0
    reserve: float = 0.0
    dwell: float = 0.0

    @classmethod
    def from_config(cls, cfg):
        """Build from a MissionConfig."""
        return cls(speed=cfg.speed, rate=cfg.energy_rate, capacity=cfg.battery_capacity,
                   reserve=cfg.battery_reserve, dwell=cfg.dwell_time)

    def energy(self, distance):
        """Energy (J) to fly ``distance`` metres."""
        return self.rate * distance / self.speed

    def flight_time(self, distance):
        """Time (s) to fly ``distance`` metres."""
        return distance / self.speed

    @property
    def max_radius(self):
        """Farthest straight-line distance (m) from the depot a full battery can serve."""
        usable = self.capacity - self.reserve - self.rate * self.dwell
        return max(0.0, usable * self.speed / (2.0 * self.rate))

    def must_return(self, energy_left, here, depot, margin=0.0, rate=None, extra_s=0.0,
                    tolerance=0.5):
        """
        Whether a battery with ``energy_left`` J must head home from ``here`` now.

        The aircraft-side guard: True when it holds less than the way home needs, that is
        the flight to ``depot`` (metric (x, y), m) and ``extra_s`` s more in the air
        (landing, the time to notice), plus ``margin`` J. The way home is costed at the
        model's rate, or at the measured drain ``rate`` (J/s; None: not known) once that
        is clearly worse (by more than ``tolerance``, a fraction: voltage readings are
        noisy). The plan keeps ``reserve`` J beyond the flight home after every move, so
        with a reserve of at least :meth:`guard_need` a battery that drains as the model
        says never trips the guard; one that drains faster, or hovers more than planned,
        does, early enough to get home and land.
        """
        drain = self.rate
        if rate is not None and rate > self.rate * (1.0 + tolerance):
            drain = float(rate)
        seconds = math.dist(here, depot) / self.speed + float(extra_s)
        return energy_left < drain * seconds + float(margin)

    def guard_need(self, margin=0.0, extra_s=0.0):
        """Return the J beyond the flight home the guard asks at the model's drain."""
        return self.rate * float(extra_s) + float(margin)

    def plan_move(self, here, target, depot, energy_left: float,
                  swap: bool = False) -> Tuple[bool, float]:
        """
        Decide how to fly from ``here`` to ``target`` (metric (x, y) pairs, m).

        :param swap: go via the depot and swap the battery even if it would last (a
            planned swap); by default the UAV swaps only when it must.
        :returns: ``(via_depot, distance)``: whether the move goes through the depot
            for a battery swap, and the total flown distance (m).

        :raises ConfigError: when even a full battery cannot serve ``target``.

        """
        direct = math.dist(here, target)
        back = math.dist(target, depot)
        need = self.energy(direct) + self.rate * self.dwell + self.energy(back) + self.reserve
        if not swap and need <= energy_left + 1e-9:
            return False, direct
        out = math.dist(here, depot)
        full_need = self.energy(back) * 2 + self.rate * self.dwell + self.reserve
        if full_need > self.capacity + 1e-9:
            raise ConfigError(
                f'cell at {back:.1f} m from the depot is out of battery range '
                f'(at most {self.max_radius:.1f} m with {self.capacity:g} J)')
        return True, out + back

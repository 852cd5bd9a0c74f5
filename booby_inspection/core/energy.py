"""
Flight and battery model (paper Table 2, Eq. 4).

Flight is a straight line at constant speed v (m/s); energy is mu (J/s) per second
of flight or dwell, so a leg of d metres costs ``mu * d / v`` joules. A UAV never
runs empty: before a move it checks that, after the move (and the dwell at the
target), it could still fly back to the depot with ``reserve`` joules to spare;
if not, it flies to the depot first, swaps its battery (time 0) and then flies
to the target. Those trips count in its distance.
"""

from dataclasses import dataclass
import math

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

    def must_return(self, energy_left, here, depot, margin=0.0, rate=None, extra_s=0.0):
        """
        Whether a battery with ``energy_left`` J must head home from ``here`` now.

        True when it holds less than the way home needs: the flight to ``depot`` (metric
        (x, y), m) plus ``extra_s`` s more in the air (landing, the time to notice), plus
        the reserve, plus ``margin`` J. The aircraft-side guard for a battery that drains
        faster than this model (the plan itself never lets the model's battery get there):
        the way home is costed at ``rate`` J/s when that is worse than the model's (a
        measured drain), else at the model's.
        """
        rate = max(self.rate, float(rate or 0.0))
        seconds = math.dist(here, depot) / self.speed + float(extra_s)
        return energy_left < rate * seconds + self.reserve + float(margin)

    def plan_move(self, here, target, depot, energy_left):
        """
        Decide how to fly from ``here`` to ``target`` (metric (x, y) pairs, m).

        :returns: ``(via_depot, distance)``: whether the move goes through the depot
            for a battery swap, and the total flown distance (m).

        :raises ConfigError: when even a full battery cannot serve ``target``.

        """
        direct = math.dist(here, target)
        back = math.dist(target, depot)
        need = self.energy(direct) + self.rate * self.dwell + self.energy(back) + self.reserve
        if need <= energy_left + 1e-9:
            return False, direct
        out = math.dist(here, depot)
        full_need = self.energy(back) * 2 + self.rate * self.dwell + self.reserve
        if full_need > self.capacity + 1e-9:
            raise ConfigError(
                f'cell at {back:.1f} m from the depot is out of battery range '
                f'(at most {self.max_radius:.1f} m with {self.capacity:g} J)')
        return True, out + back

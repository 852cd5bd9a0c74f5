"""
Flight legs and the two flight models of the mission engine (ROS-free).

A *leg* is one flight the engine has committed a UAV to: from where it is to a
target network cell (through the depot for a battery swap when the battery rule
of :mod:`.energy` says so), or home to the depot at the end. The engine plans a
leg's distance and energy itself; a :class:`FlightModel` says when it ends:

- :class:`SimulatedFlights`: straight lines at constant speed; the arrival time
  is known when the leg starts (the in-process simulator and the simulated ROS
  world).
- :class:`ReportedFlights`: the aircraft reports its arrival (time, position)
  from outside, e.g. a UAV's flight backend; the report is checked against the
  leg (the right cell, within ``position_tolerance`` of it, not faster than
  ``speed_tolerance`` times the mission speed) and refused with a
  :class:`FlightReportError` when it is impossible.
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass
import math
from typing import Optional, Sequence


class FlightReportError(ValueError):
    """A reported arrival that cannot be true (wrong cell, too fast, far from the cell)."""


@dataclass(slots=True)
class Leg:
    """
    One committed flight of one UAV. Units: m, J, s.

    :ivar uav: the UAV index.
    :ivar cell: the target network cell, or -1 for the flight home to the depot.
    :ivar distance: metres flown (the depot detour of a battery swap included).
    :ivar energy: joules the leg consumes (flight and the dwell at the target).
    :ivar t_depart: departure time (s).
    :ivar t_arrive: nominal arrival time (s): at the mission speed, dwell included.
    :ivar battery: energy left at the arrival (J), after the dwell.
    :ivar via_depot: the leg goes through the depot for a battery swap.
    :ivar relaunch: a landed UAV takes off again for it (re-tasked after a loss).
    :ivar home: the final flight back to the depot (not counted in the tour).
    :ivar path: the 3-D polyline flown (x, y, z) m, from the start through the swap pad
        to the target (the UAV's pad for the flight home), at constant speed from
        ``t_depart``; empty in logs older than it.
    :ivar hover: J spent hovering in place before ``t_depart`` (holding for the airspace).
    :ivar pause: s landed on the pad (at ``path[pause_at]``) before the second half of a
        swap leg leaves (holding for the airspace on the ground); ``t_arrive`` counts it.

    """

    uav: int
    cell: int
    distance: float
    energy: float
    t_depart: float
    t_arrive: float
    battery: float
    via_depot: bool = False
    relaunch: bool = False
    home: bool = False
    path: tuple = ()
    hover: float = 0.0
    pause: float = 0.0
    pause_at: int = -1


class FlightModel(ABC):
    """When a leg ends: known at once (simulated) or reported by the aircraft."""

    #: whether the mission runs on a real clock (a driver's horizon is the time now)
    real_time = False

    @abstractmethod
    def arrival(self, leg: Leg) -> Optional[float]:
        """Return the arrival time (s) of a leg that starts now, or None if it will be reported."""

    @abstractmethod
    def check_report(self, leg: Leg, time: float, position: Optional[Sequence[float]],
                     goal_xy: Sequence[float]) -> float:
        """
        Check a reported arrival of ``leg``; return the arrival time (s) to record.

        :param leg: the UAV's current leg.
        :param time: reported arrival time (s, mission clock).
        :param position: reported (x, y) position (m), or None if not given.
        :param goal_xy: the (x, y) centre of the leg's target cell (m).
        :raises FlightReportError: if the report is impossible.

        """


class SimulatedFlights(FlightModel):
    """Straight lines at the mission speed: every leg ends at its nominal arrival time."""

    def arrival(self, leg: Leg) -> float:
        """Return the nominal arrival time of ``leg`` (s)."""
        return leg.t_arrive

    def check_report(self, leg, time, position, goal_xy):
        """Refuse every report: simulated flights are never reported."""
        raise FlightReportError('simulated flights take no arrival reports')


@dataclass(frozen=True)
class ReportedFlights(FlightModel):
    """
    Arrivals reported by the aircraft, checked before they count.

    :ivar speed: the mission speed (m/s).
    :ivar speed_tolerance: a leg may be flown at most this many times faster than
        ``speed`` (a report earlier than that is refused).
    :ivar position_tolerance: a reported position farther than this (m) from the
        target cell's centre is refused.

    """

    speed: float = 1.0
    speed_tolerance: float = 1.5
    position_tolerance: float = 0.25
    real_time = True

    def __post_init__(self):
        """Check the parameters."""
        if not self.speed > 0 or not self.speed_tolerance >= 1 or \
                not self.position_tolerance >= 0:
            raise ValueError('ReportedFlights needs speed > 0, speed_tolerance >= 1 and '
                             'position_tolerance >= 0')

    def arrival(self, leg: Leg) -> None:
        """Return None: the aircraft reports the arrival."""
        return None

    def check_report(self, leg, time, position, goal_xy):
        """Check the report against the leg (see the class docstring); return ``time``."""
        time = float(time)
        if not math.isfinite(time):
            raise FlightReportError(f'arrival time {time!r} is not a finite number')
        earliest = leg.t_depart + leg.distance / (self.speed * self.speed_tolerance)
        if time < earliest - 1e-9:
            raise FlightReportError(
                f'UAV {leg.uav} reported its arrival at cell {leg.cell} {earliest - time:.3f} s '
                f'too early: {leg.distance:.2f} m since t = {leg.t_depart:.3f} s needs at least '
                f'{earliest - leg.t_depart:.3f} s at {self.speed_tolerance:g} x {self.speed:g} '
                'm/s')
        if position is not None:
            off = math.dist((float(position[0]), float(position[1])), goal_xy)
            if not off <= self.position_tolerance:
                raise FlightReportError(
                    f'UAV {leg.uav} reported its arrival at cell {leg.cell} {off:.3f} m from '
                    f'the cell centre (tolerance {self.position_tolerance:g} m)')
        return time

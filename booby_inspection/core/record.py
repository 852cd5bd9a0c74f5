"""
The mission record: what the fleet did, written down as it happens (ROS-free).

One :class:`MissionRecord` is kept by the mission engine (in-process, and in the
ROS ``world`` node); the ROS ``metrics`` node keeps another, fed from the mission
log's entries with the same calls, so both build the
:class:`~.result.MissionResult` with the same code. Units: s, m, J.
"""

import math
from typing import Iterable, List, Optional, Sequence, Tuple

import numpy as np

from .bounds import network_bounds
from .energy import EnergyModel
from .flights import Leg
from .result import MissionResult, UavTour
from .separation import SeparationModel
from .separation_check import separation_summary, Track


class MissionRecord:
    """
    Tours, detections and counts of one mission.

    :param pipe_map: the PipeMap.
    :param depot: grid (row, col) of the depot.
    :param energy_model: the EnergyModel (for the energy of relaunches and losses).
    :param uav_names: the fleet's names, in index order.
    :param pads: (U, 2) pads (m), for the bounds (None: at the depot).
    :param separation: the SeparationModel the flights are measured with (None: the
        default); legs with a ``path`` are tracked for it.

    """

    def __init__(self, pipe_map, depot: Sequence[int], energy_model: EnergyModel,
                 uav_names: Sequence[str], pads=None,
                 separation: Optional[SeparationModel] = None):
        self.map = pipe_map
        self.depot = (int(depot[0]), int(depot[1]))
        self.depot_xy = pipe_map.cell_to_xy(*self.depot)
        self.energy_model = energy_model
        self.tours: List[UavTour] = [UavTour(str(name)) for name in uav_names]
        self.detections = {}          # defect cell -> (time s, uav)
        self.makespan = 0.0           # s, the last inspection
        self.decisions = 0            # decisions taken (a lost UAV's unanswered turn too)
        self._status: List[Optional[Tuple[str, int]]] = [None] * len(self.tours)
        self.separation = separation or SeparationModel()
        self.pads = [] if pads is None else np.asarray(pads, dtype=float).reshape(-1, 2).tolist()
        self.pad_offset = float(np.max(np.hypot(*(np.asarray(self.pads).reshape(-1, 2)
                                                  - self.depot_xy).T), initial=0.0))
        self.tracks = [Track() for _ in self.tours]

    def arrived(self, uav: int, cell: int, time: float, defect: bool) -> None:
        """Record that ``uav`` inspected ``cell`` at ``time`` (s) and whether it held a defect."""
        tour = self.tours[uav]
        tour.cells.append(int(cell))
        tour.times.append(float(time))
        self.makespan = float(time)
        if defect and cell not in self.detections:
            self.detections[int(cell)] = (float(time), int(uav))

    def flew(self, uav: int, leg: Leg) -> None:
        """Record a committed leg: its distance and energy, swap trips, a relaunch, the return."""
        tour = self.tours[uav]
        z = [p[2] for p in leg.path]
        up = float(np.abs(np.diff(z[:leg.pause_at + 1])).sum()) if leg.via_depot and z else 0.0
        climb = float(np.abs(np.diff(z)).sum()) if z else 0.0
        tour.legs.append([int(leg.cell), bool(leg.via_depot), float(leg.distance),
                          float(leg.hover), up, climb - up])
        if leg.path:
            self.tracks[uav].leg(leg.t_depart, leg.path, self.energy_model.speed,
                                 leg.t_arrive, leg.home, leg.pause, leg.pause_at,
                                 clock=self.separation)
        if leg.home:
            tour.return_distance = float(leg.distance)
            return
        em = self.energy_model
        if leg.relaunch:      # its flight home became part of the mission, on a fresh battery
            tour.distance += tour.return_distance
            tour.energy += em.energy(tour.return_distance)
            tour.return_distance = 0.0
            tour.waypoints.append(-1)
            tour.swaps += 1
        if leg.via_depot:
            tour.swaps += 1
            tour.waypoints.append(-1)
        tour.waypoints.append(int(leg.cell))
        tour.distance += leg.distance
        tour.energy += leg.energy

    def lost(self, uav: int, time: float, unflown: float) -> None:
        """Record (once) that ``uav`` was lost at ``time`` (s); its ``unflown`` m do not count."""
        tour = self.tours[uav]
        if tour.lost_at is not None:
            return
        tour.lost_at = float(time)
        self.tracks[uav].stop(float(time))
        if unflown:
            tour.distance -= unflown
            tour.energy -= self.energy_model.energy(unflown)

    def status(self, uav: int, time: float, status: Optional[Sequence]) -> None:
        """Record ``uav``'s (role, zone) at ``time`` (s) if it changed; None: no roles."""
        if status is None:          # no roles now: a later role counts as a change
            self._status[uav] = None
            return
        if tuple(status) == self._status[uav]:
            return
        status = (str(status[0]), int(status[1]))
        self._status[uav] = status
        self.tours[uav].roles.append([float(time), status[0], status[1]])

    def result(self, *, planner: str, config, severity: str = '',
               defect_cells: Optional[Iterable[int]] = None, planning_time: float = 0.0,
               decision_time: float = 0.0, wall_time: float = 0.0) -> MissionResult:
        """
        Build the MissionResult of this record.

        :param defect_cells: every hidden defect (those not found get time NaN and
            UAV -1); None lists only the defects found.

        """
        cells = sorted(self.detections) if defect_cells is None else \
            sorted({int(c) for c in defect_cells})
        defects = []
        for cell in cells:
            t, by = self.detections.get(cell, (math.nan, -1))
            row, col = self.map.cells[cell]
            defects.append({
                'cell': int(cell), 'row': int(row), 'col': int(col), 'time': float(t),
                'uav': int(by),
                'depot_distance': float(np.hypot(*(self.map.xy[cell] - self.depot_xy))),
            })
        return MissionResult(
            planner=planner, map_name=self.map.name, n_cells=self.map.n_cells,
            n_uavs=len(self.tours), severity=severity, seed=int(config.seed),
            cell_size=self.map.resolution, speed=self.energy_model.speed,
            depot=list(self.depot), defects=defects, tours=self.tours,
            planning_time=float(planning_time), decision_time=float(decision_time),
            decisions=self.decisions, wall_time=float(wall_time),
            makespan=float(self.makespan), config=config.as_dict(),
            network_bounds=network_bounds(self.map.xy, self.depot_xy, self.map.resolution,
                                          len(self.tours), self.energy_model,
                                          pad_offset=self.pad_offset),
            separation=separation_summary(self.tracks, self.separation,
                                          [t.name for t in self.tours]), pads=self.pads)

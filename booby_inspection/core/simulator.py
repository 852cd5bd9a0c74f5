"""
Deterministic discrete-event mission simulator (ROS-free).

All UAVs start at the depot at t = 0. The next event is always the earliest
arrival (ties: lowest UAV index). On an arrival the UAV inspects its cell (after
``dwell`` s), the planner is told what it saw, and the planner picks the UAV's
next target; UAVs that were told to WAIT are asked again, in index order, after
every event. Flights are straight lines at constant speed; the battery rule of
:mod:`.energy` inserts depot swap trips. The mission ends when every network
cell is inspected; each UAV then flies back to the depot (reported apart).

``run_mission`` blocks until the mission ends; it takes about 10-50 us of
simulator time per inspected cell plus the planner's own time.
"""

import heapq
import time as _time

import numpy as np

from .energy import EnergyModel
from .policy import FINISH, FleetView, LOST, MissionContext, WAIT
from .result import MissionResult, UavTour
from .world import World, WorldRuleError


class SimulationStuck(RuntimeError):
    """Every UAV waits, none flies, and cells remain: a planner that cannot finish."""


def planner_rng(seed):
    """Return the planner's numpy Generator for mission ``seed`` (independent of the defects')."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), 0xB00B1]))


class Simulator:
    """
    One mission: a map, its depot, hidden defects, a policy and a fleet size.

    :param pipe_map: the PipeMap.
    :param depot: grid (row, col) of the depot (need not be a network cell).
    :param defect_cells: network indices of the hidden defects.
    :param policy: a :class:`~.policy.Policy`.
    :param config: a MissionConfig (energy, seed, planner parameters).
    :param n_uavs: fleet size U (default ``config.uavs``).
    :param uav_names: names for reports (default cf1..cfU).
    :param severity: label recorded in the result.
    :param failures: failure schedule ``{uav: time s}``: the UAV stops dead then.
    :param loss_detection_delay: s from a loss until the fleet learns of it
        (default ``config.loss_detection_delay``).
    :param loss_source: optional callable(now) -> UAV indices found lost at sim time
        ``now`` (s), polled before every event (runtime-detected losses, e.g. a
        heartbeat timeout over ROS; must be cheap and thread-safe). A UAV it names is
        lost at ``now`` exactly as a failure-schedule entry ``{uav: now}``; so is a UAV
        whose ``policy.decide`` returns ``LOST``.

    """

    def __init__(self, pipe_map, depot, defect_cells, policy, config, n_uavs=None,
                 uav_names=None, severity='', failures=None, loss_detection_delay=None,
                 loss_source=None):
        self.map = pipe_map
        self.depot = (int(depot[0]), int(depot[1]))
        self.depot_xy = pipe_map.cell_to_xy(*self.depot)
        self.policy = policy
        self.config = config
        self.n = int(n_uavs if n_uavs is not None else config.uavs)
        if self.n < 1:
            raise ValueError('a mission needs at least one UAV')
        self.names = list(uav_names) if uav_names else [f'cf{i + 1}' for i in range(self.n)]
        self.severity = severity
        mask = np.zeros(pipe_map.n_cells, dtype=bool)
        mask[np.asarray(defect_cells, dtype=np.int64)] = True
        self.world = World(pipe_map, mask)
        self.energy_model = EnergyModel.from_config(config)
        self.fleet = FleetView(pipe_map, self.depot, self.n)
        self.failures = {int(u): float(t) for u, t in (failures or {}).items()}
        for u, t in self.failures.items():
            if not 0 <= u < self.n or not t >= 0:
                raise ValueError(f'failure schedule entry {u}: {t} needs a UAV index in '
                                 f'0..{self.n - 1} and a time >= 0 s')
        self.loss_detection_delay = float(
            config.loss_detection_delay if loss_detection_delay is None
            else loss_detection_delay)
        self.loss_source = loss_source

    def run(self):
        """Fly the whole mission; returns a MissionResult (blocks)."""
        wall0 = _time.perf_counter()
        n = self.n
        world = self.world
        em = self.energy_model
        tours = [UavTour(name) for name in self.names]
        energy = np.full(n, em.capacity)
        target = np.full(n, -1, dtype=np.int64)
        leg = np.zeros((n, 3))  # start time s, arrival time s, distance m of the current leg
        alive = np.ones(n, dtype=bool)
        done = np.zeros(n, dtype=bool)
        last_status = [None] * n
        events = []
        waiting = set()
        decision_time = 0.0
        decisions = 0
        makespan = 0.0

        ctx = MissionContext(
            map=self.map, world=world, depot=self.depot, depot_xy=self.depot_xy,
            energy=em, n_uavs=n, rng=planner_rng(self.config.seed), config=self.config,
            fleet=self.fleet)
        t0 = _time.perf_counter()
        self.policy.reset(ctx)
        planning_time = _time.perf_counter() - t0

        def note_status(u, now):
            status = self.policy.status(u)
            if status != last_status[u]:
                last_status[u] = status
                if status is not None:
                    tours[u].roles.append([float(now), status[0], int(status[1])])

        home_at = np.zeros(n)  # s, when a finished UAV is back at the depot

        def finish(u, now):
            here = self.fleet.xy(u)
            tours[u].return_distance = float(np.hypot(*(here - self.depot_xy)))
            home_at[u] = now + em.flight_time(tours[u].return_distance)
            self.fleet.cell[u] = -1
            done[u] = True
            waiting.discard(u)

        def take_off_again(u, now):
            # A landed UAV re-tasked (after a loss): its flight home was part of the
            # mission after all, and it left with a fresh battery.
            tour = tours[u]
            tour.distance += tour.return_distance
            tour.energy += em.energy(tour.return_distance)
            tour.return_distance = 0.0
            tour.waypoints.append(-1)
            tour.swaps += 1
            energy[u] = em.capacity
            done[u] = False
            return max(now, home_at[u])

        def dispatch(u, now):
            nonlocal decision_time, decisions
            t = _time.perf_counter()
            choice = self.policy.decide(u, now)
            decision_time += _time.perf_counter() - t
            decisions += 1
            note_status(u, now)
            if choice == LOST:
                if alive[u]:
                    lose(u, now)
                return
            if choice == WAIT:
                waiting.add(u)
                return
            waiting.discard(u)
            if choice == FINISH:
                if not done[u]:
                    finish(u, now)
                return
            if done[u]:
                now = take_off_again(u, now)
            cell = int(choice)
            world.reserve(cell, u)
            here = self.fleet.xy(u)
            goal = self.map.xy[cell]
            via_depot, dist = em.plan_move(here, goal, self.depot_xy, energy[u])
            tour = tours[u]
            if via_depot:
                tour.swaps += 1
                tour.waypoints.append(-1)
                energy[u] = em.capacity - em.energy(float(np.hypot(*(goal - self.depot_xy))))
            else:
                energy[u] -= em.energy(dist)
            tour.waypoints.append(cell)
            tour.distance += dist
            tour.energy += em.energy(dist) + em.rate * em.dwell
            energy[u] -= em.rate * em.dwell
            if energy[u] < -1e-6:
                raise WorldRuleError(f'UAV {u} battery below zero ({energy[u]:.3f} J)')
            target[u] = cell
            self.fleet.cell[u] = cell  # in flight: known by where it is going
            arrival = now + em.flight_time(dist) + em.dwell
            leg[u] = (now, arrival, dist)
            heapq.heappush(events, (arrival, u, _ARRIVE))

        def lose(u, now):
            # The UAV stops dead: the unflown part of its leg is not counted.
            alive[u] = False
            done[u] = True
            waiting.discard(u)
            tours[u].lost_at = float(now)
            if target[u] >= 0 and leg[u, 1] > leg[u, 0]:
                unflown = leg[u, 2] * (leg[u, 1] - now) / (leg[u, 1] - leg[u, 0])
                tours[u].distance -= unflown
                tours[u].energy -= em.energy(unflown)
            heapq.heappush(events, (now + self.loss_detection_delay, u, _DETECT))

        def detect_loss(u, now):
            # The fleet learns of the loss: its reservation and roles are given back.
            if target[u] >= 0:
                world.release(int(target[u]), u)
                target[u] = -1
            t = _time.perf_counter()
            self.policy.on_uav_lost(u, now)
            nonlocal decision_time
            decision_time += _time.perf_counter() - t
            note_status(u, now)

        for u, t_fail in sorted(self.failures.items()):
            heapq.heappush(events, (t_fail, u, _FAIL))
        clock = 0.0  # s, the time of the last event (the loss source's notion of "now")
        for u in range(n):
            dispatch(u, 0.0)
        while True:
            if world.complete:
                break
            if self.loss_source is not None:
                for u in sorted({int(v) for v in self.loss_source(clock)}):
                    if 0 <= u < n and alive[u] and not done[u]:
                        lose(u, clock)
            if not events:
                if not alive.any():
                    raise SimulationStuck(f'{self.policy.name}: every UAV was lost with '
                                          f'{world.n_uninspected} cells uninspected')
                if waiting:
                    raise SimulationStuck(
                        f'{self.policy.name}: {world.n_uninspected} cells left, UAVs '
                        f'{sorted(waiting)} wait and none flies')
                raise SimulationStuck(f'{self.policy.name}: every UAV finished with '
                                      f'{world.n_uninspected} cells uninspected')
            now, u, kind = heapq.heappop(events)
            clock = now
            if kind == _FAIL:
                if not done[u]:  # a UAV already home and landed is not lost
                    lose(u, now)
                continue
            if kind == _DETECT:
                detect_loss(u, now)
                # Waiting UAVs, and landed ones, may now have work.
                for w in range(n):
                    if alive[w] and (w in waiting or done[w]):
                        dispatch(w, now)
                continue
            if not alive[u]:
                continue  # the arrival of a UAV lost on the way never happens
            cell = int(target[u])
            target[u] = -1
            self.fleet.cell[u] = cell
            defect = world.inspect(cell, u, now)
            tours[u].cells.append(cell)
            tours[u].times.append(float(now))
            makespan = now
            t = _time.perf_counter()
            self.policy.on_inspected(u, cell, defect, now)
            decision_time += _time.perf_counter() - t
            if world.complete:
                break
            dispatch(u, now)
            for w in sorted(waiting):
                if w in waiting:
                    dispatch(w, now)
        # Mission over. No flight of a live UAV is pending: each targets an uninspected cell.
        for u in range(n):
            if not done[u]:
                note_status(u, makespan)
                finish(u, makespan)

        cells, times, by = world.detections()
        defects = []
        for c, t_det, b in zip(cells.tolist(), times.tolist(), by.tolist()):
            row, col = self.map.cells[c]
            defects.append({
                'cell': int(c), 'row': int(row), 'col': int(col),
                'time': float(t_det), 'uav': int(b),
                'depot_distance': float(np.hypot(*(self.map.xy[c] - self.depot_xy))),
            })
        return MissionResult(
            planner=self.policy.name, map_name=self.map.name, n_cells=self.map.n_cells,
            n_uavs=n, severity=self.severity, seed=int(self.config.seed),
            cell_size=self.map.resolution, speed=em.speed, depot=list(self.depot),
            defects=defects, tours=tours, planning_time=planning_time,
            decision_time=decision_time, decisions=decisions,
            wall_time=_time.perf_counter() - wall0, makespan=float(makespan),
            config=self.config.as_dict())


_FAIL, _ARRIVE, _DETECT = 0, 1, 2


def run_mission(pipe_map, depot, defect_cells, policy, config, **kwargs):
    """Build a :class:`Simulator` and run it; returns the MissionResult (blocks)."""
    return Simulator(pipe_map, depot, defect_cells, policy, config, **kwargs).run()

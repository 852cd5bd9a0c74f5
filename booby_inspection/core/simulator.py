"""
The in-process mission simulator (ROS-free): a policy flying a mission on the engine.

:class:`Simulator` drives a :class:`~.engine.MissionEngine` with simulated flights
and a :class:`~.policy.Policy` in one process: on every turn the policy is told
the UAV's own arrival (``on_inspected``) and decides; on every loss the fleet
learns of, ``on_uav_lost``. The ROS ``world`` node drives the same engine with
the decisions of the ``uav`` nodes, so both give the same MissionResult.

``run`` blocks until the mission ends; it takes about 10-15 us of engine time per
decision plus the planner's own time. The planner's calls are timed twice: wall
clock (``planning_time``, ``decision_time``) and the thread's CPU clock
(``planner_cpu_time``, which other processes on the machine do not inflate).
"""

import time as _time

import numpy as np

from .engine import LossDetected, MissionEngine, MissionOver, SimulationStuck, Turn
from .result import MissionResult

__all__ = ['planner_rng', 'run_mission', 'SimulationStuck', 'Simulator']


def planner_rng(seed: int) -> np.random.Generator:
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
        ``now`` (s), polled before every event (runtime-detected losses; must be
        cheap). A UAV it names is lost at ``now`` exactly as a failure-schedule entry
        ``{uav: now}``; so is a UAV whose ``policy.decide`` returns ``LOST``.
    :param pads: (U, 2) pads (m); default: laid out around the depot (:mod:`.pads`).

    """

    def __init__(self, pipe_map, depot, defect_cells, policy, config, n_uavs=None,
                 uav_names=None, severity='', failures=None, loss_detection_delay=None,
                 loss_source=None, pads=None):
        self.policy = policy
        self.severity = severity
        self.engine = MissionEngine(pipe_map, depot, defect_cells, config, n_uavs=n_uavs,
                                    uav_names=uav_names, failures=failures,
                                    loss_detection_delay=loss_detection_delay,
                                    loss_source=loss_source, pads=pads)

    def run(self, progress=None) -> MissionResult:
        """
        Fly the whole mission; returns a MissionResult (blocks).

        :param progress: optional callable ``(inspected, n_cells)`` called after each
            inspection (cells; it must be cheap).
        """
        clock, cpu = _time.perf_counter, _time.thread_time
        wall0 = clock()
        engine, policy = self.engine, self.policy
        t0, c0 = clock(), cpu()
        policy.reset(engine.context(planner_rng(engine.config.seed)))
        planning_time = clock() - t0
        cpu_time = cpu() - c0
        decision_time = 0.0
        while True:
            try:
                step = engine.step()
            except SimulationStuck as exc:
                raise SimulationStuck(f'{policy.name}: {exc}') from None
            t, c = clock(), cpu()
            if isinstance(step, Turn):
                if step.arrival is not None:
                    policy.on_inspected(step.uav, step.arrival.cell, step.arrival.defect,
                                        step.time)
                    if progress is not None:
                        world = engine.world
                        progress(world.map.n_cells - world.n_uninspected, world.map.n_cells)
                choice = policy.decide(step.uav, step.time)
                swap = choice >= 0 and policy.swap_first(step.uav)
                decision_time += clock() - t
                cpu_time += cpu() - c
                engine.decide(step.uav, choice, policy.status(step.uav), swap)
            elif isinstance(step, LossDetected):
                policy.on_uav_lost(step.uav, step.time)
                decision_time += clock() - t
                cpu_time += cpu() - c
                engine.record_status(step.uav, policy.status(step.uav))
            elif isinstance(step, MissionOver):
                if step.arrival is not None:
                    policy.on_inspected(step.arrival.uav, step.arrival.cell,
                                        step.arrival.defect, step.time)
                    decision_time += clock() - t
                    cpu_time += cpu() - c
                if progress is not None:
                    progress(engine.world.map.n_cells, engine.world.map.n_cells)
                for leg in step.returns:        # the roles of the UAVs still out, at the end
                    engine.record_status(leg.uav, policy.status(leg.uav))
                break
            else:   # Idle: only reported flights wait for anything
                raise RuntimeError(f'the simulated mission went idle ({step})')
        result = engine.result(policy.name, severity=self.severity,
                               planning_time=planning_time, decision_time=decision_time,
                               wall_time=clock() - wall0)
        result.planner_cpu_time = cpu_time
        return result


def run_mission(pipe_map, depot, defect_cells, policy, config, **kwargs) -> MissionResult:
    """Build a :class:`Simulator` and run it; returns the MissionResult (blocks)."""
    return Simulator(pipe_map, depot, defect_cells, policy, config, **kwargs).run()

"""
A leg's flight under the battery rule and the airspace: its route, hold, climbs and energy.

The engine's planning of one committed leg (ROS-free, changes nothing): the battery
rule of :meth:`~.energy.EnergyModel.plan_move` from the UAV's pad, the airspace's
departure and crossing layer (:class:`~.airspace.Airspace`), and the energy they cost
(hovering in place while held, climbs flown); a hold or a climb that would break the
rule turns the leg into a swap at the pad first. Units: m, s, J.
"""

from typing import Tuple

import numpy as np

from .world import WorldRuleError


def plan_flight(em, rule, airspace, uav: int, here, pad, goal, start: float, left: float,
                landed: bool, swap: bool) -> Tuple:
    """
    Return the flight of ``uav`` from ``here`` to ``goal`` (m) leaving from ``start`` (s).

    :param em: the flown EnergyModel; ``rule``: the battery rule's (its reserve keeps
        the separation's share).
    :param left: J in the battery now; ``landed``: on its pad (holding there is free; it
        takes off first).
    :param swap: a planned swap at the pad first.
    :returns: ``(via pad, distance m, J left after the dwell, path, t_depart s, J
        hovered, s paused on the pad, the pad's path index)``.
    :raises WorldRuleError: if the battery would run empty.
    :raises ConfigError: if ``goal`` is beyond a full battery's range from the pad.
    """
    via_depot, dist = rule.plan_move(here, goal, pad, left, swap)
    clock = airspace.model      # the leg's time: climbs and take-offs beyond length / speed
    pause, pause_at = 0.0, -1
    if not via_depot:
        path, leave = airspace.plan(uav, [here, goal], start, em.speed, up=landed)
        hover = 0.0 if landed else em.rate * (leave - start)
        climb = float(np.abs(np.diff(path[:, 2])).sum())
        energy = left - hover - em.energy(dist + climb) - em.rate * clock.extra_s(path, em.speed)
        back = em.energy(float(np.hypot(*(goal - pad)))) + rule.reserve + em.rate * em.dwell
        if (hover or climb) and energy + 1e-9 < back:
            # the hold or the climb would break the battery rule: swap at the pad first
            via_depot = True
            dist = float(np.hypot(*(here - pad)) + np.hypot(*(goal - pad)))
    if via_depot:
        path, leave, pause, pause_at = airspace.plan_via(uav, here, pad, goal, start, em.speed,
                                                         up=landed)
        hover = 0.0 if landed else em.rate * (leave - start)
        up = float(np.abs(np.diff(path[:pause_at + 1, 2])).sum())
        climb = float(np.abs(np.diff(path[:, 2])).sum())
        out = float(np.hypot(*(here - pad)))
        out_s = clock.extra_s(path[:pause_at + 1], em.speed)
        back_s = clock.extra_s(path[pause_at:], em.speed)
        if left - hover - em.energy(out + up) - em.rate * out_s < -1e-6:
            raise WorldRuleError(f'UAV {uav} battery would run empty holding for the '
                                 f'airspace ({hover:.1f} J hovered): raise '
                                 'separation_reserve')
        energy = em.capacity - em.energy(float(np.hypot(*(goal - pad))) + climb - up) - \
            em.rate * back_s
    energy -= em.rate * em.dwell
    if energy < -1e-6:
        raise WorldRuleError(f'UAV {uav} battery below zero ({energy:.3f} J)')
    return via_depot, dist + climb, energy, path, leave, hover, pause, pause_at

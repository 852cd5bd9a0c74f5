"""
The steps a real-time backend flies for one planned leg (ROS-free, no rule of its own).

:func:`path_steps` turns a decision's ``flight`` (the airspace's ``path``, ``epoch_depart``,
``pause``, ``pause_at``, ``return``) into the backend's steps: ``('wait_until', wall s)``,
``('take_off', z m)`` where the path leaves the floor, ``('go_to', (x, y, z, s, m))`` with
the plan's duration (``settings.clock``: the core's ``SeparationModel.times``) and the
distance within which it counts as passed, ``('land', None)`` where the path reaches the
floor, and the wait on the pad of a swap until the plan's time to take off again.
Units: m, s.
"""

from typing import List, Tuple


def path_steps(flight, settings, on_ground: bool) -> List[Tuple]:
    """
    Return the steps of ``flight`` for a backend with ``settings`` (CrazyswarmSettings).

    ``on_ground``: the robot stands on its pad (a path starting in the air takes off
    first). Non-blocking.
    """
    points = [tuple(float(v) for v in p) for p in flight['path']]
    clock = settings.clock
    times = clock(points) if clock else None       # the plan's s at each point
    floor = settings.floor + 1e-6
    wait = ('wait_until', float(flight.get('epoch_depart', 0.0)))
    steps = [wait] + ([('take_off', points[0][2])] if on_ground and points[0][2] > floor else [])
    pause_at, landed = int(flight.get('pause_at', -1)), False
    for i, point in enumerate(points[1:], 1):
        if point[2] <= floor:                       # the plan's landing on the pad
            steps.append(('land', None))
        elif points[i - 1][2] <= floor:             # ... and its take-off from it
            steps.append(('take_off', point[2]))
        elif times is not None:                     # in the plan's time (climbs)
            close = settings.waypoint_tolerance if i < len(points) - 1 else \
                settings.tolerance
            steps.append(('go_to', point + (float(times[i] - times[i - 1]), close)))
        else:
            steps.append(('go_to', point))
        landed = point[2] <= floor
        if i == pause_at:     # on the pad until the plan's time to take off again
            pause = float(flight.get('pause', 0.0))
            up_at = float(flight.get('epoch_depart', 0.0)) + pause + (
                float(times[i]) if times is not None else 0.0)
            wait_for = [('wait_for', pause) if times is None else ('wait_until', up_at)]
            steps += wait_for if landed else [('land', None)] + wait_for + [
                ('take_off', point[2])]
    if flight.get('return') and not landed:
        steps.append(('land', None))
    return steps

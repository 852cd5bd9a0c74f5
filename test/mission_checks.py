"""Invariant checks on a finished mission, shared by the core and planner tests."""

import math

import numpy as np


def replay_energy(result, pipe_map, energy_model):
    """Re-fly every tour's legs; return the lowest battery level (J) ever reached."""
    depot_xy = pipe_map.cell_to_xy(*result.depot)
    lowest = energy_model.capacity
    for u, tour in enumerate(result.tours):
        pad = np.asarray(result.pads[u]) if result.pads else depot_xy
        if tour.legs:
            lowest = min(lowest, _replay_legs(tour, pad, pipe_map, energy_model))
            continue
        here = pad
        level = energy_model.capacity
        for cell in tour.waypoints:
            goal = pad if cell < 0 else pipe_map.xy[cell]
            level -= energy_model.energy(math.dist(here, goal))
            lowest = min(lowest, level)
            if cell < 0:
                level = energy_model.capacity
            else:
                level -= energy_model.rate * energy_model.dwell
                lowest = min(lowest, level)
                # After any arrival the UAV must still be able to get home.
                back = energy_model.energy(math.dist(goal, pad))
                lowest = min(lowest, level - back)
            here = goal
    return lowest


def _replay_legs(tour, pad, pipe_map, em):
    """Re-fly one tour's legs from its pad: geometry, plus the hovering and climbs recorded."""
    here, level, lowest = pad, em.capacity, em.capacity
    for cell, via, distance, hover, up, down in tour.legs:
        goal = pad if cell < 0 else pipe_map.xy[cell]
        flat = math.dist(here, pad) + math.dist(pad, goal) if via else math.dist(here, goal)
        assert math.isclose(distance, flat + up + down, rel_tol=1e-9, abs_tol=1e-6), \
            'a leg is not the straight flight (with its climbs) it says it is'
        assert hover >= 0 and up >= 0 and down >= 0
        level -= hover
        if via:
            level -= em.energy(math.dist(here, pad) + up)
            lowest = min(lowest, level)
            level = em.capacity - em.energy(math.dist(pad, goal) + down)
        else:
            level -= em.energy(flat + down)
        lowest = min(lowest, level)
        if cell < 0:
            level = em.capacity        # landed on its pad: a relaunch takes a fresh battery
        else:
            level -= em.rate * em.dwell
            # After any arrival the UAV must still be able to get home.
            lowest = min(lowest, level, level - em.energy(math.dist(goal, pad)))
        here = goal
    return lowest


def assert_mission_invariants(result, pipe_map, defect_cells, energy_model):
    """Exactly-once, every defect found, no shared cell, battery never empty."""
    visited = np.concatenate([np.asarray(t.cells, dtype=np.int64) for t in result.tours])
    assert np.array_equal(np.sort(visited), np.arange(pipe_map.n_cells)), 'not exactly-once'
    flown = []
    for t in result.tours:
        reached = [c for c in t.waypoints if c >= 0]
        if t.lost_at is not None and reached and (not t.cells or reached[-1] != t.cells[-1]):
            reached = reached[:-1]  # lost on the way: that cell was never reached
        flown.extend(reached)
    assert len(flown) == len(set(flown)) == pipe_map.n_cells, 'a cell was targeted twice'
    assert sorted(d['cell'] for d in result.defects) == sorted(int(c) for c in defect_cells)
    assert all(math.isfinite(d['time']) for d in result.defects), 'a defect was not found'
    by_cell = {c: (u, t) for u, tour in enumerate(result.tours)
               for c, t in zip(tour.cells, tour.times)}
    for d in result.defects:
        assert by_cell[d['cell']] == (d['uav'], d['time'])
    assert replay_energy(result, pipe_map, energy_model) >= -1e-6, 'battery ran empty'
    for tour in result.tours:
        assert all(b >= a for a, b in zip(tour.times, tour.times[1:])), 'time went backwards'
        assert tour.swaps == sum(1 for c in tour.waypoints if c < 0)

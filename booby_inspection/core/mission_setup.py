"""
Everything a mission needs from a config: map, depot, defect scenario, checks.

Shared by the CLI (in-process runs, sweeps) and the ROS nodes, so both build the
very same world from the same config and seed.
"""

from dataclasses import dataclass

from .config import resolve_path
from .defects import load_presets, make_scenario
from .energy import EnergyModel
from .errors import MapError
from .map_io import load_map, read_map_depot
from .pipe_map import check_depot, check_reachable


@dataclass
class MissionSetup:
    """A loaded mission: config, map, depot (row, col), defect scenario, energy model."""

    config: object
    map: object  # noqa: A003
    depot: tuple
    scenario: object
    energy: object
    map_path: str


def load_mission(config, depot=None):
    """
    Load the map, depot and scenario that ``config`` (a MissionConfig) names (blocks on I/O).

    The depot is ``depot`` if given, else ``config.depot`` unless that is
    (-1, -1), which means the map YAML's own ``depot`` key.
    """
    map_path = resolve_path(config.map)
    pipe_map = load_map(map_path)
    if depot is None:
        depot = tuple(config.depot)
        if depot[0] < 0 and depot[1] < 0:
            depot = read_map_depot(map_path)
            if depot is None:
                raise MapError(f'map {map_path} has no depot key: give the depot '
                               '(config depot: [row, col] or --depot ROW COL)')
    depot = check_depot(pipe_map, depot)
    energy = EnergyModel.from_config(config)
    check_reachable(pipe_map, depot, energy.max_radius)
    scenario = mission_scenario(pipe_map, config)
    return MissionSetup(config=config, map=pipe_map, depot=depot, scenario=scenario,
                        energy=energy, map_path=map_path)


def mission_scenario(pipe_map, config):
    """Return the seeded defect Scenario that ``config`` names on ``pipe_map`` (blocks on I/O)."""
    presets = load_presets(resolve_path(config.scenarios_file))
    return make_scenario(pipe_map, config.severity, config.seed, presets)


def mission_defects(pipe_map, config):
    """Return the hidden defect cells of :func:`mission_scenario`."""
    return mission_scenario(pipe_map, config).defects

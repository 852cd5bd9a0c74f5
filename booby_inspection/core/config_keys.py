"""
The parameter names a mission config file may hold, and the check that refuses others.

A key no node and no planner reads is almost always a typo (``uav: 4`` for
``uavs: 4``) that would otherwise be silently ignored, by the CLI and by rclpy
alike; it is an error, with the closest known name suggested. The known names are
the parameter registry's (:mod:`.param_registry`: the nodes', the planners' and the
mission's); test/ros/test_config_keys.py checks them against what nodes and planners
declare.
"""

import difflib

from .errors import ConfigError
from .param_registry import known_keys, MISSION, PARAMS, PLANNERS, ROS_KEYS, ROS_PREFIXES

# Declared by the nodes besides the mission parameters (derived from the registry).
NODE_KEYS = frozenset(p.name for p in PARAMS if MISSION not in p.readers
                      and not p.name.startswith(tuple(f'{n}.' for n in PLANNERS)))
# The planners' parameters (``aco.*``, ``pso.*``, ``minmax.*``).
PLANNER_KEYS = frozenset(p.name for p in PARAMS
                         if p.name.startswith(tuple(f'{n}.' for n in PLANNERS)))
__all__ = ['check_keys', 'known_keys', 'NODE_KEYS', 'PLANNER_KEYS', 'ROS_KEYS']


def check_keys(path, params):
    """
    Raise ConfigError naming the first parameter of ``params`` that nothing reads.

    :param path: the config file, for the message.
    :param params: flat ``{name: value}`` from the file.
    """
    known = known_keys()
    for name in params:
        if name in known or name.startswith(ROS_PREFIXES):
            continue
        close = difflib.get_close_matches(name, sorted(known), n=1)
        hint = f'; did you mean {close[0]!r}?' if close else ''
        raise ConfigError(f'config {path}: unknown parameter {name!r}{hint} (no node or '
                          'planner reads it)')

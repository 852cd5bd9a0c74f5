"""
Planner registry: name -> factory taking the flat parameter dict (``aco.*``, ``pso.*``...).

``make_planner('aco', params)`` builds a fresh Policy; the CLI, the benchmarks and
the ROS nodes all go through it, so a planner name means the same everywhere.
"""

from .aco import AcoPolicy
from .booby import BoobyPolicy
from .minmax import MinmaxPolicy
from .opportunistic import OpportunisticPolicy
from .pso import PsoPolicy
from .random_walk import RandomPolicy
from ..errors import ConfigError


def _booby(params=None):
    return BoobyPolicy()  # reads its parameters from the mission config in reset()


def _ota(params=None):
    return OpportunisticPolicy()


def _random(params=None):
    return RandomPolicy()


PLANNERS = {
    'ota': _ota,
    'random': _random,
    'aco': AcoPolicy,
    'pso': PsoPolicy,
    'booby': _booby,
    'minmax': MinmaxPolicy,
}


def make_planner(name, params=None):
    """
    Build a new Policy for planner ``name`` configured from flat ``params`` (None = defaults).

    :raises ConfigError: for an unknown name (the message lists the known ones).

    """
    try:
        factory = PLANNERS[name]
    except (KeyError, TypeError):
        raise ConfigError(f'unknown planner {name!r}; known: '
                          f'{", ".join(sorted(PLANNERS))}') from None
    return factory(dict(params or {}))

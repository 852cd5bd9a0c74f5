"""
Planner registry: name -> factory taking the flat parameter dict (``aco.*``, ``pso.*``...).

``make_planner('aco', params)`` builds a fresh Policy; the CLI, the benchmarks and
the ROS nodes all go through it, so a planner name means the same everywhere.
"""

from typing import Any, Callable, Dict, Mapping, Optional

from .aco import AcoPolicy
from .booby import BoobyPolicy
from .minmax import MinmaxPolicy
from .opportunistic import OpportunisticPolicy
from .pso import PsoPolicy
from .random_walk import RandomPolicy
from ..errors import ConfigError
from ..policy import Policy

Params = Optional[Mapping[str, Any]]    #: flat planner parameters (``aco.*`` ...), None: defaults


def _booby(params: Params = None) -> BoobyPolicy:
    return BoobyPolicy()  # reads its parameters from the mission config in reset()


def _ota(params: Params = None) -> OpportunisticPolicy:
    return OpportunisticPolicy()


def _random(params: Params = None) -> RandomPolicy:
    return RandomPolicy()


#: name -> factory of a fresh Policy (a :class:`~..policy.Planner`)
PLANNERS: Dict[str, Callable[[Dict[str, Any]], Policy]] = {
    'ota': _ota,
    'random': _random,
    'aco': AcoPolicy,
    'pso': PsoPolicy,
    'booby': _booby,
    'minmax': MinmaxPolicy,
}


def make_planner(name: str, params: Params = None) -> Policy:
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

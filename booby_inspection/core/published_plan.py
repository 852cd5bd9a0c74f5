"""
The planners the ROS nodes fly, and a plan made once and flown by every replica (ROS-free).

``booby`` needs no plan: every replica builds its board and agents from central
control's zones and initial assignment. ``minmax`` plans its tours in ``reset``
(seconds of LKH), so over ROS central control plans once (:func:`make_plan`, the
same call and seed as the in-process :class:`~.planners.minmax.MinmaxPolicy`) and
publishes the plan's *fields*; every replica rebuilds the same policy from them
(:func:`restore_policy`) without planning. The fields, JSON-ready:

- ``planner``: its name; ``params``: its own parameters (``minmax.*`` without the
  prefix), so every replica re-balances and searches exactly as central control
  planned;
- ``plans``: one cell sequence per UAV (together, every network cell once);
  ``swaps``: per UAV the positions of its sequence before which it swaps its battery;
- ``checksum``: :func:`plan_checksum` of the above (the zone table names it too).

The nodes fly no other planner: the online baselines (ota, random) would need every
replica to run every UAV's choices, and aco/pso are not tested over ROS.
"""

import dataclasses
import hashlib
import importlib
import json
from typing import Any, Callable, cast, Dict, List, Mapping, TYPE_CHECKING

import numpy as np

from .errors import ConfigError

if TYPE_CHECKING:       # annotations only
    from .config import MissionConfig
    from .pipe_map import PipeMap
    from .planners.minmax import MinmaxPolicy
    from .policy import MissionContext

#: planners the ROS nodes fly
ROS_PLANNERS = ('booby', 'minmax')
#: planners whose plan central control makes and publishes: name -> (module, class); the
#: annotations below name their class (MinmaxPolicy: a Union once there are several)
PLANNED = {'minmax': ('.planners.minmax', 'MinmaxPolicy')}
PLAN_FIELDS = ('planner', 'params', 'plans', 'swaps')


class PlanError(ValueError):
    """Plan fields that are malformed, or not a plan of this map and fleet."""


def check_ros_planner(name: str) -> str:
    """Return ``name`` if the ROS nodes fly it; ConfigError (one line) otherwise."""
    if name in ROS_PLANNERS:
        return name
    from .planners.registry import PLANNERS
    if name in PLANNERS:
        raise ConfigError(f'planner {name!r}: the ROS nodes fly {" or ".join(ROS_PLANNERS)} '
                          f'only (fly {name} in-process: booby-inspection run --planner {name})')
    raise ConfigError(f'unknown planner {name!r}; the ROS nodes fly '
                      f'{" or ".join(ROS_PLANNERS)}')


def has_roles(name: str) -> bool:
    """Whether planner ``name`` reports (role, zone) statuses (booby; minmax has none)."""
    return name == 'booby'


def plan_checksum(fields: Mapping[str, Any]) -> str:
    """SHA-256 (hex, first 16 chars) of a plan's fields (``checksum`` itself left out)."""
    text = json.dumps([fields['planner'], fields['params'], fields['plans'],
                       [sorted(s) for s in fields['swaps']]], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def make_plan(pipe_map: 'PipeMap', config: 'MissionConfig', n_uavs: int, planner: str,
              params: Mapping[str, Any]) -> Dict[str, Any]:
    """
    Plan ``planner`` for the mission; return the plan's fields with their checksum.

    The policy is reset on the context a replica has (:func:`.replica.mission_context`,
    the planner's rng seeded from ``config.seed`` as in-process). Blocks for the
    planning (minmax: about 4-5 s of CPU on the default map).

    :param params: flat planner parameters (``minmax.tours`` ...); missing: defaults.
    :raises ConfigError: for a planner without a plan, or bad parameters.
    """
    if planner not in PLANNED:
        raise ConfigError(f'planner {planner!r} has no plan to publish')
    from .planners.registry import make_planner
    from .replica import mission_context
    policy = cast('MinmaxPolicy', make_planner(planner, dict(params)))    # one of PLANNED
    policy.reset(mission_context(pipe_map, config, n_uavs))
    fields: Dict[str, Any] = {
        'planner': planner, 'params': dataclasses.asdict(policy.params),
        'plans': [[int(c) for c in p] for p in policy.plans],
        'swaps': [sorted(int(s) for s in at) for at in policy.swaps]}
    fields['checksum'] = plan_checksum(fields)
    return fields


def _ints(values: object, what: str) -> List[int]:
    if not isinstance(values, list) or not all(
            type(v) is int and -2 ** 31 <= v < 2 ** 31 for v in values):
        raise PlanError(f'{what} must be a list of integers (cells, positions)')
    return values


def check_plan(fields: Mapping[str, Any], n_uavs: int, n_cells: int) -> Mapping[str, Any]:
    """
    Check plan ``fields`` for a fleet of ``n_uavs`` on ``n_cells`` cells; return them.

    :raises PlanError: unless the planner is one of :data:`PLANNED`, ``params`` a flat
        object, ``plans`` one sequence per UAV that together hold every cell exactly
        once, ``swaps`` per UAV distinct positions of its sequence, and the checksum
        that of the fields.
    """
    missing = [k for k in PLAN_FIELDS + ('checksum',) if k not in fields]
    if missing:
        raise PlanError(f'plan lacks {", ".join(missing)}')
    if fields['planner'] not in PLANNED:
        raise PlanError(f'plan of planner {fields["planner"]!r:.40}, not one of '
                        f'{", ".join(PLANNED)}')
    params = fields['params']
    if not isinstance(params, dict) or not all(
            isinstance(v, (int, float, str, bool)) for v in params.values()):
        raise PlanError('plan params must be an object of plain values')
    plans, swaps = fields['plans'], fields['swaps']
    if not isinstance(plans, list) or len(plans) != n_uavs:
        raise PlanError(f'plan needs {n_uavs} sequences, one per UAV')
    if not isinstance(swaps, list) or len(swaps) != n_uavs:
        raise PlanError(f'plan needs {n_uavs} swap lists, one per UAV')
    cells = np.asarray([c for u, p in enumerate(plans) for c in _ints(p, f'plan of UAV {u}')],
                       dtype=np.int64)
    in_range = cells.size == 0 or (cells.min() >= 0 and cells.max() < n_cells)
    if not in_range or not np.array_equal(np.bincount(cells, minlength=n_cells),
                                          np.ones(n_cells)):
        raise PlanError(f'plan sequences do not hold each of the {n_cells} cells exactly once')
    for u, (p, at) in enumerate(zip(plans, swaps)):
        at = _ints(at, f'swaps of UAV {u}')
        if len(set(at)) != len(at) or any(not 0 <= s < len(p) for s in at):
            raise PlanError(f'swaps of UAV {u} are not distinct positions of its sequence')
    if fields['checksum'] != plan_checksum(fields):
        raise PlanError('plan checksum does not match its fields')
    return fields


def restore_policy(ctx: 'MissionContext', fields: Mapping[str, Any]) -> 'MinmaxPolicy':
    """
    Return the policy of checked plan ``fields``, restored on ``ctx`` without planning.

    Imports only that planner's module (a uav process needs no LKH, no registry).

    :raises PlanError: if the parameters are not that planner's.
    """
    name = fields['planner']
    module, cls = PLANNED[name]
    policy_class: Callable[[Dict[str, Any]], 'MinmaxPolicy'] = getattr(
        importlib.import_module(module, __package__), cls)
    flat = {f'{name}.{k}': v for k, v in fields['params'].items()}
    try:
        policy = policy_class(flat)     # its parameters are read and validated
    except ConfigError as exc:
        raise PlanError(f'plan params: {exc}') from None
    if dataclasses.asdict(policy.params) != fields['params']:
        raise PlanError(f'plan params are not those of {name}: {sorted(fields["params"])}')
    policy.restore(ctx, fields['plans'], fields['swaps'])
    return policy

"""
What ``mission`` checks before it starts a node: its options, and each ``--node-param``.

A ``--node-param NODE:NAME:=VALUE`` must name a node of the mission and a parameter
that node declares, with a value of the parameter's type and within its range:
rclpy would otherwise ignore an unknown name silently, or end the node with a type
error mid-start. A float parameter given an integer (``turn_timeout:=3``) is passed
on as ``3.0``, which rclpy requires.
"""

import math

import yaml

from .checks import non_negative, positive
from ..core.errors import ConfigError

NODES = ('world', 'central_control', 'metrics', 'crazyflie_server', 'recorder')


def check_options(args):
    """Raise ConfigError for a mission option out of range (non-blocking)."""
    positive(args.timeout, '--timeout')
    positive(args.turn_timeout, '--turn-timeout')
    positive(args.heartbeat_timeout, '--heartbeat-timeout')
    non_negative(args.start_delay, '--start-delay')
    non_negative(args.real_time_factor, '--real-time-factor', '(sim s per wall s)')
    non_negative(args.end_grace, '--end-grace')
    if args.metrics_restarts < 0:
        raise ConfigError(f'--metrics-restarts must be >= 0, got {args.metrics_restarts}')
    if getattr(args, 'uav_processes', 0) < 0:
        raise ConfigError(f'--uav-processes must be >= 0, got {args.uav_processes}')
    if args.restarts < 0:
        raise ConfigError(f'--restarts must be >= 0, got {args.restarts}')
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        raise ConfigError(f'--domain-id must be in 0..232, got {args.domain_id}')
    if getattr(args, 'planner', None) is not None:
        from ..core.published_plan import check_ros_planner
        try:
            check_ros_planner(args.planner)
        except ConfigError as exc:
            raise ConfigError(f'--planner {args.planner}: {exc}') from None


def node_params():
    """Return ``{node: {name: Param}}`` of what each mission node declares (the registry's)."""
    from ..core import param_registry as registry
    common = {p.name: p for p in registry.mission_params()}
    common['use_sim_time'] = registry.Param('use_sim_time', False, 'sim time', ())
    return {node: dict(common, **{p.name: p for p in registry.node_params(node, own=True)})
            for node in ('world', 'central_control', 'metrics', 'uav') + NODES[3:]}


def parse_node_params(specs, uav_names):
    """
    Return ``{node: ['-p', 'NAME:=VALUE', ...]}`` from ``--node-param`` specs, checked.

    :param specs: the ``NODE:NAME:=VALUE`` strings.
    :param uav_names: the fleet's UAV names (nodes ``uav_<name>``).
    :raises ConfigError: naming the spec for an unknown node or parameter, or a bad value.
    """
    if not specs:
        return {}
    declared = node_params()
    nodes = NODES + tuple(f'uav_{n}' for n in uav_names)
    extra = {}
    for spec in specs:
        node, sep, param = spec.partition(':')
        name, sep2, text = param.partition(':=')
        if not sep or not sep2 or not name:
            raise ConfigError(f'--node-param {spec!r}: expected NODE:NAME:=VALUE')
        if node != 'all' and node not in nodes:
            raise ConfigError(f'--node-param {spec!r}: no node {node!r} in this mission; '
                              f'nodes: all, {", ".join(nodes)}')
        kinds = list(declared.values()) if node == 'all' else [
            declared['uav' if node.startswith('uav_') else node]]
        found = [k[name] for k in kinds if name in k]
        if not found:
            raise ConfigError(f'--node-param {spec!r}: node {node} has no parameter {name!r}')
        value = _check_value(spec, found[0], text)
        extra.setdefault(node, []).extend(['-p', f'{name}:={value}'])
    return extra


def _check_value(spec, param, text):
    """Return the value text to pass to rclpy; ConfigError if it does not fit ``param``."""
    try:
        value = yaml.safe_load(text) if text.strip() else ''
    except yaml.YAMLError:
        value = text
    default = param.default
    want = type(default).__name__
    ok = isinstance(value, type(default))
    if isinstance(default, bool) != isinstance(value, bool):
        ok = False
    elif isinstance(default, float) and isinstance(value, int):
        value, ok = float(value), True
        text = repr(value)
    elif isinstance(default, list):
        ok = isinstance(value, list)
    if ok and isinstance(value, float) and not math.isfinite(value):
        ok, want = False, 'finite float'
    if not ok:
        raise ConfigError(f'--node-param {spec!r}: {param.name} expects a {want} '
                          f'({param.text}), got {text!r}')
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        lo = -math.inf if param.lo is None else param.lo
        hi = math.inf if param.hi is None else param.hi
        if not lo <= value <= hi:
            raise ConfigError(f'--node-param {spec!r}: {param.name} must be in '
                              f'[{lo:g}, {hi:g}], got {value:g}')
    return text

"""
The parameter names a mission config file may hold, and the check that refuses others.

A key no node and no planner reads is almost always a typo (``uav: 4`` for
``uavs: 4``) that would otherwise be silently ignored, by the CLI and by rclpy
alike; it is an error, with the closest known name suggested. The names of the
nodes' own parameters and of the planners' are listed here (the core does not import
rclpy, and a uav process does not import the planners' scipy);
test/test_config_keys.py checks both lists against what nodes and planners declare.
"""

from dataclasses import fields
import difflib

from .errors import ConfigError

# Declared by the nodes (world, uav, metrics, central_control, crazyflie_server, recorder)
# besides the mission parameters: their PARAMS, the fleet file, the uav name and test faults.
NODE_KEYS = frozenset({
    'altitude', 'arrival_tolerance', 'battery_margin', 'climb_speed', 'clock_period',
    'coverage_every', 'drain', 'end_ack_timeout', 'end_linger', 'exit_on_end',
    'expect_metrics', 'faults', 'flight_backend', 'go_to_timeout_factor',
    'go_to_timeout_margin', 'heartbeat_period', 'heartbeat_timeout', 'leave_timeout',
    'log_period', 'max_speed', 'physics_rate', 'pose_period', 'pose_rate',
    'real_time_factor', 'report_period', 'result_file', 'retry_period', 'speed_tolerance',
    'stall_report', 'start_delay', 'start_timeout', 'status_rate', 'takeoff_duration',
    'trace_file', 'turn_timeout',
    'fleet_file', 'uav_name', 'uav_names', 'fault_injection', 'exit_at_decision',
    'hang_at_decision',
    'arrival_timeout', 'drain_window', 'journal', 'journal_fsync_period', 'resume',
    'exit_at_claim',
    'bag', 'foxglove_port', 'discovery_period', 'drain_time', 'drain_limit',
    'planner',
    'crashes',
})
# The planners' parameters (AcoParams, PsoParams, MinmaxParams fields; central_control
# declares the minmax ones, it plans minmax over ROS).
PLANNER_KEYS = frozenset({
    'aco.alpha', 'aco.ants', 'aco.balance', 'aco.balance_slack', 'aco.beta', 'aco.candidates',
    'aco.max_iterations', 'aco.patience', 'aco.q', 'aco.rho', 'aco.split',
    'pso.balance', 'pso.init', 'pso.max_iterations', 'pso.particles', 'pso.patience',
    'minmax.rounds', 'minmax.search_radius', 'minmax.tolerance', 'minmax.tours',
    'minmax.tsp_trials',
})
# Parameters every rclpy node has.
ROS_KEYS = frozenset({'use_sim_time', 'start_type_description_service'})
ROS_PREFIXES = ('qos_overrides.',)


def known_keys():
    """Return every parameter name a config file may hold (flat, ``aco.alpha`` style)."""
    from .config import MissionConfig
    return {f.name for f in fields(MissionConfig)} | NODE_KEYS | PLANNER_KEYS | ROS_KEYS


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

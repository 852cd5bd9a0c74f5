"""
The options of ``booby-inspection mission`` (argparse); a node's defaults where it has them.

``--turn-timeout``, ``--start-delay``, ``--heartbeat-timeout``, ``--real-time-factor``
and ``--fleet`` default to the parameters of the same meaning (world, fleet_file) in the
parameter registry (:mod:`booby_inspection.core.param_registry`).
"""

from .observers import add_observer_options
from ..core.param_registry import default
from ..progress import add_progress_option


def add_arguments(parser):
    """Register the mission options."""
    parser.add_argument('--config', default=None,
                        help='ROS parameter YAML (default: the bundled config/mission.yaml)')
    parser.add_argument('--uavs', type=int, default=None, help='fleet size U (default: config)')
    parser.add_argument('--planner', default=None,
                        help='the planner the fleet flies: booby or minmax (central_control '
                             'plans once and publishes the plan; default: the planner '
                             'of the config, booby); the other planners fly in-process only '
                             '(booby-inspection run)')
    parser.add_argument('--map', default=None, help='nav2 map YAML (default: config)')
    parser.add_argument('--depot', type=int, nargs=2, metavar=('ROW', 'COL'), default=None,
                        help='take-off grid cell (default: config)')
    parser.add_argument('--seed', type=int, default=None, help='mission seed (default: config)')
    parser.add_argument('--severity', default=None, help='defect severity (default: config)')
    parser.add_argument('--fleet', default=default('fleet_file'),
                        help='crazyflies.yaml-style fleet file (default %(default)s)')
    parser.add_argument('--out', default='mission_out',
                        help='output folder for result.json, mission.png, logs/ '
                             '(default mission_out)')
    parser.add_argument('--domain-id', type=int, default=None,
                        help='ROS_DOMAIN_ID for every node (default: $ROS_DOMAIN_ID or 0)')
    parser.add_argument('--timeout', type=float, default=900.0,
                        help='wall-time limit of the whole mission in s (default 900)')
    _add_world_options(parser)
    _add_supervision_options(parser)


def _add_world_options(parser):
    """Register the options passed to the world node (their defaults are its parameters')."""
    parser.add_argument('--turn-timeout', type=float, default=default('turn_timeout', 'world'),
                        help='wall s a UAV may take to answer its turn; one that still '
                             'heartbeats but does not answer is then lost (default '
                             '%(default)g)')
    parser.add_argument('--start-delay', type=float, default=default('start_delay', 'world'),
                        help='s between "every node ready" and the start, for observers to '
                             'discover the publishers (default %(default)g)')
    parser.add_argument('--heartbeat-timeout', type=float,
                        default=default('heartbeat_timeout', 'world'),
                        help='wall s without a uav heartbeat before that UAV is lost '
                             '(default %(default)g)')
    parser.add_argument('--real-time-factor', type=float,
                        default=default('real_time_factor', 'world'),
                        help='run at most this many sim s per wall s (default %(default)g: as '
                             'fast as possible)')


def _add_supervision_options(parser):
    """Register the options of the runner's supervision, hosting and output."""
    parser.add_argument('--metrics-restarts', type=int, default=3,
                        help='times a dead metrics node is restarted (default 3)')
    parser.add_argument('--restarts', type=int, default=3,
                        help='times a dead world or central_control is restarted (default 3; '
                             'simulated missions): the world goes on from its journal '
                             '(OUT/journal.log), central_control rebuilds its board from the '
                             'log')
    parser.add_argument('--resume', metavar='JOURNAL',
                        help='go on with the mission of the journal a crashed run left (its '
                             'OUT/journal.log; same map, seed and settings): every node starts '
                             'afresh and catches up from the log'),
    parser.add_argument('--node-param', action='append', default=[], metavar='NODE:NAME:=VALUE',
                        help='extra ROS parameter for one node (world, central_control, metrics, '
                             'uav_<name>) or "all", e.g. uav_cf2:stall_report:=1.0 '
                             '(repeatable)')
    parser.add_argument('--uav-processes', type=int, default=0, metavar='N',
                        help='host the uav nodes (one per UAV) in N processes of consecutive '
                             'UAVs (default 0: one process per 32 UAVs; N >= U: one process '
                             'per UAV); a process that dies loses exactly its UAVs')
    parser.add_argument('--shm', action='store_true',
                        help='let Fast DDS use shared memory between the nodes (default: UDP '
                             'loopback only, the bundled config/fastdds_localhost.xml profile '
                             'unless FASTRTPS_DEFAULT_PROFILES_FILE is set: a SIGKILLed '
                             'process can leave shared-memory ports that starve other readers; '
                             'with --shm at most 32 processes discover each other)')
    parser.add_argument('--enclaves', action='store_true',
                        help='SROS2: start each node with --enclave /booby/<node> (set '
                             'ROS_SECURITY_* yourself; see docs/robustness.md)')
    parser.add_argument('--backend', choices=('sim', 'crazyswarm'), default='sim',
                        help='sim (default): the world simulates every flight, on sim time; '
                             'crazyswarm: each uav flies its robot through a crazyflie_server '
                             'in real time (adds --params-file config/crazyswarm.yaml; needs '
                             'the crazyflie_interfaces types, scripts/build_interfaces)')
    parser.add_argument('--server', choices=('standin', 'external'), default='standin',
                        help='with --backend crazyswarm: start the stand-in crazyflie_server '
                             '(default), or use one already running (Crazyswarm2 with real '
                             'robots, launched by you on the same ROS_DOMAIN_ID)')
    parser.add_argument('--end-grace', type=float, default=None,
                        help='s the uav nodes get after the mission ends to finish (fly home '
                             'and land); then they are stopped (default 5, 60 with crazyswarm)')
    add_observer_options(parser)
    parser.add_argument('--no-png', action='store_true', help='do not draw mission.png')
    parser.add_argument('--quiet', action='store_true', help='print only the summary')
    add_progress_option(parser)

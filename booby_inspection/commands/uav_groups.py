"""
How ``mission`` hosts the fleet's uav nodes: how many processes, which UAVs each, their args.

The fleet is cut into ``--uav-processes`` processes of consecutive UAVs (sizes differ
by at most one; default: one process per :data:`UAVS_PER_PROCESS` UAVs, at least one).
A process hosting one UAV is started as today (``-p uav_name:=cf1``, child and log
``uav_cf1``); one hosting several gets ``-p uav_names:=[cf1, cf2, ...]`` (child and log
``uavs_<k>``, k from 1) and each UAV's ``--node-param uav_<name>:...`` in the node-name
form ``-p uav_<name>:NAME:=VALUE``. A group process that dies loses exactly its UAVs.
Larger groups cost less (each process applies every log entry, and a process answers its
waiting mates' turns ahead): at U = 64 on a 2-core machine the whole run took 98 s in 8
processes, 64 s in 2 and 60 s in 1; the default of 32 keeps a crash from losing more than
32 UAVs (docs/performance.md, "Answers ahead").

Discovery on one host: with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` a Fast DDS
participant announces itself on 127.0.0.1 to the ports of participant ids 0..31 only,
so participants beyond the 32nd of a domain never discover each other (docs/performance.md
has the measurement). :func:`discovery_env` points Fast DDS at the bundled profile
``config/fastdds_localhost.xml`` (a loopback-only UDP transport probing 120 ids).
"""

from dataclasses import dataclass
import math
import os
from typing import Dict, List, Sequence, Tuple

UAVS_PER_PROCESS = 32       # default grouping: this many UAVs per uav process (see below)
PROFILE = 'config/fastdds_localhost.xml'


@dataclass(frozen=True)
class UavProcess:
    """One uav process of the mission: its child name and the UAVs it hosts (fleet order)."""

    name: str
    members: Tuple[str, ...]

    def ros_args(self, extra: Dict[str, List[str]]) -> List[str]:
        """
        Return this process's own ``--ros-args`` (after the common ones).

        :param extra: the checked ``--node-param`` arguments by node
            (:func:`~.mission_checks.parse_node_params`); a single-UAV process gets its
            ``uav_<name>`` ones from the runner by its child name, as any node.
        """
        if len(self.members) == 1:
            name = self.members[0]
            return ['-p', f'uav_name:={name}', '-r', f'__node:=uav_{name}']
        out = ['-p', f'uav_names:=[{",".join(self.members)}]']
        for name in self.members:
            args = extra.get(f'uav_{name}', [])
            for flag, value in zip(args[::2], args[1::2]):
                out += [flag, f'uav_{name}:{value}']
        return out


def default_processes(n_uavs: int) -> int:
    """Return the default number of uav processes for a fleet of ``n_uavs``."""
    return max(1, math.ceil(n_uavs / UAVS_PER_PROCESS))


def group_fleet(names: Sequence[str], processes: int = 0) -> List[UavProcess]:
    """
    Cut the fleet ``names`` into ``processes`` processes of consecutive UAVs.

    :param processes: how many (0: :func:`default_processes`; more than the fleet: one
        per UAV).
    """
    n = len(names)
    count = min(n, processes or default_processes(n))
    size, rest = divmod(n, count)
    out, start = [], 0
    for k in range(count):
        members = tuple(names[start:start + size + (k < rest)])
        start += len(members)
        name = f'uav_{members[0]}' if len(members) == 1 else f'uavs_{k + 1}'
        out.append(UavProcess(name, members))
    return out


def discovery_env(env: Dict[str, str], shm: bool) -> Dict[str, str]:
    """
    Return ``env`` with the bundled Fast DDS profile set, unless the user set one or ``shm``.

    The profile replaces Fast DDS's builtin transports by one UDPv4 transport bound to
    127.0.0.1 that probes participant ids 0..119 (localhost discovery beyond 32
    participants); with ``shm`` (shared memory wanted) Fast DDS keeps its defaults.
    """
    from ..core.config import resolve_path
    out = dict(env)
    if not shm and not out.get('FASTRTPS_DEFAULT_PROFILES_FILE'):
        out['FASTRTPS_DEFAULT_PROFILES_FILE'] = os.path.abspath(resolve_path(PROFILE))
    return out

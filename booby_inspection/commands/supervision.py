"""
What the ``mission`` runner does when a child exits: its supervision policy as a table.

:data:`RESTARTS` says which exit of which child restarts it, within which budget (the
``mission`` option counting them) and what the runner says. Any other non-zero exit of
an :data:`ESSENTIAL` child (world, central_control, the stand-in server, metrics) is
fatal: the runner stops every child and exits 1. A uav process that exits non-zero is
lost, not fatal (the world detects each of its UAVs by its heartbeat); in a real-time
mission one that did not land its robots itself (status not in :data:`LANDED_ITSELF`)
gets a lander per robot. :class:`Supervisor` applies the table to the children's exit
statuses at one instant and returns the :class:`Action` s the runner carries out;
:func:`final_error` judges the statuses once every child is stopped. Pure: no process,
no clock of its own.

To change the policy, change a row: e.g. a central_control that also restarts after an
error exit is ``Restart('central_control', FAILED, ...)``.
"""

from dataclasses import dataclass, field
from typing import Dict, List, Mapping, Optional, Sequence, Set, Tuple

SIGNALLED = 'signalled'     # killed by a signal (negative status)
FAILED = 'failed'           # any non-zero status


@dataclass(frozen=True)
class Restart:
    """
    One row of the restart table.

    :param role: the child's role (:class:`~.mission_spec.ProcessSpec`).
    :param when: :data:`SIGNALLED` (an exit of its own, bad input or an abort, would fail
        again the same way) or :data:`FAILED`.
    :param budget: the option that caps these restarts; rows naming the same budget share it.
    :param how: what the restarted child does, for the message.
    :param sim_only: never in a real-time mission (its flights were flown by robots).
    :param needs: a role that must still be running (the metrics replay the world's log).

    """

    role: str
    when: str
    budget: str
    how: str
    sim_only: bool = False
    needs: str = ''

    def applies(self, code: int, codes: Mapping[str, Optional[int]], realtime: bool) -> bool:
        """Whether this row restarts a child of its role that exited with ``code``."""
        if self.sim_only and realtime:
            return False
        if self.when == SIGNALLED and code >= 0:
            return False
        return not self.needs or codes.get(self.needs, 0) is None


RESTARTS = (
    Restart('world', SIGNALLED, 'restarts', 'it goes on from its journal', sim_only=True),
    Restart('central_control', SIGNALLED, 'restarts', 'it rebuilds its board from the log',
            sim_only=True),
    Restart('metrics', FAILED, 'metrics_restarts', 'it replays the log', needs='world'),
)
ESSENTIAL = ('world', 'central_control', 'server', 'metrics')   # checked in this order
# uav exit statuses after which its robot is down or on its way down (declared lost, a
# failed flight, the battery guard, a signal): any other, a crash or a kill, gets a lander
LANDED_ITSELF = (0, 3, 4, 5, 130)
METRICS_GRACE = 20.0        # wall s the metrics node may take after the world ended


@dataclass(frozen=True)
class Action:
    """
    What the runner does: ``restart``, ``fatal``, ``lost``, ``land``, ``done`` or ``error``.

    :param kind: the action.
    :param name: the child concerned ('' for ``done`` and ``error``).
    :param message: what the runner prints on stderr ('' for ``done``; ``fatal``: the
        runner adds the child's log tail).
    :param robots: ``land``: the robots to land.

    """

    kind: str
    name: str = ''
    message: str = ''
    robots: Tuple[str, ...] = ()


@dataclass
class Supervisor:
    """
    The policy applied over a mission's lifetime (its restart counts, lost processes, end).

    :param roles: child name -> role, for every child of the spec.
    :param members: uav process name -> its UAVs.
    :param limits: budget name -> restarts allowed (``restarts``, ``metrics_restarts``).
    :param realtime: a real-time mission.
    :param end_grace: s the uav processes get after the world ended.
    :param timeout: wall s the whole mission may take.
    :param t0: wall time of the start (s, monotonic).

    """

    roles: Mapping[str, str]
    members: Mapping[str, Sequence[str]]
    limits: Mapping[str, int]
    realtime: bool = False
    end_grace: float = 5.0
    timeout: float = 900.0
    t0: float = 0.0
    used: Dict[str, int] = field(default_factory=dict)
    gone: Set[str] = field(default_factory=set)
    t_done: Optional[float] = None

    def step(self, codes: Mapping[str, Optional[int]], now: float) -> List[Action]:
        """
        Return what to do about the exit statuses ``codes`` (None: running) at ``now``.

        A restart or a fatal exit is the only action of its step; otherwise the lost uav
        processes (and their landers), then ``done`` or an ``error`` (the end, the limit).
        """
        for role in ESSENTIAL:
            for name in (n for n, r in self.roles.items() if r == role):
                code = codes.get(name)
                if code not in (None, 0):
                    return [self._restart_or_fatal(name, role, code, codes)]
        actions = []
        for name, members in self.members.items():
            code = codes.get(name)
            if code not in (None, 0) and name not in self.gone:
                actions += self._lost(name, members, code)
        return actions + self._end(codes, now)

    def _restart_or_fatal(self, name, role, code, codes) -> Action:
        for row in RESTARTS:
            if row.role == role and row.applies(code, codes, self.realtime):
                limit = self.limits.get(row.budget, 0)
                if self.used.get(row.budget, 0) < limit:
                    self.used[row.budget] = n = self.used.get(row.budget, 0) + 1
                    return Action('restart', name, f'[mission] {name} exited with status '
                                  f'{code}; restarting it ({n}/{limit}), {row.how}')
        return Action('fatal', name, f'[mission] error: node {name} exited with status {code}; '
                      'the mission cannot go on without it.')

    def _lost(self, name, members, code) -> List[Action]:
        self.gone.add(name)
        them = 'it' if len(members) == 1 else f'its UAVs {", ".join(members)}'
        out = [Action('lost', name, f'[mission] {name} exited with status {code} mid-mission; '
                      f'the fleet goes on without {them} (the world detects each loss by its '
                      'heartbeat)')]
        if self.realtime and code not in LANDED_ITSELF:     # its robots may hover
            out.append(Action('land', name, robots=tuple(members)))
        return out

    def _end(self, codes, now) -> List[Action]:
        if codes.get('world') == 0:
            self.t_done = self.t_done if self.t_done is not None else now
            late = now - self.t_done
            uavs_done = all(codes.get(name) is not None for name in self.members)
            if codes.get('metrics') == 0 and (uavs_done or late > self.end_grace):
                return [Action('done')]  # the rest (a UAV that missed the end, the server) stop
            if codes.get('metrics') is None and late > METRICS_GRACE:
                return [Action('error', message='[mission] error: the world ended but the '
                               f'metrics node did not finish within {METRICS_GRACE:g} s; every '
                               'node was stopped')]
        if now - self.t0 > self.timeout:
            return [Action('error', message=f'[mission] error: the mission did not end within '
                           f'{self.timeout:g} s; every node was stopped')]
        return []


def final_error(codes: Mapping[str, Optional[int]]) -> Optional[Tuple[str, int]]:
    """
    Return (name, status) of the node that failed the mission once all stopped, or None.

    The mission succeeded when world and metrics ended with 0 (every cell inspected, the
    result written), whatever the status of central_control stopped after them.
    """
    if codes.get('world') == 0 and codes.get('metrics') == 0:
        return None
    bad = [n for n in ('world', 'central_control', 'metrics') if codes.get(n) not in (0, None)]
    return (bad[0], codes[bad[0]]) if bad else None

"""
The booby mission board: zone states, role table and the join/temporary requests.

This is the state the UAVs share (over ROS it is replicated on every node). Every
change goes through one of the ``op_*`` methods and is appended to ``log`` as a
plain tuple ``(op, *args)``, so another replica reaches the same state by
``apply(op)`` in the same order. Reads are plain attributes.

Zone states: *available* = no primary and not inspected;
*inspected* = every cell inspected.
"""

import dataclasses
from dataclasses import dataclass
from typing import Any, Dict, List, Sequence, Set, Tuple

import numpy as np

from ..arrays import IntArray
from ..policy import WAIT
from ..zoning import Zoning

Op = Tuple[Any, ...]     #: a board operation as logged: (name, *args)
#: what :meth:`MissionBoard.restore` needs: primaries, roles, zones, open rids, next rid
Checkpoint = Tuple[IntArray, List[str], List[int], Set[int], int]


def claims_zone(ops: Sequence[Sequence[Any]]) -> bool:
    """Whether a decision's board ``ops`` claim a zone as primary (central control judges them)."""
    return any(op[0] == 'role' and op[2] == 'primary' for op in ops)


def plain_wait(target: int, ops: Sequence[Sequence[Any]]) -> bool:
    """Whether a decision (``target`` cell, board ``ops``) is a WAIT that claims no zone."""
    return target == WAIT and not claims_zone(ops)


@dataclass
class Request:
    """A join (``kind='join'``) or temporary (``kind='temp'``) request of a primary."""

    rid: int
    kind: str
    primary: int
    zone: int
    taken_by: int = -1
    withdrawn: bool = False

    @property
    def open(self) -> bool:  # noqa: A003
        """Neither taken nor withdrawn."""
        return self.taken_by < 0 and not self.withdrawn


class MissionBoard:
    """Shared booby state for a zoning of the map and a fleet of ``n_uavs``."""

    def __init__(self, zoning: Zoning, n_uavs: int) -> None:
        self.zoning = zoning
        k = zoning.k
        self.primary_of: IntArray = np.full(k, -1, dtype=np.int64)   # zone -> its primary UAV
        self.remaining: IntArray = zoning.sizes.astype(np.int64).copy()  # uninspected per zone
        self.defects_found: IntArray = np.zeros(k, dtype=np.int64)   # D_num per zone
        self.role = ['none'] * n_uavs                         # uav -> role
        self.zone_of_uav = [-1] * n_uavs                      # uav -> zone it works in
        self.requests: Dict[int, Request] = {}                # rid -> Request
        self._open: Set[int] = set()                          # rids of the open requests
        self.log: List[Op] = []
        self._next_rid = 0

    # -- reads ---------------------------------------------------------------
    def available(self, zone: int) -> bool:
        """No primary and not inspected."""
        return bool(self.primary_of[zone] < 0 and self.remaining[zone] > 0)

    def inspected(self, zone: int) -> bool:
        """Every cell of ``zone`` inspected."""
        return bool(self.remaining[zone] == 0)

    def available_zones(self) -> IntArray:
        """Ids of the available zones."""
        return np.flatnonzero((self.primary_of < 0) & (self.remaining > 0))

    def all_inspected(self) -> bool:
        """Every zone inspected."""
        return not self.remaining.any()

    def uninspected_fraction(self, zone: int) -> float:
        """Uninspected cells / zone size."""
        return float(self.remaining[zone] / self.zoning.sizes[zone])

    def has_secondary(self, zone: int) -> bool:
        """Whether a secondary UAV works in ``zone``."""
        return any(r == 'secondary' and z == zone
                   for r, z in zip(self.role, self.zone_of_uav))

    def open_requests(self, kind: str) -> List[Request]:
        """Open requests of ``kind`` whose zone is not inspected, oldest first (FIFO)."""
        return [r for r in self.requests.values()
                if r.kind == kind and r.open and self.remaining[r.zone] > 0]

    def copy(self) -> 'MissionBoard':
        """Return a copy whose changes do not touch this board (the zoning is shared; no log)."""
        other = MissionBoard.__new__(MissionBoard)
        other.zoning = self.zoning
        other.primary_of = self.primary_of.copy()
        other.remaining = self.remaining.copy()
        other.defects_found = self.defects_found.copy()
        other.role = list(self.role)
        other.zone_of_uav = list(self.zone_of_uav)
        other.requests = {rid: dataclasses.replace(req) for rid, req in self.requests.items()}
        other._open = set(self._open)
        other.log = []
        other._next_rid = self._next_rid
        return other

    def checkpoint(self) -> Checkpoint:
        """
        Return what :meth:`restore` needs to undo a decision's operations (O(zones + UAVs)).

        A decision's ops are role, post, take and withdraw (inspections are facts of the
        log, never undone). Only open requests can change (an op takes or withdraws only
        open ones), so only those are kept; later requests are dropped on restore.
        """
        return (self.primary_of.copy(), list(self.role), list(self.zone_of_uav),
                set(self._open), self._next_rid)

    def restore(self, checkpoint: Checkpoint) -> None:
        """Undo the role, post, take and withdraw ops since ``checkpoint`` (``log`` keeps them)."""
        self.primary_of, self.role, self.zone_of_uav, self._open, next_rid = checkpoint
        for rid in range(next_rid, self._next_rid):
            del self.requests[rid]
        for rid in self._open:
            self.requests[rid].taken_by, self.requests[rid].withdrawn = -1, False
        self._next_rid = next_rid

    def check_claim(self, ops: Sequence[Sequence[Any]]) -> str:
        """
        Judge a decision that claims a zone (central control's arbitration).

        ``ops`` are the decision's board operations; they are applied to a copy of
        this board, after every earlier entry. The claim is valid when every op
        applies, no claimed zone is already inspected and no UAV ends up primary
        of two zones (the board itself refuses a zone with two primaries).

        :returns: '' if the claim is valid, else the reason.

        """
        trial = self.copy()
        try:
            for op in ops:
                trial.apply(tuple(op))
        except (ValueError, KeyError, IndexError, TypeError) as exc:
            return str(exc) or type(exc).__name__
        for op in ops:
            if op[0] == 'role' and op[2] == 'primary' and trial.remaining[op[3]] <= 0:
                return f'zone {op[3]} is already inspected'
        primaries = [int(p) for p in trial.primary_of if p >= 0]
        if len(primaries) != len(set(primaries)):
            return 'a UAV would be primary of two zones'
        return ''

    # -- operations (each logged) --------------------------------------------
    def apply(self, op: Sequence[Any]) -> None:
        """Apply a logged operation tuple from another replica."""
        name, *args = op
        getattr(self, 'op_' + name)(*args)

    def _log(self, *op: Any) -> None:
        self.log.append(op)

    def op_role(self, uav: int, role: str, zone: int) -> None:
        """``uav`` now has ``role`` in ``zone`` (-1: none); a primary claims the zone."""
        old_role, old_zone = self.role[uav], self.zone_of_uav[uav]
        if old_role == 'primary' and old_zone >= 0 and self.primary_of[old_zone] == uav:
            self.primary_of[old_zone] = -1
        if role == 'primary':
            if self.primary_of[zone] >= 0 and self.primary_of[zone] != uav:
                raise ValueError(f'zone {zone} already has primary {self.primary_of[zone]}')
            self.primary_of[zone] = uav
        self.role[uav] = role
        self.zone_of_uav[uav] = zone
        self._log('role', uav, role, zone)

    def op_post(self, kind: str, primary: int, zone: int) -> int:
        """Post a new open request; return its id."""
        rid = self._next_rid
        self._next_rid += 1
        self.requests[rid] = Request(rid, kind, primary, zone)
        self._open.add(rid)
        self._log('post', kind, primary, zone)
        return rid

    def op_take(self, rid: int, uav: int) -> None:
        """``uav`` takes request ``rid`` (which must be open)."""
        req = self.requests[rid]
        if not req.open:
            raise ValueError(f'request {rid} is not open')
        req.taken_by = uav
        self._open.discard(rid)
        self._log('take', rid, uav)

    def op_withdraw(self, primary: int) -> None:
        """Withdraw every open request of ``primary``."""
        for rid in [rid for rid in self._open if self.requests[rid].primary == primary]:
            self.requests[rid].withdrawn = True
            self._open.discard(rid)
        self._log('withdraw', primary)

    def op_inspected(self, cell: int, defect: bool) -> None:
        """``cell`` was inspected (``defect``: it held one)."""
        zone = int(self.zoning.labels[cell])
        self.remaining[zone] -= 1
        if defect:
            self.defects_found[zone] += 1
        self._log('inspected', cell, defect)

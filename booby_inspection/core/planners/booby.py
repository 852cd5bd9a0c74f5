"""
The booby-inspired heuristic (paper section 4.3).

Central control (``BoobyPolicy.reset``) clusters the map into zones, splits the
fleet into ceil(U/2) primaries and floor(U/2) secondaries, and gives the primaries
(taken in random order) the zones by decreasing size; primaries left over become
secondaries. Each UAV then runs its own role state machine (:class:`BoobyAgent`)
against the shared :class:`~.booby_board.MissionBoard`:

- *primary*: posts one join request per zone assignment; after each inspection,
  while its zone is more than X uninspected and its Eq. 7 quota lasts, posts a
  temporary request; with less than ``leave_threshold`` uninspected and a
  secondary in its zone it may leave for the nearest available zone; when its
  zone is inspected it withdraws its open requests and takes the first that
  applies: primary on the nearest available zone, secondary on a join request,
  temporary on a temporary request, secondary in an uninspected zone, home.
- *secondary*: takes the open join request of highest Eq. 8 fitness; when its
  zone is inspected: best join request, else primary on an available zone, else
  temporary on a temporary request, else waits (home once all is inspected).
- *temporary*: takes temporary requests FIFO with an Eq. 9 round budget, starts
  at the zone cell nearest the requesting primary; when the budget is used or
  the zone inspected: another temporary request, else primary on an available
  zone, else secondary on a join request, else waits (home once all is inspected).

Next location (paper Fig. 7): in ARS mode (after a defect) the uninspected
8-neighbours of the defects found; otherwise a free 4-neighbour in the zone,
keeping the heading; otherwise the zone's nearest free cell (a per-zone
:class:`~..spatial_index.LiveCellIndex`, no scan). ARS neighbours may lie in an
adjacent zone: defect clusters do not follow zone borders.

Every agent draws from its own random stream (seeded by the mission seed and the
UAV index), so one agent's choices do not depend on the order other agents ran
in, and a ROS node running one agent reproduces the in-process mission.
"""

from dataclasses import dataclass, field, replace
from typing import Any, Iterable, List, Optional, Sequence, Tuple, TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .booby_board import MissionBoard, Request
from .booby_rules import join_fitness, role_split, temp_quota, temp_rounds
from ..policy import FINISH, MissionContext, Policy, WAIT
from ..spatial_index import LiveCellIndex
from ..zoning import Zoning

if TYPE_CHECKING:       # annotations only
    from ..config import MissionConfig

PRIMARY, SECONDARY, TEMPORARY, IDLE, LOST = 'primary', 'secondary', 'temporary', 'idle', 'lost'


@dataclass
class BoobyParams:
    """Booby parameters (paper Table 6 and section 4.3)."""

    k: int = 7                         # zones; 0 = auto
    k_max: int = 12
    n_init: int = 4
    temp_threshold: float = 0.7        # X: uninspected fraction above which temps are asked
    leave_threshold: float = 0.3       # below it a primary holding a secondary may leave
    w_defects: float = 2.0             # Eq. 8
    w_cost: float = 1.0                # Eq. 8 (per m)

    @classmethod
    def from_config(cls, cfg: 'MissionConfig') -> 'BoobyParams':
        """From a MissionConfig."""
        return cls(k=cfg.zones_k, k_max=cfg.zones_k_max, n_init=cfg.zones_n_init,
                   temp_threshold=cfg.temp_request_threshold,
                   leave_threshold=cfg.leave_threshold,
                   w_defects=cfg.fitness_w_defects, w_cost=cfg.fitness_w_cost)


@dataclass
class AgentState:
    """One UAV's private booby state."""

    role: str = IDLE
    zone: int = -1
    quota_left: int = 0          # temporary requests it may still post (primary)
    rounds_left: int = 0         # cells it may still inspect (temporary)
    heading: int = -1            # index into DIRS4 of the last 4-neighbour step
    ars: List[int] = field(default_factory=list)   # cells queued by ARS mode
    first_cell: bool = False     # next cell chosen at random in the zone (primary)
    start_near: int = -1         # temporary: start at the zone cell nearest this UAV


class BoobyAgent:
    """
    The role state machine of one UAV (see the module docstring).

    :param uav: its index.
    :param shared: the :class:`BoobyShared` state (board, zones, indices, world, fleet).
    :param rng: its own numpy Generator.

    """

    def __init__(self, uav: int, shared: 'BoobyShared', rng: np.random.Generator) -> None:
        self.uav = uav
        self.s = shared
        self.rng = rng
        self.st = AgentState()

    # -- role changes --------------------------------------------------------
    def become_primary(self, zone: int) -> None:
        """Take ``zone`` as its primary: one join request, a fresh Eq. 7 quota."""
        s, st = self.s, self.st
        s.board.op_role(self.uav, PRIMARY, zone)
        sizes = s.board.zoning.sizes
        st.role, st.zone = PRIMARY, zone
        st.quota_left = temp_quota(sizes[zone], sizes.min(), sizes.max(), s.n_uavs)
        st.first_cell = True
        st.heading = -1
        s.board.op_post('join', self.uav, zone)

    def become_secondary(self, zone: int, request: Optional[Request] = None) -> None:
        """Work in ``zone`` as a secondary (taking join ``request`` if given)."""
        if request is not None:
            self.s.board.op_take(request.rid, self.uav)
        self.s.board.op_role(self.uav, SECONDARY, zone)
        self.st.role, self.st.zone, self.st.heading = SECONDARY, zone, -1

    def become_temporary(self, request: Request) -> None:
        """Take temporary ``request``: an Eq. 9 round budget, start near its primary."""
        s, st = self.s, self.st
        board = s.board
        board.op_take(request.rid, self.uav)
        board.op_role(self.uav, TEMPORARY, request.zone)
        st.role, st.zone, st.heading = TEMPORARY, request.zone, -1
        st.rounds_left = temp_rounds(board.remaining[request.zone],
                                     board.zoning.sizes[request.zone], s.n_uavs)
        st.start_near = request.primary

    def become_idle(self) -> None:
        """No zone: wait for work."""
        if self.st.role != IDLE:
            self.s.board.op_role(self.uav, IDLE, -1)
        self.st.role, self.st.zone = IDLE, -1

    # -- options -------------------------------------------------------------
    def nearest_available_zone(self) -> int:
        """Return the available zone whose centroid is nearest to this UAV, or -1."""
        board = self.s.board
        avail = board.available_zones()
        if avail.size == 0:
            return -1
        for z in self.s.zones_by_distance(self.s.fleet.xy(self.uav)):
            if board.available(int(z)):
                return int(z)
        return -1

    def best_join(self) -> Optional[Request]:
        """Return the open join request of highest Eq. 8 fitness, or None."""
        s = self.s
        best: Optional[Request] = None
        best_fit: Optional[float] = None
        here = s.fleet.xy(self.uav)
        for req in s.board.open_requests('join'):
            if req.primary == self.uav:
                continue
            cost = float(np.hypot(*(s.fleet.xy(req.primary) - here)))
            fit = join_fitness(s.board.defects_found[req.zone], cost,
                               s.params.w_defects, s.params.w_cost)
            if best_fit is None or fit > best_fit:
                best, best_fit = req, fit
        return best

    def first_temp(self) -> Optional[Request]:
        """Return the oldest open temporary request (FIFO) of another primary, or None."""
        for req in self.s.board.open_requests('temp'):
            if req.primary != self.uav:
                return req
        return None

    def nearest_uninspected_zone(self) -> int:
        """Return the uninspected zone nearest this UAV (by centroid), or -1."""
        board = self.s.board
        for z in self.s.zones_by_distance(self.s.fleet.xy(self.uav)):
            if board.remaining[int(z)] > 0:
                return int(z)
        return -1

    def reassign(self, options: Iterable[str]) -> bool:
        """Take the first applicable option of ``options`` (names); True if one applied."""
        for option in options:
            if option == 'primary':
                z = self.nearest_available_zone()
                if z >= 0:
                    self.become_primary(z)
                    return True
            elif option == 'join':
                req = self.best_join()
                if req is not None:
                    self.become_secondary(req.zone, req)
                    return True
            elif option == 'temp':
                req = self.first_temp()
                if req is not None:
                    self.become_temporary(req)
                    return True
            elif option == 'secondary_anywhere':
                z = self.nearest_uninspected_zone()
                if z >= 0:
                    self.become_secondary(z)
                    return True
        return False

    # -- protocol ------------------------------------------------------------
    def on_inspected(self, cell: int, defect: bool) -> None:
        """After this UAV inspected ``cell``: ARS bookkeeping, rounds, temporary requests."""
        s, st = self.s, self.st
        if defect:
            nbrs = s.map.neighbours8[cell]
            st.ars.extend(int(c) for c in nbrs if c >= 0 and not s.world.inspected[c])
        if st.role == TEMPORARY:
            st.rounds_left -= 1
        elif st.role == PRIMARY and not s.board.inspected(st.zone):
            if (s.board.uninspected_fraction(st.zone) > s.params.temp_threshold
                    and st.quota_left > 0):
                st.quota_left -= 1
                s.board.op_post('temp', self.uav, st.zone)

    def decide(self) -> int:
        """Next target cell, WAIT or FINISH (called whenever this UAV is idle)."""
        s, st = self.s, self.st
        board = s.board
        if st.role == PRIMARY:
            zone = st.zone
            if board.inspected(zone):
                board.op_withdraw(self.uav)
                if not self.reassign(('primary', 'join', 'temp', 'secondary_anywhere')):
                    self.become_idle()
            elif (board.uninspected_fraction(zone) < s.params.leave_threshold
                  and board.has_secondary(zone)):
                z = self.nearest_available_zone()
                if z >= 0:  # the booby's longer foraging trip
                    board.op_withdraw(self.uav)
                    self.become_primary(z)
        elif st.role == SECONDARY:
            if board.inspected(st.zone):
                if not self.reassign(('join', 'primary', 'temp')):
                    self.become_idle()
        elif st.role == TEMPORARY:
            if st.rounds_left <= 0 or board.inspected(st.zone):
                if not self.reassign(('temp', 'primary', 'join')):
                    self.become_idle()
        if st.role == IDLE:
            if not self.reassign(('join', 'primary', 'temp')):
                return FINISH if board.all_inspected() else WAIT
        cell = self.next_cell()
        if cell >= 0:
            return cell
        return FINISH if board.all_inspected() else WAIT

    def next_cell(self) -> int:
        """Paper Fig. 7: ARS neighbours, else a free in-zone 4-neighbour, else nearest free."""
        s, st = self.s, self.st
        world = s.world
        while st.ars:
            cell = st.ars.pop(0)
            if world.is_free(cell):
                st.heading = -1
                return cell
        zone = st.zone
        index = s.zone_index[zone]
        if len(index) == 0:
            return -1
        if st.first_cell:
            st.first_cell = False
            members = s.board.zoning.members[zone]
            free = members[~world.inspected[members] & (world.reserved_by[members] < 0)]
            return int(free[self.rng.integers(free.size)])
        if st.start_near >= 0:
            row, col = s.fleet.grid(st.start_near)
            st.start_near = -1
            return index.nearest(row, col)
        here = s.fleet.cell[self.uav]
        if here >= 0:
            labels = s.board.zoning.labels
            nbrs = s.map.neighbours4[here]
            order = (st.heading, 0, 1, 2, 3) if st.heading >= 0 else (0, 1, 2, 3)
            for d in order:
                c = nbrs[d]
                if c >= 0 and labels[c] == zone and world.is_free(c):
                    st.heading = d
                    return int(c)
        row, col = s.fleet.grid(self.uav)
        st.heading = -1
        return index.nearest(row, col)


class BoobyShared:
    """
    What all agents of one process share: board, zones, per-zone free-cell indices.

    :param indexed: keep the per-zone free-cell indices ``zone_index`` (only deciding agents
        read them; a replica that never decides saves their upkeep on every reservation):
        without, ``zone_index`` is empty.

    """

    def __init__(self, ctx: MissionContext, zoning: Zoning, params: BoobyParams,
                 indexed: bool = True) -> None:
        self.map = ctx.map
        self.world = ctx.world
        self.fleet = ctx.fleet
        self.n_uavs = ctx.n_uavs
        self.params = params
        self.board = MissionBoard(zoning, ctx.n_uavs)
        self.centroids = np.asarray(zoning.centroids, dtype=float)
        cells = ctx.map.cells
        self.zone_index: List[LiveCellIndex] = []
        if indexed:
            for members in zoning.members:
                live = ~ctx.world.inspected[members] & (ctx.world.reserved_by[members] < 0)
                self.zone_index.append(
                    LiveCellIndex(members, cells[members, 0], cells[members, 1], live))
            ctx.world.add_listener(self)

    def zones_by_distance(self, xy: ArrayLike) -> List[int]:
        """Zone ids by the distance (m) of their centroid from point ``xy`` (ties: lower id)."""
        d2 = np.sum((self.centroids - np.asarray(xy, dtype=float)) ** 2, axis=1)
        order: List[int] = np.argsort(d2, kind='stable').tolist()
        return order

    def cell_taken(self, cell: int) -> None:
        """World listener: ``cell`` stopped being free."""
        self.zone_index[self.board.zoning.labels[cell]].discard(cell)

    def cell_returned(self, cell: int) -> None:
        """World listener: ``cell`` is free again."""
        self.zone_index[self.board.zoning.labels[cell]].add(cell)


def agent_rng(seed: int, uav: int) -> np.random.Generator:
    """UAV ``uav``'s own random stream for mission ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), 0xB0B1, int(uav)]))


def central_rng(seed: int) -> np.random.Generator:
    """Central control's random stream for mission ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), 0xCE47]))


def initial_assignment(zoning: Zoning, n_uavs: int, seed: int) -> List[Tuple[int, str, int]]:
    """
    Central control: [(uav, role, zone)] for every UAV (paper section 4.3.1).

    ceil(U/2) primaries, taken in random order, get the zones by decreasing size
    (ties: lower zone id); primaries left over and the floor(U/2) others are
    secondaries, which start without a zone and pick a join request.
    """
    n_primary, _ = role_split(n_uavs)
    rng = central_rng(seed)
    order = rng.permutation(n_uavs)
    primaries = order[:n_primary]
    zones = sorted(range(zoning.k), key=lambda z: (-int(zoning.sizes[z]), z))
    plan: List[Tuple[int, str, int]] = []
    for i, uav in enumerate(primaries):
        if i < len(zones):
            plan.append((int(uav), PRIMARY, zones[i]))
        else:
            plan.append((int(uav), SECONDARY, -1))
    for uav in order[n_primary:]:
        plan.append((int(uav), SECONDARY, -1))
    return sorted(plan)


class BoobyTeam:
    """
    The booby state of one process: the board, the zones and one agent per UAV.

    Built from central control's zoning and initial assignment (the same for the
    in-process policy, every uav node's replica and central_control's), so every
    copy starts from the same board. Only the UAVs in ``deciders`` run their agent
    here: the others' agents are never asked, and their board changes arrive from
    outside (the mission log), not from a local agent.

    :param ctx: the MissionContext (map, world, fleet...).
    :param zoning: the Zoning.
    :param params: the BoobyParams.
    :param assignment: [(uav, role, zone)] of :func:`initial_assignment`.
    :param deciders: the UAVs whose agents decide in this process (None: all).

    """

    def __init__(self, ctx: MissionContext, zoning: Zoning, params: BoobyParams,
                 assignment: Sequence[Tuple[int, str, int]],
                 deciders: Optional[Iterable[int]] = None) -> None:
        self.zoning = zoning
        self.deciders = frozenset(range(ctx.n_uavs) if deciders is None else deciders)
        self.shared = BoobyShared(ctx, zoning, params, indexed=bool(self.deciders))
        self.agents = [BoobyAgent(u, self.shared, agent_rng(ctx.config.seed, u))
                       for u in range(ctx.n_uavs)]
        for uav, role, zone in sorted(assignment):
            if role == PRIMARY:
                self.agents[uav].become_primary(zone)
        for uav, role, zone in sorted(assignment):
            if role != PRIMARY:
                self.agents[uav].st.role = IDLE
                self.shared.board.op_role(uav, IDLE, -1)

    @property
    def board(self) -> MissionBoard:
        """Return the shared MissionBoard."""
        return self.shared.board

    def on_inspected(self, uav: int, cell: int, defect: bool) -> None:
        """Record the inspection on the board; ``uav``'s agent, if it decides here, is told."""
        self.shared.board.op_inspected(cell, defect)
        if uav in self.deciders:
            self.agents[uav].on_inspected(cell, defect)

    def decide(self, uav: int) -> int:
        """Return ``uav``'s next target cell, WAIT or FINISH (it must decide here)."""
        return self.agents[uav].decide()

    def agent_state(self, uav: int) -> Tuple[AgentState, Any]:
        """Return what :meth:`set_agent_state` needs to undo ``uav``'s decisions since."""
        agent = self.agents[uav]
        return replace(agent.st, ars=list(agent.st.ars)), agent.rng.bit_generator.state

    def set_agent_state(self, uav: int, state: Tuple[AgentState, Any]) -> None:
        """Put ``uav``'s agent back as :meth:`agent_state` found it (its board is not touched)."""
        agent = self.agents[uav]
        agent.st, agent.rng.bit_generator.state = replace(state[0], ars=list(state[0].ars)), \
            state[1]

    def uav_lost(self, uav: int) -> None:
        """
        Give back what lost ``uav`` held: its open requests and its zone.

        A zone whose primary is lost becomes available again, so the next UAV
        that looks for work takes it as primary.
        """
        board = self.shared.board
        board.op_withdraw(uav)
        board.op_role(uav, LOST, -1)
        self.agents[uav].st = AgentState(role=LOST)

    def status(self, uav: int) -> Tuple[str, int]:
        """(role, zone) of ``uav``."""
        st = self.agents[uav].st
        return st.role, st.zone

    def mode(self, uav: int) -> str:
        """Return ``uav``'s next-location mode: 'ars' (searching around a defect) or 'default'."""
        return 'ars' if self.agents[uav].st.ars else 'default'


class BoobyPolicy(Policy):
    """The whole booby system in one process: central control plus one agent per UAV."""

    name = 'booby'

    def __init__(self, params: Optional[BoobyParams] = None) -> None:
        self.params = params

    def reset(self, ctx: MissionContext) -> None:
        """Central control: zones, roles, zone assignment; then one agent per UAV."""
        super().reset(ctx)
        params = self.params or BoobyParams.from_config(ctx.config)
        # Imported here: scikit-learn costs ~60 MB, and a uav node that receives
        # its zones from central_control never clusters.
        from ..zoning import make_zones
        self.zoning = make_zones(ctx.map, params.k, ctx.config.seed, params.n_init,
                                 params.k_max)
        self.team = BoobyTeam(ctx, self.zoning, params,
                              initial_assignment(self.zoning, ctx.n_uavs, ctx.config.seed))

    @property
    def board(self) -> MissionBoard:
        """Return the shared MissionBoard."""
        return self.team.board

    @property
    def agents(self) -> List[BoobyAgent]:
        """Return the agents, one per UAV."""
        return self.team.agents

    def decide(self, uav: int, now: float) -> int:
        """Delegate to ``uav``'s agent."""
        return self.team.decide(uav)

    def on_inspected(self, uav: int, cell: int, defect: bool, now: float) -> None:
        """Record the inspection on the board, then tell ``uav``'s agent."""
        self.team.on_inspected(uav, cell, defect)

    def on_uav_lost(self, uav: int, now: float) -> None:
        """Give back what lost ``uav`` held (:meth:`BoobyTeam.uav_lost`)."""
        self.team.uav_lost(uav)

    def status(self, uav: int) -> Optional[Tuple[str, int]]:
        """(role, zone) of ``uav``."""
        return self.team.status(uav)

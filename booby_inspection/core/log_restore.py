"""
Rebuild a mission from its journal: the same engine, driven through the same inputs (ROS-free).

A :class:`~.mission_log.MissionLog` is deterministic in its inputs: the decisions
(``decision`` entries), the turns closed unanswered (``gone``) and the losses its
driver found (``loss`` records, each at the engine position where it was found).
:func:`restore` feeds a fresh MissionLog those inputs in order and checks that it
writes, entry for entry, the log the journal holds; the mission then goes on from
there as if it had never stopped.
"""

import math
from typing import Any, Dict, List, Sequence, Tuple

from .journal import JournalError
from .mission_log import MissionLog

#: entry fields that depend on the wall clock or the driver's processes, not on the mission
WALL_FIELDS = ('wall_s', 'epoch', 'then')


def loss_record(mission: MissionLog, uav: int) -> Dict[str, Any]:
    """Return the ``loss`` record of UAV ``uav`` found dead by the driver now."""
    return {'kind': 'loss', 'uav': int(uav), 'events': mission.engine.n_events,
            'entries': len(mission.entries)}


def _same(mine: Dict[str, Any], theirs: Dict[str, Any]) -> bool:
    strip = [{k: v for k, v in e.items() if k not in WALL_FIELDS} for e in (mine, theirs)]
    for e in strip:             # a decision journaled before the swap field had none
        if e.get('kind') == 'decision':
            e.setdefault('swap', False)
    return strip[0] == strip[1]


def restore(mission: MissionLog, records: Sequence[Dict[str, Any]]) -> Tuple[int, List[tuple]]:
    """
    Replay the journal ``records`` into the fresh ``mission``; non-blocking.

    The log may run a few entries past the journal's last one (the driver would have
    written them next): they are the mission's, not an error.

    :returns: (the entries restored, the losses not reached yet). A loss the driver
        found after its last journaled entry (the next decision was not written yet)
        lies ahead: ``(events, entries, uav)``, for the driver to report once the
        engine is at that position again (:func:`due_losses`).

    :raises JournalError: if the mission writes another log than the journal's.

    """
    engine = mission.engine
    entries = [r['entry'] for r in records if r.get('kind') == 'entry']
    if [e.get('seq') for e in entries] != list(range(len(entries))):
        raise JournalError('journal entries are not in sequence')
    losses: List[tuple] = [(int(r['events']), int(r['entries']), int(r['uav']))
                           for r in records if r.get('kind') == 'loss']

    def replayed_losses(clock: float) -> List[int]:
        here = (engine.n_events, len(mission.entries))
        found = [u for e, n, u in losses if (e, n) == here]
        losses[:] = [x for x in losses if (x[0], x[1]) != here]
        return found

    live_source, engine.loss_source = engine.loss_source, replayed_losses
    try:
        _replay(mission, entries, losses)
    except JournalError:
        raise
    except Exception as exc:  # noqa: B902 - the engine refused an input: not this journal's
        raise JournalError(f'the journal cannot be replayed: {type(exc).__name__}: '
                           f'{exc}') from None
    finally:
        engine.loss_source = live_source
    return len(entries), losses


def due_losses(mission: MissionLog, pending: List[tuple]) -> List[int]:
    """Return (and drop from ``pending``) the UAVs of losses due at the engine's position."""
    here = (mission.engine.n_events, len(mission.entries))
    due = [p for p in pending if p[0] <= here[0] and p[1] <= here[1]]
    for p in due:
        pending.remove(p)
    return [u for _, _, u in due]


def _replay(mission: MissionLog, entries: List[Dict[str, Any]], losses: List[tuple]) -> None:
    """Feed ``mission`` the inputs of ``entries``, then go on to the ``losses`` not reached."""
    while len(mission.entries) < len(entries):
        k = len(mission.entries)
        want = entries[k]
        if want['kind'] == 'decision':
            mission.decide(int(want['uav']), int(want['target']), want['ops'],
                           want['status'], float(want['decide_s']),
                           bool(want.get('swap', False)))
        elif want['kind'] == 'gone':
            mission.gone(int(want['uav']))
        else:
            mission.advance(math.inf)
        for mine, theirs in zip(mission.entries[k:], entries[k:]):
            if not _same(mine, theirs):
                raise JournalError(f'the mission replayed from the journal differs at '
                                   f'entry {mine["seq"]}: {mine} against {theirs}')
            # as it was published: the world checks answers ahead against its 'then'
            mine.update((f, theirs[f]) for f in WALL_FIELDS if f in theirs)
        if len(mission.entries) == k:
            raise JournalError(f'the journal cannot be replayed past entry {k}')
    # a loss found after the last entry written (the driver died before the next one):
    # the mission goes on to where it was found
    while losses and mission.open_turn is None and not mission.over:
        k = len(mission.entries)
        mission.advance(math.inf)
        if len(mission.entries) == k:
            break

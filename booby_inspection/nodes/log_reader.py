"""The one in-order reader of the mission log, for the replica nodes (uav, central, metrics)."""

import time

from . import codec
from .. import ros_protocol as rp


class LogReader:
    """
    Checks, de-duplicates and orders the mission log's entries as they arrive.

    Entries that are malformed, seen already or (with ``max_gap``) too far ahead are
    rejected and counted in ``diag``; the others wait in ``pending`` until every
    earlier one is in. :meth:`take` then hands them over in ``seq`` order.

    :param diag: the node's Diagnostics.
    :param n_uavs: fleet size (UAV indices are checked).
    :param n_cells: network cells of the map (cells are checked).
    :param zone_k: zones, for the ops of decisions (None: not known yet, any).
    :param max_gap: entries ahead of the next expected one that may wait (None: any).
    :param name: the reading node's name, for its replay requests.

    """

    def __init__(self, diag, n_uavs, n_cells, zone_k=None, max_gap=None, name=''):
        self.diag = diag
        self.name = name                     # the node, in its replay requests
        self._t_request = -float('inf')
        self.n = int(n_uavs)
        self.n_cells = int(n_cells)
        self.zone_k = zone_k
        self.max_gap = max_gap
        self.next_seq = 0
        self.pending = {}                    # seq -> entry received early
        self.last_seq = None                 # the seq of the last entry of the last payload
        self.t_progress = time.monotonic()   # wall time the log last moved on

    def add(self, msg, what, count_dups=True):
        """
        Decode a ``log`` payload (a LogBatch message) and buffer its entries.

        :param count_dups: count entries seen already as rejected input (not when they
            normally come on several topics).

        :returns: the seqs of the duplicates (a world asking again), or None if the
            payload was rejected.
        """
        data = self.diag.decode(msg, 'log', what)
        if data is None:
            return None
        if not isinstance(data['entries'], list):
            self.diag.reject('malformed', f'{what}: entries must be a list')
            return None
        k = self.zone_k if self.zone_k is not None else 10 ** 6
        dups = []
        self.last_seq = None
        for entry in data['entries']:
            seq = entry.get('seq') if isinstance(entry, dict) else None
            self.last_seq = seq
            if type(seq) is int and (seq < self.next_seq or seq in self.pending):
                dups.append(seq)        # seen already: not checked again
                continue
            try:
                rp.check_entry(entry, self.n, self.n_cells, k)
            except rp.ProtocolError as exc:
                self.diag.reject('malformed', f'log entry: {exc} ({entry!r:.80})')
                continue
            if self.max_gap is not None and seq > self.next_seq + self.max_gap:
                self.diag.reject('future', f'log entry {seq} is far ahead of {self.next_seq}')
                continue
            self.pending[seq] = entry
        if dups and count_dups:
            self.diag.reject('duplicate', f'{len(dups)} log entries seen already (first '
                             f'{dups[0]})')
        return dups

    def take(self):
        """Yield the entries that are next in ``seq`` order (each once)."""
        while self.next_seq in self.pending:
            self.t_progress = time.monotonic()
            entry = self.pending.pop(self.next_seq)
            self.next_seq += 1
            yield entry

    @property
    def gap(self):
        """Whether entries wait for an earlier one that has not arrived."""
        return bool(self.pending)

    def replay_request(self, waiting, patience, now=None):
        """
        Return a ``log_request`` payload if a replay from the next seq is due, else None.

        Due when ``waiting`` (the reader misses entries: a gap, or the end it expects)
        and the log has not moved on for ``patience`` s, at most once per ``patience``.
        """
        now = time.monotonic() if now is None else now
        if not waiting:
            self.t_progress = now
            return None
        if now - self.t_progress < patience or now - self._t_request < patience:
            return None
        self._t_request = now
        return codec.message('log_request', node=self.name, **{'from': self.next_seq})

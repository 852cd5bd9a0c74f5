"""
The world's journal: every log entry on disk before it is published, and the restart from it.

A thin wrapper around :mod:`booby_inspection.core.journal` (the file) and
:func:`booby_inspection.core.log_restore.restore` (the replay) for the world node:
with ``journal`` set, the world writes the header, the start, every entry and every
loss it finds; with ``resume`` as well, a restarted world reads the journal back,
restores its mission to where the last one stopped, and goes on appending. A journal
written before the start holds nothing to resume: the mission starts afresh.
"""

from pathlib import Path
import time

from ..core.errors import ConfigError
from ..core.journal import header, JournalWriter, mission_identity, read_journal
from ..core.log_restore import due_losses, loss_record, restore


class WorldJournal:
    """
    The world node's journal (no-op without a path); blocks only to write.

    :param node: the world node (``map``, ``config``, ``names``, ``defect_cells``,
        ``planner``, ``mission``, ``realtime``, its logger).
    :param path: the journal file ('' for none).
    :param resume: restore the mission from the journal at ``path``.
    :param fsync_period: least s between two fsync.

    """

    def __init__(self, node, path, resume, fsync_period):
        self.node = node
        self.path = Path(path) if path else None
        self.restored = False
        self.t0_wall = None
        self.written = 0                     # log entries in the journal
        self.pending = []                    # restored losses still ahead (log_restore)
        self.writer = None
        if self.path is None:
            if resume:
                raise ConfigError('resume needs a journal (the journal parameter)')
            return
        head = header(dict(mission_identity(node.map, node.config, node.names,
                                            node.defect_cells,
                                            'crazyswarm' if node.realtime else 'sim'),
                           planner=node.planner))     # a booby journal is no minmax mission
        if resume:
            if node.realtime:
                raise ConfigError('resume: a real-time mission cannot be replayed (its '
                                  'flights were flown by robots)')
            if not self.path.exists() or self.path.stat().st_size == 0:
                records, warnings = [], [f'journal {self.path} is empty: the mission '
                                         'starts afresh']
            else:
                records, warnings = read_journal(self.path, head)
            for warning in warnings:
                node.get_logger().warning(warning)
            start = next((r for r in records if r['kind'] == 'start'), None)
            if start is not None:
                node.mission.elapsed = lambda: time.time() - float(start['t0_wall'])
                self.written, self.pending = restore(node.mission, records)
                self.t0_wall = float(start['t0_wall'])
                self.restored = True
        if not self.restored:
            self.path.unlink(missing_ok=True)
        self.writer = JournalWriter(self.path, fsync_period)
        if not self.restored:
            self.writer.append(head)

    def started(self, t0_wall):
        """Write the start: t = 0 is wall clock ``t0_wall`` (epoch s)."""
        if self.writer is not None:
            self.writer.append({'kind': 'start', 't0_wall': float(t0_wall)})

    def entries(self, texts, first):
        """Write the encoded log entries ``texts`` (seq ``first`` on) not written yet."""
        skip = self.written - first
        if self.writer is not None and skip < len(texts):
            self.writer.append_json(*(b'{"kind":"entry","entry":%s}' % t.encode()
                                      for t in texts[max(0, skip):]))
            self.written = first + len(texts)

    def due(self):
        """Return the UAVs of restored losses due now (the journal has them already)."""
        return due_losses(self.node.mission, self.pending) if self.pending else []

    def loss(self, uav):
        """Write that the world found ``uav`` dead now (before the engine acts on it)."""
        if self.writer is not None:
            self.writer.append(loss_record(self.node.mission, uav))

    def close(self):
        """Flush the journal to the disk and release it (idempotent)."""
        if self.writer is not None:
            self.writer.close()

"""
Progress of long commands on stderr (tqdm): cells inspected of N and the elapsed time.

Shown only when the work takes more than :data:`DELAY_S` wall seconds, and only on
a terminal unless asked (``--progress``): piped or logged output stays quiet.
"""

import re
import sys
import time

DELAY_S = 3.0       # wall s before a bar appears: short runs print nothing


def add_progress_option(parser):
    """Register ``--progress`` / ``--no-progress`` (default: on when stderr is a terminal)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument('--progress', action='store_true', default=None,
                       help='show progress on stderr (cells inspected of N, elapsed) after '
                            f'{DELAY_S:g} s (default: only when stderr is a terminal)')
    group.add_argument('--no-progress', action='store_false', dest='progress',
                       help='never show progress')


def wanted(args):
    """Whether ``args`` (with ``progress`` from :func:`add_progress_option`) ask for a bar."""
    choice = getattr(args, 'progress', None)
    return sys.stderr.isatty() if choice is None else bool(choice)


class CellProgress:
    """
    A tqdm bar of inspected cells; call it as ``bar(inspected, n_cells)`` (non-blocking).

    The delay and the elapsed time count from when it is made (before map loading
    and planning), not from the first inspection.

    :param desc: the bar's label.
    :param enabled: False: every call does nothing.
    """

    def __init__(self, desc, enabled=True):
        self.desc = desc
        self.enabled = enabled
        self.bar = None
        self.t0 = time.monotonic()

    def __call__(self, inspected, n_cells):
        """Move the bar to ``inspected`` of ``n_cells`` cells."""
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm
            interval = 0.5 if sys.stderr.isatty() else 5.0
            since = time.monotonic() - self.t0
            self.bar = tqdm(total=int(n_cells), desc=self.desc, unit='cell',
                            delay=max(1e-3, DELAY_S - since),   # > 0: no line yet
                            mininterval=interval, dynamic_ncols=True, file=sys.stderr,
                            bar_format='{desc}: {n_fmt} of {total_fmt} cells inspected '
                                       '|{bar}| {elapsed} elapsed')
            self.bar.start_t -= since       # elapsed counts from the start of the work
        if inspected > self.bar.n:
            self.bar.update(int(inspected) - self.bar.n)

    def close(self):
        """End the bar; once the work took over DELAY_S, its last state is shown."""
        if self.bar is not None:
            if time.monotonic() - self.t0 >= DELAY_S:
                self.bar.refresh()
            self.bar.close()
            self.bar = None


class LogProgress:
    """
    Follow the ``progress:`` lines a node writes to its log file into a :class:`CellProgress`.

    :param path: the log file (read from where the last poll stopped).
    :param bar: the CellProgress to move.
    :param period: least wall s between reads.
    """

    PATTERN = re.compile(r'progress: (\d+) of (\d+) cells inspected')

    def __init__(self, path, bar, period=1.0):
        self.path = path
        self.bar = bar
        self.period = float(period)
        self.offset = 0
        self._t_read = -float('inf')

    def poll(self):
        """Read what the log gained since the last poll; move the bar (blocks on file I/O)."""
        now = time.monotonic()
        if not self.bar.enabled or now - self._t_read < self.period:
            return
        self._t_read = now
        try:
            with open(self.path, 'rb') as f:
                f.seek(self.offset)
                text = f.read().decode('utf-8', errors='replace')
        except OSError:
            return
        cut = text.rfind('\n') + 1          # a partial last line is read next time
        self.offset += len(text[:cut].encode('utf-8', errors='replace'))
        found = self.PATTERN.findall(text[:cut])
        if found:
            inspected, n_cells = found[-1]
            self.bar(int(inspected), int(n_cells))

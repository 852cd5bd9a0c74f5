"""
The mission journal: every log entry on disk before it is published (ROS-free).

An append-only text file, one record per line: ``<crc32 hex, 8 chars> <JSON>``.
The first record is the ``header`` (the mission's identity: map, seed, severity,
fleet, settings and code digests); then ``start`` (the wall clock of t = 0),
the log ``entry`` records in ``seq`` order, and ``loss`` records (a UAV the
driver found dead, with the engine position where it did, so a replay finds it
at the same place).

Why a file of checksummed lines and not SQLite: the journal is written once and
read only after a crash, in order; an append is one ``write`` (a process that is
killed loses nothing the kernel has), the records are the log's own JSON, and a
torn tail after a power loss is a line whose checksum fails, cut back on
reading. ``fsync`` runs at most every ``fsync_period`` s (a power loss costs at
most that much of the log, never its consistency).
"""

import hashlib
import json
import os
from pathlib import Path
import time
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, \
    TYPE_CHECKING, Union
import zlib

import numpy as np

from .errors import BoobyInputError

if TYPE_CHECKING:       # annotations only
    from .config import MissionConfig
    from .pipe_map import PipeMap

VERSION = 1
Record = Dict[str, Any]
PathLike = Union[str, 'os.PathLike[str]']


def _json_dumps(record: Record) -> bytes:
    return json.dumps(record, separators=(',', ':'), allow_nan=False).encode()


_dumps: Callable[[Record], bytes]
try:
    from orjson import dumps as _dumps
except ImportError:     # pragma: no cover - optional: json does the same, slower
    _dumps = _json_dumps


class JournalError(BoobyInputError):
    """A journal that cannot be used for this mission (another mission, unreadable)."""


def code_digest() -> str:
    """Return a digest (hex, 16 chars) of the core's source: a journal is for one version."""
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(here.rglob('*.py')):
        h.update(path.relative_to(here).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _line(text: bytes) -> bytes:
    return b'%08x %s\n' % (zlib.crc32(text), text)


def _parse(line: bytes) -> Optional[Record]:
    """Return the record of one complete line, or None if it is torn or corrupt."""
    if not line.endswith(b'\n') or len(line) < 11 or line[8:9] != b' ':
        return None
    text = line[9:-1]
    if line[:8] != b'%08x' % zlib.crc32(text):       # exactly as written (lower-case hex)
        return None
    try:
        record = json.loads(text)
    except ValueError:
        return None
    return record if isinstance(record, dict) and 'kind' in record else None


class JournalWriter:
    """
    Appends records to a journal file; each :meth:`append` is written at once.

    :param path: the file (created, or appended to after :func:`read_journal`).
    :param fsync_period: least s between two ``fsync`` (0: after every write).

    """

    def __init__(self, path: PathLike, fsync_period: float = 1.0) -> None:
        self.path = Path(path)
        self.fsync_period = float(fsync_period)
        self._file = open(self.path, 'ab', buffering=0)
        self._t_sync = time.monotonic()
        self.bytes = self.path.stat().st_size
        self.records = 0

    def append(self, *records: Record) -> None:
        """Write ``records`` (one ``write`` call; blocks for it, and for fsync when due)."""
        self.append_json(*(_dumps(r) for r in records))

    def append_json(self, *texts: bytes) -> None:
        """Write records already encoded as compact JSON objects (as :meth:`append`)."""
        data = b''.join(_line(t) for t in texts)
        self._file.write(data)
        self.bytes += len(data)
        self.records += len(texts)
        if time.monotonic() - self._t_sync >= self.fsync_period:
            self.sync()

    def sync(self) -> None:
        """Flush the file to the disk (blocks)."""
        os.fsync(self._file.fileno())
        self._t_sync = time.monotonic()

    def close(self) -> None:
        """Flush the file to the disk and release it (idempotent)."""
        if not self._file.closed:
            self.sync()
            self._file.close()


def mission_identity(pipe_map: 'PipeMap', config: 'MissionConfig', names: Sequence[str],
                     defects: Iterable[int], mode: str = 'sim') -> Dict[str, Any]:
    """
    Return what makes a mission this one (JSON-ready), for a journal's header.

    The map (name and a digest of its cells, resolution and origin), every setting of
    ``config`` (a MissionConfig), the fleet ``names``, a digest of the hidden
    ``defects`` and the flight ``mode``.
    """
    grid = hashlib.sha256(np.ascontiguousarray(pipe_map.occupied).tobytes())
    grid.update(json.dumps([pipe_map.resolution, list(pipe_map.origin)]).encode())
    hidden = hashlib.sha256(np.asarray(sorted(int(c) for c in defects), np.int64).tobytes())
    return {'map': pipe_map.name, 'map_digest': grid.hexdigest()[:16],
            'config': config.as_dict(), 'names': [str(n) for n in names],
            'defects_digest': hidden.hexdigest()[:16], 'mode': str(mode)}


def header(mission: Dict[str, Any]) -> Record:
    """Return the header record of a mission described by ``mission`` (JSON-ready)."""
    return {'kind': 'header', 'version': VERSION, 'code': code_digest(), **mission}


def _flat(record: Record) -> Record:
    """Return ``record`` with its dict fields spread out as ``field.key``."""
    out: Record = {}
    for key, value in record.items():
        if isinstance(value, dict):
            out.update({f'{key}.{k}': v for k, v in value.items()})
        else:
            out[key] = value
    return out


def read_journal(path: PathLike, expect: Record) -> Tuple[List[Record], List[str]]:
    """
    Read a journal for the mission whose header is ``expect``; returns (records, warnings).

    A torn or corrupt tail (a record whose checksum fails, and all after it) is cut
    off the file, with a warning. The header must equal ``expect`` in every field.

    :raises JournalError: if it cannot be read, has no valid header, or is another
        mission's (map, seed, fleet, settings) or another code version's.

    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise JournalError(f'journal {path}: {exc.strerror or exc}') from None
    records: List[Record] = []
    warnings: List[str] = []
    good = 0
    for line in data.splitlines(keepends=True):
        record = _parse(line)
        if record is None:
            break
        records.append(record)
        good += len(line)
    if not records or records[0].get('kind') != 'header':
        raise JournalError(f'journal {path}: no valid header (not a mission journal)')
    head, want = _flat(records[0]), _flat(expect)
    differ = sorted(k for k in set(head) | set(want) if head.get(k) != want.get(k))
    if differ:
        what = ', '.join(f'{k} {head.get(k)!r:.40} (this mission: {want.get(k)!r:.40})'
                         for k in differ[:4]) + (', ...' if len(differ) > 4 else '')
        raise JournalError(f'journal {path} is of another mission or code version: {what}')
    if good < len(data):        # only this mission's journal is cut
        warnings.append(f'journal {path}: cut {len(data) - good} bytes of a torn or corrupt '
                        f'tail after record {len(records) - 1}')
        with open(path, 'r+b') as f:
            f.truncate(good)
    return records, warnings

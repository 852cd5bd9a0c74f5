"""
The on-disk store of a sweep: one JSON file per finished run, written atomically.

Layout of a sweep folder ``DIR``::

    DIR/sweep.json            the sweep: profile, map, parameters, code versions, fingerprint
    DIR/runs/<key>.json       one record per finished run (key = planner_U08_simple_r003)
    DIR/results/<key>.json    full MissionResult (only with --keep-results)

A record is written to ``runs/.<key>.<pid>.tmp``, flushed and fsync'ed, then
renamed over ``runs/<key>.json`` with ``os.replace`` (atomic on POSIX) and the
folder is fsync'ed. A sweep killed at any moment (SIGKILL included) therefore
leaves each run either complete or absent, never half-written, and a key has
one file, so a rerun can neither lose nor duplicate a run: it skips the keys
present and removes stale ``*.tmp`` files. Only the sweep's main process
writes (workers return records), so there is one writer per folder.
"""

import json
import os

from ..core.errors import ConfigError
from ..core.result import strict_json

MANIFEST = 'sweep.json'
RUNS = 'runs'
RESULTS = 'results'


def atomic_write_json(path, data):
    """
    Write ``data`` as JSON to ``path`` atomically (tmp file, fsync, os.replace; blocks on I/O).

    Readers see the old file or the new one, never a part of it.
    """
    folder = os.path.dirname(os.path.abspath(path))
    tmp = os.path.join(folder, f'.{os.path.basename(path)}.{os.getpid()}.tmp')
    with open(tmp, 'w', encoding='utf-8') as f:
        json.dump(strict_json(data), f, indent=1, sort_keys=True)
        f.write('\n')
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(folder)


def _fsync_dir(folder):
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _code_text(code):
    """Return ``digest (describe)`` of a code-version dict."""
    describe = code.get('describe')
    return f'code {code.get("digest")}' + (f' ({describe})' if describe else '')


class RunStore:
    """
    A sweep folder: the manifest and the finished runs, keyed by run key.

    :param root: the sweep folder (created if missing).

    """

    def __init__(self, root):
        self.root = os.path.abspath(os.fspath(root))
        self.runs_dir = os.path.join(self.root, RUNS)
        self.results_dir = os.path.join(self.root, RESULTS)

    # -- manifest ------------------------------------------------------------
    @property
    def manifest_path(self):
        """Return the path of ``sweep.json``."""
        return os.path.join(self.root, MANIFEST)

    def read_manifest(self):
        """Return the manifest dict, or None when the folder holds no sweep yet."""
        try:
            with open(self.manifest_path, encoding='utf-8') as f:
                return json.load(f)
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            raise ConfigError(f'cannot read {self.manifest_path}: {exc}') from None

    def open_sweep(self, profile, settings, allow_mixed=False):
        """
        Create the folder or check it belongs to the same sweep settings (blocks on I/O).

        The grid may differ (a larger profile extends a folder); the map and
        parameters may not, nor the code version (the digest of
        :func:`.runner.code_version`) unless ``allow_mixed``. Stale ``*.tmp``
        files of a killed sweep are removed.

        :param profile: the Profile being run.
        :param settings: the dict of :func:`.runner.sweep_settings`.
        :param allow_mixed: accept runs of another code version in this folder (the
            manifest then lists every version; the report counts runs per version).
        :raises ConfigError: when the folder holds runs of other settings or code.
        """
        os.makedirs(self.runs_dir, exist_ok=True)
        old = self.read_manifest()
        codes = [settings['code']]
        if old is not None:
            old_settings = old.get('settings_fingerprint')
            if old_settings is None and self.done_keys():
                raise ConfigError(
                    f'{self.root} holds runs of an older sweep format (record version 1, '
                    'wall-clock running times): use another --out folder')
            if old_settings is not None and old_settings != settings['settings_fingerprint']:
                raise ConfigError(
                    f'{self.root} holds a sweep with other settings (map or parameters; '
                    f'fingerprint {old_settings} != {settings["settings_fingerprint"]}): '
                    'use another --out folder')
            codes = list(old.get('codes') or [])
            known = {c.get('digest') for c in codes}
            if settings['code']['digest'] not in known:
                if codes and not allow_mixed:
                    raise ConfigError(
                        f'{self.root} holds runs of another code version '
                        f'({_code_text(codes[-1])}; this is {_code_text(settings["code"])}): '
                        'use another --out folder, or --allow-mixed-versions to add to it')
                codes.append(settings['code'])
        self.remove_stale_tmp()
        profiles = list((old or {}).get('profiles', []))
        if profile.name not in profiles:
            profiles.append(profile.name)
        atomic_write_json(self.manifest_path, {
            'fingerprint': settings['fingerprint'],
            'settings_fingerprint': settings['settings_fingerprint'],
            'codes': codes,
            'map': settings['map'],
            'params': settings['params'],
            'profile': profile.as_dict(),
            'profiles': profiles,
        })

    def remove_stale_tmp(self):
        """Delete leftover ``*.tmp`` files (a writer killed mid-write); return how many."""
        count = 0
        for folder in (self.runs_dir, self.results_dir):
            if not os.path.isdir(folder):
                continue
            for name in os.listdir(folder):
                if name.endswith('.tmp'):
                    try:
                        os.remove(os.path.join(folder, name))
                        count += 1
                    except OSError:
                        pass
        return count

    # -- runs ----------------------------------------------------------------
    def run_path(self, key):
        """Return the record path of run ``key``."""
        return os.path.join(self.runs_dir, key + '.json')

    def done_keys(self):
        """Return the set of keys with a stored record (file names only; fast)."""
        if not os.path.isdir(self.runs_dir):
            return set()
        return {n[:-5] for n in os.listdir(self.runs_dir)
                if n.endswith('.json') and not n.startswith('.')}

    def put(self, record, result=None):
        """
        Store one finished run atomically; the full result first, then the record.

        The record is the commit point: a run counts as done once its record exists.
        """
        key = record['key']
        if result is not None:
            os.makedirs(self.results_dir, exist_ok=True)
            atomic_write_json(os.path.join(self.results_dir, key + '.json'), result)
        atomic_write_json(self.run_path(key), record)

    def records(self):
        """
        Return every stored record, sorted by key (blocks on I/O).

        :raises ConfigError: for an unreadable record (never written by a sweep).
        """
        out = []
        for key in sorted(self.done_keys()):
            path = self.run_path(key)
            try:
                with open(path, encoding='utf-8') as f:
                    record = json.load(f)
            except (OSError, ValueError) as exc:
                raise ConfigError(f'cannot read run record {path}: {exc}') from None
            if record.get('key') != key:
                raise ConfigError(f'run record {path} holds key {record.get("key")!r}')
            out.append(record)
        return out

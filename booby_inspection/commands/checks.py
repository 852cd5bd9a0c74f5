"""
Checks the commands make before any work.

Output folders writable, numbers in range, a scheduler that answers. Each failure is
a ConfigError naming the option and its value.
"""

import math
import os
import socket
import tempfile
from urllib.parse import urlsplit

from ..core.errors import ConfigError

SCHEDULER_TIMEOUT_S = 3.0


def writable_folder(path, option, shown=None):
    """
    Check folder ``path`` can be created (if missing) and written, without creating it.

    The nearest existing folder on the way must be a folder a file can be written in
    (a temporary file of one byte is written and removed there; blocks on I/O).

    :param option: how the message names the input, e.g. ``'--out'``.
    :param shown: the value the message names (default ``path``).
    :returns: ``path``.
    :raises ConfigError: when it, or a parent on its way, is a file or cannot be written.
    """
    shown = path if shown is None else shown
    existing = os.path.abspath(path)
    while not os.path.exists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise ConfigError(f'{option} {shown}: {existing} is a file, not a folder')
    try:
        with tempfile.TemporaryFile(dir=existing) as f:
            f.write(b'x')       # a full disk refuses the byte (an empty file may pass)
            f.flush()
    except OSError as exc:
        raise ConfigError(f'{option} {shown}: cannot write in {existing} '
                          f'({exc.strerror or type(exc).__name__})') from None
    return path


def writable_file(path, option):
    """Check file ``path`` can be written (see :func:`writable_folder`); returns ``path``."""
    writable_folder(os.path.dirname(os.path.abspath(path)), option, path)
    if os.path.isdir(path):
        raise ConfigError(f'{option} {path}: is a folder, a file name is expected')
    return path


def positive(value, option, unit='s'):
    """Return ``value``; ConfigError unless it is a finite number > 0."""
    if value is not None and not (math.isfinite(value) and value > 0):
        raise ConfigError(f'{option} must be a number > 0 {unit}, got {value:g}')
    return value


def non_negative(value, option, unit='s'):
    """Return ``value``; ConfigError unless it is a finite number >= 0."""
    if value is not None and not (math.isfinite(value) and value >= 0):
        raise ConfigError(f'{option} must be a number >= 0 {unit}, got {value:g}')
    return value


def scheduler_answers(address, timeout_s=SCHEDULER_TIMEOUT_S):
    """
    Check a TCP connection to Dask scheduler ``address`` opens within ``timeout_s`` (blocks).

    Only ``tcp://`` and ``tls://`` addresses (or ``HOST:PORT``) are probed; others
    (``inproc://``, ``ucx://``) are left to Dask.

    :raises ConfigError: for an address without host and port, or one that does not answer.
    """
    parts = urlsplit(address if '://' in address else f'tcp://{address}')
    if parts.scheme not in ('tcp', 'tls'):
        return
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if not host or not port:
        raise ConfigError(f'--scheduler {address}: expected tcp://HOST:PORT')
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            pass
    except OSError as exc:
        reason = 'timed out' if isinstance(exc, socket.timeout) else (
            exc.strerror or type(exc).__name__)
        raise ConfigError(f'--scheduler {address}: no scheduler answers at {host}:{port} '
                          f'within {timeout_s:g} s ({reason})') from None

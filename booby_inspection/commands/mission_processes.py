"""
The ``mission`` runner's child processes: start them in their own process groups, stop them all.

Each child runs a full command line (:class:`~.mission_spec.ProcessSpec`), its output
in ``OUT/logs/<name>.log``, in a process group of its own and with a parent-death
signal (SIGTERM when the runner dies, Linux). :meth:`MissionProcesses.stop` stops every
child still running: SIGINT, then SIGTERM, then SIGKILL, each with a deadline, so no
child outlives the runner that stops it.
"""

import ctypes
import os
import signal
import subprocess
import time
from typing import Dict, List, Optional, Sequence, Tuple

from .mission_spec import node_command

# SIGINT's 8 s: a uav node lands its robot on the way out, from the highest crossing layer
# in about 2 x takeoff_duration (crazyswarm_backend.shutdown: that plus 3 s at most)
STOP_STEPS = ((signal.SIGINT, 8.0), (signal.SIGTERM, 3.0), (signal.SIGKILL, 2.0))


def _pdeathsig():
    """In the child: die with SIGTERM when the runner dies (Linux), so nothing is orphaned."""
    try:
        ctypes.CDLL('libc.so.6', use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


class MissionProcesses:
    """
    The mission's child processes, each in its own process group.

    :param out: output folder (logs go to ``out/logs``).
    :param env: environment for the children.

    """

    def __init__(self, out: str, env: Dict[str, str]) -> None:
        self.out = out
        self.env = env
        self.children: List[Tuple[str, subprocess.Popen, str]] = []   # (name, Popen, log)
        self.commands: Dict[str, Sequence[str]] = {}    # name -> its latest command line
        self.enclaves = False   # SROS2: --enclave /booby/<name> (start() only)
        os.makedirs(os.path.join(out, 'logs'), exist_ok=True)

    def start(self, name: str, module: str, ros_args: List[str]) -> subprocess.Popen:
        """Start ``python -m booby_inspection.<module> --ros-args ...`` (non-blocking)."""
        return self.launch(name, node_command(module, ros_args, enclave=(
            f'/booby/{name}' if self.enclaves else None)))

    def launch(self, name: str, argv: Sequence[str]) -> subprocess.Popen:
        """Start child ``name`` running ``argv``, appending to its log if it ran before."""
        log_path = self.log_path(name)
        restart = name in self.commands
        self.commands[name] = list(argv)
        log = open(log_path, 'a' if restart else 'w', encoding='utf-8')
        if restart:
            log.write(f'\n[mission] --- {name} restarted ---\n')
            log.flush()
        try:
            proc = subprocess.Popen(
                list(argv), stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                env=self.env, start_new_session=True, preexec_fn=_pdeathsig)
        finally:
            log.close()
        self.children.append((name, proc, log_path))
        return proc

    def codes(self) -> Dict[str, Optional[int]]:
        """Return the exit status of each child's latest process (None: running)."""
        return {name: proc.poll() for name, proc, _ in self.children}

    def log_path(self, name: str) -> str:
        """Return the log file of child ``name``."""
        return os.path.join(self.out, 'logs', f'{name}.log')

    def log_tail(self, name: str, lines: int = 15) -> str:
        """Return the last ``lines`` lines of child ``name``'s log ('' if it has none)."""
        try:
            with open(self.log_path(name), encoding='utf-8', errors='replace') as f:
                return ''.join(f.readlines()[-lines:])
        except OSError:
            return ''

    def all_done(self) -> bool:
        """Whether every child has exited."""
        return all(proc.poll() is not None for _, proc, _ in self.children)

    def pids(self) -> List[int]:
        """Process ids of every child started."""
        return [proc.pid for _, proc, _ in self.children]

    def stop(self, last: Sequence[str] = ()) -> None:
        """
        Stop every child still running: SIGINT, SIGTERM, SIGKILL (blocks, at most ~10 s each).

        The children named in ``last`` are stopped after the others (the robots' server:
        the uav nodes land their robots on the way out, through it).
        """
        first = [c for c in self.children if c[0] not in last]
        if len(first) < len(self.children):
            self._stop(first)
        self._stop(self.children)

    def _stop(self, children) -> None:
        for sig, grace in STOP_STEPS:
            alive = [proc for _, proc, _ in children if proc.poll() is None]
            if not alive:
                break
            for proc in alive:
                _signal_group(proc, sig)
            deadline = time.monotonic() + grace
            while time.monotonic() < deadline and any(p.poll() is None for p in alive):
                time.sleep(0.05)
        for _, proc, _ in children:            # reap, and the groups' leftovers
            try:
                proc.wait(timeout=1.0)
            except subprocess.TimeoutExpired:
                pass
            _signal_group(proc, signal.SIGKILL)


def _signal_group(proc: subprocess.Popen, sig: int) -> None:
    """Send ``sig`` to the process group of ``proc`` (gone already: nothing)."""
    try:
        os.killpg(proc.pid, sig)
    except (ProcessLookupError, PermissionError):
        pass

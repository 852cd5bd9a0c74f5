"""
Input guarding and health: rejected-input counts on /diagnostics, guarded callbacks, a watchdog.

Bad input (malformed payload, unknown UAV, impossible cell, stale or duplicate
message) is rejected with a log line and counted; it never raises out of a callback.
An exception raised inside a handler is not a rejection but a bug the input found:
it is counted apart, as ``handler_error``, and logged with its stack.
"""

import heapq
import itertools
import threading
import time

from . import codec
from .. import ros_protocol as rp

HANDLER_ERROR = 'handler_error'     # the reason under which handler exceptions are counted


class Diagnostics:
    """
    Counts rejected inputs of a node and publishes them on /diagnostics (DiagnosticArray).

    Every rejected input is counted, but a flood of them must not cost the node its
    throughput (a foreign node on the domain can publish thousands a second): each
    reason is logged at most once per ``log_period`` s (the next line says how many
    were held back), and a rejection publishes the counts at most once per
    ``publish_period`` s. The node's own periodic :meth:`maybe_publish` publishes the
    final counts after the flood stops.
    """

    def __init__(self, node, name, log_period=1.0, publish_period=0.5):
        from diagnostic_msgs.msg import DiagnosticArray
        self.node = node
        self.name = name
        self.counts = {}
        self.handler_errors = 0     # exceptions raised inside guarded handlers (bugs)
        self.notes = {}
        self.last = ''
        self.log_period = float(log_period)
        self.publish_period = float(publish_period)
        self.pub = node.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._t_last = -float('inf')
        self.n_published = 0    # DiagnosticArray messages sent (value 'message': 1, 2, ...)
        self._logged = {}       # reason -> (wall time of its last log line, held back since)

    def maybe_publish(self, period=1.0):
        """Publish the status if ``period`` s (wall) passed since the last time (non-blocking)."""
        if time.monotonic() - self._t_last >= period:
            self.publish()

    def handler_error(self, topic, exc):
        """Count and log (with the stack, throttled) an exception a handler raised."""
        import traceback
        self.handler_errors += 1
        stack = ''.join(traceback.format_exception(exc)[-3:])
        self.reject(HANDLER_ERROR, f'{topic}: {type(exc).__name__}: {exc}'[:300] + f'\n{stack}')

    def reject(self, reason, message):
        """Count a rejected input under ``reason``; log and publish it throttled (non-blocking)."""
        self.counts[reason] = self.counts.get(reason, 0) + 1
        self.last = f'{reason}: {message}'
        now = time.monotonic()
        t_logged, held = self._logged.get(reason, (-float('inf'), 0))
        if now - t_logged >= self.log_period:
            more = f' (and {held} more since the last such line)' if held else ''
            self.node.get_logger().warning(f'rejected input ({reason}): {message}{more}')
            self._logged[reason] = (now, 0)
        else:
            self._logged[reason] = (t_logged, held + 1)
        self.maybe_publish(self.publish_period)

    def decode(self, msg, kind, what):
        """
        Return the checked payload of message ``msg``, or None if it was rejected.

        A message that is not a ``kind`` payload of this version (see :func:`codec.decode`) is
        rejected as ``malformed`` with ``what`` (the topic) in the log line.
        """
        try:
            return codec.decode(msg, kind)
        except rp.ProtocolError as exc:
            self.reject('malformed', f'{what}: {exc}')
            return None

    @property
    def rejected(self):
        """Total rejected inputs."""
        return sum(self.counts.values())

    def publish(self):
        """Publish one DiagnosticStatus: OK, or WARN with the rejected counts (non-blocking)."""
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
        self._t_last = time.monotonic()
        status = DiagnosticStatus()
        status.name = f'{self.name}: coordination input'
        status.hardware_id = self.name
        status.level = DiagnosticStatus.WARN if self.counts else DiagnosticStatus.OK
        status.message = (f'{self.rejected} rejected; last {self.last}' if self.counts
                          else 'no rejected input')
        values = [KeyValue(key='rejected', value=str(self.rejected))]
        values += [KeyValue(key=f'rejected.{k}', value=str(v))
                   for k, v in sorted(self.counts.items())]
        values += [KeyValue(key=k, value=str(v)) for k, v in sorted(self.notes.items())]
        self.n_published += 1       # a recording can tell a lost message by it
        values.append(KeyValue(key='message', value=str(self.n_published)))
        status.values = values
        msg = DiagnosticArray()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.status = [status]
        self.pub.publish(msg)


def guarded(topic):
    """
    Decorate a subscription callback ``(self, msg, *args)`` so that no input can raise out of it.

    Anything the handler raises (hostile input reaching an unforeseen path: a bug)
    is counted once as ``handler_error`` with the exception and its stack in the log
    line (``self.diag``, /diagnostics), instead of killing the node's executor; a
    handler rejects bad input itself, with :meth:`Diagnostics.reject`.

    :param topic: the topic name, for the log line.

    """
    import functools

    def wrap(handler):
        @functools.wraps(handler)
        def callback(self, msg, *args):
            watchdog = getattr(self, 'watchdog', None)
            if watchdog is not None:
                watchdog.busy_id = threading.get_ident()     # the thread running it
                watchdog.t_busy = time.monotonic()
            try:
                return handler(self, msg, *args)
            except Exception as exc:  # noqa: B902 - hostile input must not kill the node
                self.diag.handler_error(topic, exc)
                return None
            finally:
                if watchdog is not None:
                    watchdog.t_busy = None
        return callback
    return wrap


class Watchdog:
    """
    A daemon thread beside a node's executor: periodic beats and stuck-callback reports.

    Every ``period`` wall seconds it calls ``beat()`` (the uav node's heartbeat: it
    then tells that the *process* lives even while a long callback or a starved
    executor holds the main thread), and if a :func:`guarded` callback has been
    running for more than ``stall_s`` it logs that callback's stack once (a stuck
    node says where it is stuck). Non-blocking; :meth:`stop` ends the thread.

    :param node: the node (its logger).
    :param period: wall s between checks and beats.
    :param beat: callable or None.
    :param stall_s: wall s after which a running callback counts as stuck.
    :param thread: a :class:`WatchdogThread` that runs this watchdog with others of the
        process (default: a thread of its own).

    """

    def __init__(self, node, period, beat=None, stall_s=5.0, thread=None):
        self.node = node
        self.period = max(0.01, float(period))
        self.beat = beat
        self.stall_s = float(stall_s)
        self.t_busy = None          # wall time the running guarded callback started
        self.reported = None
        self.main_id = threading.get_ident()
        self.busy_id = None         # the thread of the running guarded callback
        self._stop = threading.Event()
        self._shared = thread
        if thread is not None:
            thread.add(self)
            return
        self._thread = threading.Thread(target=self._run, name=f'{node.get_name()}-watchdog',
                                        daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.wait(self.period) and self.check():
            pass

    def check(self):
        """Beat, and report a stuck callback (watchdog thread); False once the node ends."""
        try:
            if self.beat is not None:
                self.beat()
            self._check_stall()
        except Exception as exc:  # noqa: B902 - a shutting-down node: stop quietly
            if self._stop.is_set() or not self.node.context.ok():
                return False
            self.node.get_logger().warning(f'watchdog: {type(exc).__name__}: {exc}')
        return True

    def _check_stall(self):
        import sys
        import traceback
        started = self.t_busy
        if started is None or started == self.reported:
            return
        busy = time.monotonic() - started
        if busy < self.stall_s:
            return
        self.reported = started
        frame = sys._current_frames().get(self.busy_id or self.main_id)
        stack = ''.join(traceback.format_stack(frame)) if frame is not None else '?'
        self.node.get_logger().error(f'a callback has been running for {busy:.1f} s; its '
                                     f'stack:\n{stack}')

    @property
    def stopped(self):
        """Whether :meth:`stop` was called."""
        return self._stop.is_set()

    def stop(self):
        """End the thread (returns at once; the thread ends within ``period``)."""
        self._stop.set()
        if self._shared is not None:
            self._shared.remove(self)


class WatchdogThread:
    """
    One daemon thread that runs the :class:`Watchdog` checks of several nodes of a process.

    Each watchdog still beats every its own ``period`` s, from this thread, never from an
    executor: a process of several uav nodes (:mod:`.uav_group`) wakes once per period
    for all of them instead of once per node. A stopped watchdog is dropped; the thread
    waits idle while it has none; :meth:`stop` ends it. Non-blocking.

    :param name: the thread's name.

    """

    def __init__(self, name='watchdogs'):
        self._lock = threading.Lock()
        self._due = []              # heap of (wall s it is due, tie-break, Watchdog)
        self._count = itertools.count()
        self._wake = threading.Event()
        self._ended = False
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def remove(self, dog):
        """Stop running ``dog`` (no reference to it, or its node, is kept)."""
        with self._lock:
            self._due = [item for item in self._due if item[2] is not dog]
            heapq.heapify(self._due)

    def stop(self, timeout=1.0):
        """End the thread; blocks until it ended, at most ``timeout`` s."""
        with self._lock:
            self._ended = True
            self._due = []
        self._wake.set()
        self._thread.join(timeout)

    def add(self, dog):
        """Run ``dog`` from this thread, its first check ``dog.period`` s from now."""
        with self._lock:
            heapq.heappush(self._due, (time.monotonic() + dog.period, next(self._count), dog))
        self._wake.set()

    def _run(self):
        while True:
            dog = None              # none kept while it waits
            with self._lock:
                if self._ended:
                    return
                wait = self._due[0][0] - time.monotonic() if self._due else None
            if wait is None or wait > 0:
                self._wake.wait(wait)
                self._wake.clear()
                continue
            with self._lock:
                if not self._due:
                    continue        # removed meanwhile
                t_due, _, dog = heapq.heappop(self._due)
            if dog.stopped or not dog.check():
                continue
            now = time.monotonic()
            t_next = t_due + dog.period
            with self._lock:        # on time; after a stall from now, without a burst
                if self._ended or dog.stopped:
                    continue
                heapq.heappush(self._due, (t_next if t_next > now else now + dog.period,
                                           next(self._count), dog))


def check_sender(diag, data, sender, what):
    """
    Whether payload ``data`` names ``sender``, the UAV whose own topic it came on.

    Otherwise it is rejected as ``impersonation`` (logged, counted): a node may speak
    only for the UAV whose topic it publishes on (SROS2 can pin that topic to it).
    """
    if data.get('uav') == sender:
        return True
    diag.reject('impersonation', f'{what} of {sender} names UAV {data.get("uav")!r:.40}')
    return False


def check_zones_message(diag, msg, pipe_map, kept):
    """
    Return the zone table to keep after ``msg`` on /booby/zones: the first valid one counts.

    A payload that is not a valid table for ``pipe_map`` (:func:`protocol.checks.check_zones`),
    or a valid one that differs from the table ``kept``, is rejected (counted in ``diag``).
    """
    try:
        data = codec.decode(msg, 'zones')
        zoning = rp.check_zones(data, pipe_map)
        if kept is not None and data['checksum'] != kept['checksum']:
            raise rp.ProtocolError('a second, different zone table')
    except rp.ProtocolError as exc:
        diag.reject('malformed', f'{rp.TOPIC_ZONES}: {exc}')
        return kept
    if kept is not None:
        return kept
    data['zoning'] = zoning
    return data


def check_plan_message(diag, msg, n_uavs, n_cells, kept, want=None):
    """
    Return the plan to keep after ``msg`` on /booby/plan: the first valid one counts.

    Once a plan is kept, later samples (central_control repeats it) are not decoded.
    A payload that is not a plan of this fleet and map (:func:`protocol.checks.check_plan`),
    or whose checksum is not ``want`` (the zone table's ``plan_checksum``, if known), is
    rejected (counted in ``diag``).
    """
    if kept is not None:
        return kept
    try:
        data = rp.check_plan(codec.decode(msg, 'plan'), n_uavs, n_cells)
        if want is not None and data['checksum'] != want:
            raise rp.ProtocolError('not the plan the zone table names (forged?)')
    except rp.ProtocolError as exc:
        diag.reject('malformed', f'{rp.TOPIC_PLAN}: {exc}')
        return None
    return data

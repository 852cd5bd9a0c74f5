#!/usr/bin/env python3
"""
Measure the rclpy transport floor between processes on this host (bench_ros_mission's floors).

Two figures, each from helper processes this script starts of itself (``--pong``,
``--ping``, ``--sink``) on a domain of their own, with the mission's ``ordered`` QoS and
the nodes' executor:

- ``round_trip_s``: the mean wall s of one bare ping-pong (a 1 KB turn, a 300 B answer)
  between two processes, so ``decisions x round trip`` is the least a mission of strictly
  sequential world -> uav -> world turns can take here, whatever the nodes do;
- ``delivery_cpu_s``: the CPU s one of U reader processes spends per 1 KB message it
  receives from one writer (each reader measures its own CPU between the first message
  and an end marker, so no figure depends on how fast the readers are stopped).

Every helper runs in a session of its own and is killed with its process group when the
measurement ends, whatever happens (``helpers``); a reader honours SIGTERM at any point
of its life. Usage: ``python benchmarks/ros_floor.py [--uavs 16 64] [--domain-id 91]``
prints both figures (blocks for about 10 s + 1 s per reader).
"""

import argparse
import contextlib
import os
import signal
import subprocess
import sys
import time

END = 'end'     # the writer's last message to the readers


def helper_env(domain_id):
    """Environment of the helper processes: their own domain, UDP loopback, localhost only."""
    from booby_inspection.commands.uav_groups import discovery_env
    return discovery_env(dict(os.environ, ROS_DOMAIN_ID=str(domain_id),
                              ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                              FASTDDS_BUILTIN_TRANSPORTS=os.environ.get(
                                  'FASTDDS_BUILTIN_TRANSPORTS', 'UDPv4')), shm=False)


@contextlib.contextmanager
def helpers(role, count, domain_id):
    """
    Start ``count`` helper processes of ``role`` (``'pong'``, ``'sink'``); yield the Popens.

    On leaving (normally or not) each still running gets SIGTERM, then after 5 s SIGKILL,
    sent to its whole process group (blocks until each has ended).
    """
    env = helper_env(domain_id)
    procs = []
    try:
        for _ in range(count):
            procs.append(subprocess.Popen([sys.executable, os.path.abspath(__file__),
                                           '--' + role], env=env, stdout=subprocess.PIPE,
                                          text=True, start_new_session=True))
        yield procs
    finally:
        stop(procs, grace=5.0)
        for p in procs:
            p.stdout.close()


def stop(procs, grace):
    """SIGTERM every running process's group, SIGKILL what is left after ``grace`` s (blocks)."""
    for sig, wait in ((signal.SIGTERM, grace), (signal.SIGKILL, 10.0)):
        running = [p for p in procs if p.poll() is None]
        for p in running:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, sig)
        deadline = time.monotonic() + wait
        for p in running:
            with contextlib.suppress(subprocess.TimeoutExpired):
                p.wait(timeout=max(0.0, deadline - time.monotonic()))


def node_and_executor(name):
    """Init rclpy without its signal handlers; return a node and the nodes' executor."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from booby_inspection.nodes.runtime import make_executor
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(name)
    executor = make_executor()
    executor.add_node(node)
    return node, executor


def pong():
    """Answer every /bench/ping with a 300 B /bench/pong until SIGTERM (the other process)."""
    stopped = []
    signal.signal(signal.SIGTERM, lambda *_: stopped.append(1))
    from std_msgs.msg import String

    from booby_inspection import ros_protocol as rp
    node, executor = node_and_executor('bench_pong')
    pub = node.create_publisher(String, '/bench/pong', rp.qos('ordered'))
    answer = String(data='x' * 300)
    node.create_subscription(String, '/bench/ping', lambda msg: pub.publish(answer),
                             rp.qos('ordered'))
    while not stopped:
        executor.spin_once(timeout_sec=0.2)


def ping(n=3000, warmup=200):
    """Ping /bench/ping, wait for each /bench/pong; print the mean round trip (s)."""
    from std_msgs.msg import String

    from booby_inspection import ros_protocol as rp
    node, executor = node_and_executor('bench_ping')
    pub = node.create_publisher(String, '/bench/ping', rp.qos('ordered'))
    got = [0]
    node.create_subscription(String, '/bench/pong', lambda msg: got.__setitem__(
        0, got[0] + 1), rp.qos('ordered'))
    message = String(data='x' * 1000)
    deadline = time.monotonic() + 60
    while (pub.get_subscription_count() < 1 or got[0] == 0) and time.monotonic() < deadline:
        pub.publish(message)
        executor.spin_once(timeout_sec=0.1)
    t0 = None
    for i in range(warmup + n):
        if i == warmup:
            t0 = time.perf_counter()
        k = got[0]
        pub.publish(message)
        while got[0] == k:
            executor.spin_once(timeout_sec=0.2)
    print((time.perf_counter() - t0) / n)


def round_trip_s(domain_id):
    """Return the mean wall s of one bare rclpy ping-pong between two processes (blocks)."""
    with helpers('pong', 1, domain_id):
        out = subprocess.run([sys.executable, os.path.abspath(__file__), '--ping'],
                             env=helper_env(domain_id), check=True, capture_output=True,
                             text=True, timeout=300).stdout
    return float(out.split()[-1])


def sink():
    """
    Count the /bench/fan messages up to the end marker; print ``count cpu_s`` (a reader).

    ``cpu_s`` is this process's CPU time from the first message to the end marker. SIGTERM
    (at any time, start-up included) ends it early, printing what it has.
    """
    stopped = []
    signal.signal(signal.SIGTERM, lambda *_: stopped.append(1))
    from std_msgs.msg import String

    from booby_inspection import ros_protocol as rp
    seen = {'count': 0, 'cpu0': None, 'cpu1': None}

    def on_message(msg):
        now = time.process_time()
        if msg.data == END:
            seen['cpu1'] = now
        elif seen['cpu0'] is None:
            seen['cpu0'] = now
        else:
            seen['count'] += 1      # the first message only starts the clock
    if not stopped:
        node, executor = node_and_executor('bench_sink')
        node.create_subscription(String, '/bench/fan', on_message, rp.qos('ordered'))
        while not stopped and seen['cpu1'] is None:
            executor.spin_once(timeout_sec=0.1)
    if seen['cpu1'] is None:
        seen['count'] = 0       # stopped early: no figure
    print(seen['count'], (seen['cpu1'] or 0.0) - (seen['cpu0'] or 0.0), flush=True)


def cpu_s(pid):
    """Return the user + system CPU seconds ``pid`` has used so far, or None."""
    try:
        with open(f'/proc/{pid}/stat') as f:
            fields = f.read().rsplit(')', 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
    except (OSError, IndexError, ValueError):
        return None


def settle(procs, timeout):
    """Wait until the readers' CPU grows by less than 10 ms per reader in 1 s (blocks)."""
    deadline = time.monotonic() + timeout
    before = sum(cpu_s(p.pid) or 0.0 for p in procs)
    while time.monotonic() < deadline:
        time.sleep(1.0)
        now = sum(cpu_s(p.pid) or 0.0 for p in procs)
        if now - before < 0.01 * len(procs):
            return
        before = now


def delivery_cpu_s(domain_id, readers, n=1500, period=0.002):
    """
    Return the CPU s one reader process spends per message it receives (blocks).

    ``readers`` processes subscribe to one topic (the mission's ``ordered`` QoS and the
    nodes' executor); this process publishes ``n`` 1 KB messages, one per ``period`` s,
    then an end marker. Each reader prints how many it got and its CPU s in between; the
    figure is their total CPU over their total count (readers that saw no end marker
    within 30 s + 1 s per reader count for nothing). The replicas of a mission pay this
    for every log message they get, besides applying its entries. Blocks for about 10 s
    + 1 s per reader; NaN when no reader reported.
    """
    import rclpy
    from std_msgs.msg import String

    from booby_inspection import ros_protocol as rp
    with helpers('sink', readers, domain_id) as procs:
        context = rclpy.Context()
        try:
            rclpy.init(context=context, domain_id=domain_id)   # this process's env untouched
            node = rclpy.create_node('bench_fan', context=context)
            pub = node.create_publisher(String, '/bench/fan', rp.qos('ordered'))
            deadline = time.monotonic() + 30 + 2.0 * readers
            while pub.get_subscription_count() < readers and time.monotonic() < deadline:
                time.sleep(0.1)
            settle(procs, timeout=10 + 0.5 * readers)     # the readers' start-up CPU
            message = String(data='x' * 1000)
            for _ in range(n + 1):
                pub.publish(message)
                time.sleep(period)
            pub.publish(String(data=END))
            deadline = time.monotonic() + 30 + 1.0 * readers
            for p in procs:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.wait(timeout=max(0.0, deadline - time.monotonic()))
            node.destroy_node()
        finally:
            context.try_shutdown()
        stop(procs, grace=5.0)     # the stragglers print what they have and end
        reports = []
        for p in procs:
            words = p.stdout.read().split()
            if len(words) >= 2:
                reports.append((int(words[-2]), float(words[-1])))
    got = sum(count for count, _ in reports)
    return sum(cpu for _, cpu in reports) / got if got else float('nan')


def main(argv=None):
    """Print both floors for each reader count, or run as a helper process."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--uavs', type=int, nargs='+', default=[16],
                        help='reader counts of the delivery measurement (default 16)')
    parser.add_argument('--domain-id', type=int, default=91)
    for role in ('pong', 'ping', 'sink'):
        parser.add_argument('--' + role, action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.pong:
        return pong()
    if args.ping:
        return ping()
    if args.sink:
        return sink()
    print(f'round trip {1e6 * round_trip_s(args.domain_id):.0f} us', flush=True)
    for readers in args.uavs:
        per_msg = delivery_cpu_s(args.domain_id + 1, readers)
        print(f'{readers} readers: {1e6 * per_msg:.0f} us of CPU per 1 KB message a reader '
              'receives', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())

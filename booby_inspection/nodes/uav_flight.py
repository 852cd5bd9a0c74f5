"""
A uav node's aircraft: which flight backend, and the duties of a real-time flight.

With ``flight_backend: sim`` the world simulates every leg and the node only follows
(:class:`~.flight_backend.SimFlightBackend`). With ``crazyswarm`` the robot flies for
real (:class:`~.crazyswarm_backend.CrazyswarmBackend`) and :class:`RealTimeFlight`:

- reports each arrival (the robot's pose at its leg's goal, wall time) on
  ``/booby/<uav>/arrival``, and again every ``report_period`` s until the world's log
  shows it;
- takes the UAV out of the mission when a go_to does not arrive in time (the backend's
  deadline: the robot lands), or when the measured battery no longer holds the way home
  (the flight, the landing, the time to notice) plus ``battery_margin`` J, costed at the
  model's drain or at the drain measured over the last ``drain_window`` s when that is
  clearly worse: the robot goes home and lands, the node stops heartbeating and the fleet
  covers for it (``EnergyModel.must_return``; the plan's ``battery_reserve`` must cover
  what the guard keeps, else it warns);
- measures the time from each arrival report to the next go_to sent (the real-time
  mission's extra latency per decision).
"""

import time


from . import codec
from .flight_backend import SimFlightBackend
from .runtime import steady_clock
from .. import ros_protocol as rp


def make_backend(node):
    """Return the FlightBackend of ``node``'s ``flight_backend`` parameter (a uav node)."""
    if not node.realtime:
        return SimFlightBackend(node, node.name, node.depot_xy, node.config.battery_capacity,
                                node.on_flight)
    from .crazyswarm_backend import CrazyswarmBackend, CrazyswarmSettings
    from ..core.separation import SeparationModel
    p, cfg = node.p, node.config
    sep = SeparationModel.from_config(cfg)      # the plan's clock: climbs, take-offs
    settings = CrazyswarmSettings(
        altitude=cfg.inspection_altitude, speed=cfg.speed, tolerance=p.arrival_tolerance,
        timeout_factor=p.go_to_timeout_factor, timeout_margin=p.go_to_timeout_margin,
        takeoff_duration=cfg.takeoff_duration, floor=cfg.airspace_floor,
        waypoint_tolerance=max(0.005, 0.5 * cfg.separation_position_margin),
        clock=lambda path: sep.times(path, cfg.speed))
    node.flight = RealTimeFlight(node)
    return CrazyswarmBackend(node, node.name, node.depot_xy, node.config.battery_capacity,
                             settings, node.flight.arrived, node.flight.failed)


class RealTimeFlight:
    """
    The real-time duties of a uav node; see the module docstring. Non-blocking.

    :param node: the uav node (it has ``name``, ``p``, ``energy``, ``depot_xy``,
        ``backend``, ``silent``, ``replica`` and ``go_silent(code, why)``).

    """

    def __init__(self, node):
        self.node = node
        self.pub = node.create_publisher(codec.topic_class('arrival'),
                                         rp.arrival_topic(node.name), rp.qos('ordered'))
        self.leg_cell = -1           # the cell of the leg being flown
        self.report = None           # the arrival report the world has not shown yet
        self.t_reported = None       # wall time of the last report
        self.latencies = []          # s from an arrival report to the next go_to
        self.samples = []            # (wall s, J) of the battery while flying
        self.blind_since = None      # monotonic s since it flies with no /<cf>/status heard
        self.blind_warned = False
        node.create_timer(node.p.report_period, self.watch, clock=steady_clock())
        need = node.energy.guard_need(node.p.battery_margin, self.extra_s())
        if node.energy.reserve < need:
            node.get_logger().warning(
                f'battery_reserve {node.energy.reserve:g} J is below the {need:.0f} J the '
                'battery guard keeps beyond the flight home (battery_margin plus landing and '
                'the time to notice): it may send a robot home before its planned swap')

    def decided(self, flight):
        """
        Take this UAV's accepted decision: its leg (``flight``), or None (WAIT).

        The latency from the last arrival report to this go_to is measured; a WAIT is not
        a go_to, so it ends that measurement without one.
        """
        if flight is not None:
            self.leg_cell = int(flight['cell'])
            if self.t_reported is not None:
                self.latencies.append(time.monotonic() - self.t_reported)
        self.t_reported = None

    def shown(self):
        """Stop repeating the report: the world's log shows this UAV's last arrival."""
        self.report = None

    def arrived(self, x, y, z, wall):
        """Backend: the robot reached its leg's goal at (x, y, z) m, ``wall`` epoch s."""
        node = self.node
        if self.leg_cell < 0 or node.silent:
            return
        self.report = codec.message('arrival', uav=node.name, cell=self.leg_cell,
                                    wall=float(wall), x=x, y=y, z=z)
        self.leg_cell = -1
        self.t_reported = time.monotonic()
        self.pub.publish(self.report)

    def failed(self, reason):
        """Backend: the robot did not do what it was told in time: land it, leave."""
        self.node.backend.land()
        self.node.go_silent(4, f'flight failed: {reason}; landing and leaving the mission',
                            linger=True)

    def watch(self):
        """Steady timer: repeat an unshown report; the go_to deadline; the battery guard."""
        node = self.node
        if node.silent or node.finished or node.replica is None:
            return
        if self.report is not None:
            self.pub.publish(self.report)
        backend = node.backend
        backend.check_deadline()
        st = backend.state()
        self.check_status_heard(st.mode != 'landed' and backend.flying is None)
        energy = node.energy
        left = backend.battery() * energy.capacity
        rate = self.drain_rate(left, st.mode != 'landed', node.p.drain_window)
        if st.mode != 'landed' and energy.must_return(left, (st.x, st.y), node.depot_xy,
                                                      node.p.battery_margin, rate,
                                                      self.extra_s()):
            backend.return_home(node.depot_xy, node.config.inspection_altitude)
            node.go_silent(5, f'measured battery {100 * backend.battery():.0f} % no longer holds '
                              'the flight home plus the reserve: going home, leaving the mission',
                           linger=True)

    def check_status_heard(self, blind):
        """Warn once when the robot has flown 5 s with no /<cf>/status: the guard is blind."""
        if not blind:
            self.blind_since = None
        elif self.blind_since is None:
            self.blind_since = time.monotonic()
        elif time.monotonic() - self.blind_since > 5.0 and not self.blind_warned:
            self.blind_warned = True
            name = self.node.name
            self.node.get_logger().warning(
                f'{name}: flying with no /{name}/status heard: no battery reading, the battery '
                'guard is blind (enable the status logging in crazyflies.yaml)')

    def extra_s(self):
        """Return the s in the air the way home takes beyond the flight: landing, noticing."""
        return self.node.config.takeoff_duration + 2 * self.node.p.report_period

    def drain_rate(self, left, flying, window=6.0):
        """
        Return the measured drain (J/s) over the last ``window`` s of flight, or None.

        ``left`` is the energy the robot reports now (J); samples taken on the ground are
        dropped (a landing on the pad refills the battery).
        """
        now = time.monotonic()
        if not flying:
            self.samples = []
            return None
        self.samples = [(t, e) for t, e in self.samples if now - t <= window] + [(now, left)]
        t_old, e_old = self.samples[0]
        return (e_old - left) / (now - t_old) if now - t_old >= window / 2 else None

    def summary(self):
        """Return a line on the arrival-to-go_to latencies (median, 99th percentile), or ''."""
        if not self.latencies:
            return ''
        ms = sorted(1e3 * v for v in self.latencies)
        p99 = ms[min(len(ms) - 1, int(0.99 * len(ms)))]
        return (f'arrival report to next go_to over {len(ms)} legs: median {ms[len(ms) // 2]:.1f}'
                f' ms, p99 {p99:.1f} ms, max {ms[-1]:.1f} ms')

"""
The Crazyswarm2 flight backend: a real (or stand-in) Crazyflie through crazyflie_server.

It drives one robot with Crazyswarm2's per-robot interface, names relative to the robot
(``/<cf>/takeoff``, ``/<cf>/go_to``, ``/<cf>/land``, ``/<cf>/notify_setpoints_stop``,
``/<cf>/emergency``), and reads ``/<cf>/pose`` (position) and ``/<cf>/status`` (battery
voltage, power state). Every command is an asynchronous service call: nothing blocks but
:meth:`CrazyswarmBackend.shutdown`. A go_to's duration is its distance over the mission
speed; it has *arrived* when the reported pose is within ``tolerance`` m of the goal, and
it has *failed* when that has not happened ``timeout_factor`` x its duration +
``timeout_margin`` s after it was sent (a dead link, a robot that stopped obeying).
A leg through the depot (a battery swap) is flown as go_to depot, land (the swap: on the
ground with its motors idle, as ``/<cf>/status`` says), take off, go_to the cell; only the
cell's arrival is reported. The types come from
``crazyflie_interfaces`` (Crazyswarm2's, or the project's build of it), imported here only.
"""

from dataclasses import dataclass
import math
import time
from typing import Callable, Optional

from geometry_msgs.msg import PoseStamped
from rclpy.qos import qos_profile_sensor_data

from .flight_backend import FlightBackend, FlightState
from .flight_steps import path_steps
from ..core import battery as lipo

LANDED_Z = 0.03     # m: a robot this close to the ground it stood on before take-off is down
MIN_DURATION = 0.1  # s: the shortest go_to duration sent


@dataclass(frozen=True)
class CrazyswarmSettings:
    """
    How the backend flies. Units: m, m/s, s.

    :ivar altitude: flight altitude over the pipes.
    :ivar speed: the mission speed (a go_to's duration is its distance over it).
    :ivar tolerance: a pose this close to the goal (3-D) is an arrival.
    :ivar timeout_factor: a go_to fails after this many times its duration...
    :ivar timeout_margin: ...plus this many s.
    :ivar takeoff_duration: take-off and landing time.
    :ivar floor: the pads' altitude (m): a planned path's point there is a landing.
    :ivar waypoint_tolerance: m, a planned path's point before its goal is passed this
        close (half the plan's ``separation_position_margin``: a climb left ``tolerance``
        short would cross under a crossing layer).
    :ivar clock: callable(path) -> the plan's s at each point of a path (k, 3; m) from its
        departure (SeparationModel.times): a go_to lasts what the plan says (None: its
        distance over ``speed``).

    """

    altitude: float = 1.0
    speed: float = 1.0
    tolerance: float = 0.1
    timeout_factor: float = 2.0
    timeout_margin: float = 3.0
    takeoff_duration: float = 2.0
    floor: float = 0.0
    waypoint_tolerance: float = 0.015
    clock: Optional[Callable] = None

    def __post_init__(self):
        """Refuse impossible values."""
        if not (self.speed > 0 and self.tolerance > 0 and self.timeout_factor >= 1
                and self.timeout_margin >= 0 and self.takeoff_duration > 0):
            raise ValueError('CrazyswarmSettings needs speed > 0, tolerance > 0, '
                             'timeout_factor >= 1, timeout_margin >= 0, takeoff_duration > 0')


def _duration(seconds):
    from builtin_interfaces.msg import Duration
    seconds = max(0.0, float(seconds))
    return Duration(sec=int(seconds), nanosec=int((seconds - int(seconds)) * 1e9))


class CrazyswarmBackend(FlightBackend):
    """
    One Crazyflie behind crazyflie_server; see the module docstring.

    :param node: the uav node (service clients, subscriptions, a timer, its logger).
    :param name: the robot's name (crazyflies.yaml), its topics' and services' prefix.
    :param home: (x, y) of the depot (m).
    :param capacity: battery capacity (J), to report the state of charge as energy.
    :param settings: :class:`CrazyswarmSettings`.
    :param on_arrival: callable(x, y, z, wall_time) told of each leg's arrival.
    :param on_failure: callable(reason) told when a go_to fails.

    """

    def __init__(self, node, name, home, capacity, settings, on_arrival, on_failure):
        from crazyflie_interfaces.msg import Status
        from crazyflie_interfaces.srv import Arm, GoTo, Land, NotifySetpointsStop, Takeoff
        from std_srvs.srv import Empty
        self.node = node
        self.name = name
        self.home = (float(home[0]), float(home[1]))
        self.settings = settings
        self.on_arrival, self.on_failure = on_arrival, on_failure
        self._types = {'takeoff': Takeoff, 'land': Land, 'go_to': GoTo,
                       'notify_setpoints_stop': NotifySetpointsStop, 'emergency': Empty}
        self.arm_client = node.create_client(Arm, f'/{name}/arm')   # hardware server only
        self.clients = {kind: node.create_client(srv, f'/{name}/{kind}')
                        for kind, srv in self._types.items()}
        self._state = FlightState(x=self.home[0], y=self.home[1], battery=float(capacity),
                                  capacity=float(capacity))
        self.pm_state = None
        self.flying = None          # the IS_FLYING bit of the last /status (None: none yet)
        self.pose_seen = False
        self.ground_z = None        # z of the ground it stood on (its first pose), m
        self.want_z = None          # the take-off altitude asked for (m)
        self.took_off = None        # the take-off altitude sent to the server (m)
        self.steps = []             # what is left of the current leg: ('go_to', goal) ...
        self.deadline = None        # wall time by which the current go_to must arrive
        self.arrivals = 0
        self._wait_end = 0.0        # wall s the current hold of a leg ends
        self._step_end = 0.0        # monotonic s the current step's planned duration ends
        node.create_subscription(PoseStamped, f'/{name}/pose', self._on_pose,
                                 qos_profile_sensor_data)
        node.create_subscription(Status, f'/{name}/status', self._on_status,
                                 qos_profile_sensor_data)
        self.low_power = Status.PM_STATE_LOW_POWER
        self.is_flying = Status.SUPERVISOR_INFO_IS_FLYING

    # -- FlightBackend -------------------------------------------------------
    def ready(self):
        """Whether every service is advertised and its pose heard (it takes off with a leg)."""
        return self.linked()

    def linked(self):
        """Whether every service is advertised and the pose heard (non-blocking)."""
        return self.pose_seen and all(c.service_is_ready() for c in self.clients.values())

    def take_off(self, z):
        """
        Note the flight altitude ``z`` m; the robot takes off with its first leg.

        A real aircraft hovering on the pad while the fleet gets ready spends energy the
        plan does not count, so it stays down until it has somewhere to go.
        """
        self.want_z = float(z)

    def _take_off_now(self, z):
        self.want_z = float(z)
        if self.linked() and self.took_off is None:
            if self.arm_client.service_is_ready():
                from crazyflie_interfaces.srv import Arm
                self.arm_client.call_async(Arm.Request(arm=True))
            if self._call('takeoff', height=self.want_z,
                          duration=_duration(self.settings.takeoff_duration)) is not None:
                self.took_off = self.want_z
                self._state.mode = 'flying'

    def go_to(self, x, y, z):
        """Fly straight to (x, y, z) m at the mission speed (from the ground: take off first)."""
        self._start(self._up(z) + [('go_to', (float(x), float(y), float(z)))])

    def fly_via_depot(self, x, y, z):
        """Fly to the depot, land (battery swap), take off and fly to (x, y, z) m."""
        hx, hy = self.home
        self._start(self._up(z) + [('go_to', (hx, hy, float(z))), ('land', None),
                                   ('take_off', float(z)), ('go_to', (float(x), float(y),
                                                                      float(z)))])

    def fly_path(self, flight):
        """
        Fly a leg along the airspace's path (``flight``: a decision's, non-blocking).

        ``path``: the (x, y, z) m points from the start (through the pad of a swap) to the
        goal; it leaves at ``epoch_depart`` (wall s: holding in place, or on its pad, until
        then), lands on the pad at ``path[pause_at]`` and stays ``pause`` s before it goes
        on, and lands at the end of a ``return`` (the flight home).
        """
        self._start(path_steps(flight, self.settings, self._state.mode == 'landed'))

    def _up(self, z):
        """Return the take-off step a leg needs first if the robot is on the ground."""
        return [('take_off', float(z))] if self._state.mode == 'landed' else []

    def _start(self, steps):
        self.steps = steps
        self._next_step()

    def return_home(self, home, z):
        """Fly to ``home`` (x, y) m at ``z``, then land there (non-blocking; no arrival)."""
        self._start([('go_to', (float(home[0]), float(home[1]), float(z))), ('land', None)])

    def land(self):
        """Land where it is (non-blocking)."""
        self.steps, self.deadline = [], None
        self._call('land', height=0.0, duration=_duration(self._land_s()))
        self._state.mode, self._state.goal = 'landed', None

    def idle(self):
        """Whether no leg is under way (its last step done, or failed)."""
        return not self.steps

    def state(self):
        """Return the last known :class:`FlightState` (pose from /<cf>/pose)."""
        return self._state

    def battery(self):
        """Return the state of charge from the last /<cf>/status voltage (0..1)."""
        return max(0.0, min(1.0, self._state.battery / self._state.capacity))

    def shutdown(self, timeout_s=None):
        """
        Land the aircraft before the node goes away; emergency stop if landing fails.

        Blocks until the robot is down (near the ground it took off from, its motors idle)
        or ``timeout_s`` (default: the landing time + 3 s, for a stand-in or a radio late
        under load; inside the runner's 8 s of grace from the highest crossing layer)
        passed; a second signal meanwhile sends the emergency stop at once. The node's
        context must still be up. Returns what was done:
        'landed', 'emergency', 'emergency (not sent: no server)' or 'nothing'.
        """
        st = self._state
        if self.took_off is None or (self._down() and self.flying is not True):
            return 'nothing'
        from rclpy.executors import SingleThreadedExecutor
        land_s = self._land_s()
        if timeout_s is None:
            timeout_s = land_s + 3.0
        self.steps, self.deadline = [('land', None)], None
        st.goal = None
        future = self._call('land', height=0.0, duration=_duration(land_s))
        previous = self.node.executor
        executor = SingleThreadedExecutor(context=self.node.context)
        try:
            if future is not None:
                executor.add_node(self.node)
                end = time.monotonic() + timeout_s
                while self.steps and time.monotonic() < end:
                    executor.spin_once(timeout_sec=0.05)
                if not self.steps:
                    return 'landed'
        except KeyboardInterrupt:       # asked to hurry: stop the motors now
            self._emergency()
            raise
        finally:
            executor.remove_node(self.node)
            if previous is not None:
                previous.add_node(self.node)
        return self._emergency()

    def emergency(self) -> str:
        """Stop the motors now unless the robot never took off or is down (non-blocking)."""
        if self.took_off is None or (self._down() and self.flying is not True):
            return 'nothing'
        return self._emergency()

    def _emergency(self):
        self.steps = []
        if self._call('emergency') is None:
            return 'emergency (not sent: no server)'
        return 'emergency'

    def _land_s(self):
        """
        Return the s a landing from the current height takes: every robot descends alike.

        ``takeoff_duration`` from the inspection altitude, proportionally longer from a
        crossing layer: robots landing in place at once (the end of a mission, an abort)
        all descend at one speed, so one above another keeps its vertical gap.
        """
        s = self.settings
        ground = self.ground_z if self.ground_z is not None else s.floor
        height = max(0.0, self._state.z - ground)
        return max(MIN_DURATION, s.takeoff_duration * height / max(s.altitude - s.floor, 1e-3))

    def _down(self):
        ground = self.ground_z if self.ground_z is not None else 0.0
        return self._state.z <= ground + LANDED_Z

    # -- inside ----------------------------------------------------------------
    def _call(self, kind, **fields):
        client = self.clients[kind]
        if not client.service_is_ready():
            self.node.get_logger().warning(f'{self.name}: /{self.name}/{kind} is not '
                                           'available; command not sent')
            return None
        request = self._types[kind].Request()
        for key, value in fields.items():
            setattr(request, key, value)
        return client.call_async(request)

    def _next_step(self):
        """Start the next step of the current leg (non-blocking)."""
        if not self.steps:
            return
        kind, arg = self.steps[0]
        s = self.settings
        st = self._state
        duration = s.takeoff_duration
        if kind in ('wait_until', 'wait_for'):      # hold: no command
            self._wait_end = arg if kind == 'wait_until' else time.time() + arg
            self.deadline = time.monotonic() + max(0.0, self._wait_end - time.time()) + \
                s.timeout_margin
            return
        if kind == 'go_to':
            x, y, z = arg[:3]
            duration = max(MIN_DURATION, arg[3] if len(arg) > 3 else
                           math.dist((st.x, st.y, st.z), arg[:3]) / s.speed)
            from geometry_msgs.msg import Point
            self._call('go_to', relative=False, goal=Point(x=x, y=y, z=z), yaw=0.0,
                       duration=_duration(duration))
            st.goal, st.mode = arg[:3], 'flying'
        elif kind == 'land':
            duration = self._land_s()
            self._call('land', height=0.0, duration=_duration(duration))
        else:
            if self.took_off is None:
                self._take_off_now(arg)
            else:
                self._call('takeoff', height=arg, duration=_duration(duration))
            st.mode = 'flying'
        self._step_end = time.monotonic() + duration
        self.deadline = time.monotonic() + s.timeout_factor * duration + s.timeout_margin

    def _done(self, kind, arg, st):
        """
        Whether step ``kind`` is done at state ``st``.

        A planned path's point before its goal (a take-off, a climb) is passed within
        ``waypoint_tolerance``, or within ``tolerance`` once its planned time is over (a
        real robot settling a few cm off goes on, late at most the pose latency).
        """
        if kind in ('wait_until', 'wait_for'):
            return time.time() >= self._wait_end
        if kind == 'land':          # on the ground, motors idle (if /status says: else pose)
            return self._down() and self.flying is not True
        tol = self.settings.tolerance
        if kind == 'go_to':
            close = arg[4] if len(arg) > 4 else tol
            off = math.dist((st.x, st.y, st.z), arg[:3])
        else:                       # take_off: to height arg
            close = self.settings.waypoint_tolerance if self.settings.clock else tol
            off = max(0.0, arg - st.z)
        return off <= close or (off <= tol and time.monotonic() >= self._step_end)

    def _on_pose(self, msg):
        """Follow /<cf>/pose: the position; then the leg."""
        p = msg.pose.position
        st = self._state
        st.x, st.y, st.z = p.x, p.y, p.z
        self.pose_seen = True
        if self.ground_z is None and self.took_off is None:
            self.ground_z = p.z         # where it stands before it ever flies
        self._follow_leg()

    def _follow_leg(self):
        """Step through the current leg as far as the last pose and status allow."""
        st = self._state
        while self.steps and self._done(*self.steps[0], st):
            kind, _ = self.steps.pop(0)
            if kind == 'land':
                st.mode = 'landed'
            if not self.steps:
                self.deadline = None
                if kind == 'go_to':
                    st.goal = None
                    self.arrivals += 1
                    self.on_arrival(st.x, st.y, st.z, time.time())
            else:
                self._next_step()
        self.check_deadline()

    def check_deadline(self):
        """Report a failure if the current step is overdue (call it now and then)."""
        if self.deadline is not None and time.monotonic() > self.deadline:
            kind, arg = self.steps[0] if self.steps else ('?', None)
            self.deadline = None
            self.steps = []
            self.on_failure(f'{kind} {arg} not done within its deadline (pose '
                            f'{self._state.x:.2f}, {self._state.y:.2f}, {self._state.z:.2f})')

    def _on_status(self, msg):
        """Follow /<cf>/status: the battery's state of charge, the power state, flying."""
        self._state.battery = lipo.charge(msg.battery_voltage) * self._state.capacity
        self.pm_state = msg.pm_state
        self.flying = bool(msg.supervisor_info & self.is_flying)
        self._follow_leg()

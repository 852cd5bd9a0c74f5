"""
The flight-backend interface a uav node drives its aircraft through, and the simulated one.

Every call is non-blocking but :meth:`FlightBackend.shutdown`: commands return at once,
``state()`` and ``battery()`` report the last known values. Two implementations:
:class:`SimFlightBackend` (the world simulates every flight; the backend follows its
reports) and :class:`~.crazyswarm_backend.CrazyswarmBackend` (a robot behind
Crazyswarm2's crazyflie_server, which reports its own arrivals).
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass


@dataclass
class FlightState:
    """What a backend knows of its aircraft. Units: m, s, J."""

    mode: str = 'landed'          # landed | flying | returning
    x: float = 0.0                # last commanded / reached position (m, frame world)
    y: float = 0.0
    z: float = 0.0
    goal: tuple = None            # (x, y, z) of the current go_to, or None
    t_arrive: float = 0.0         # sim time of arrival at ``goal`` (s)
    battery: float = 0.0          # energy left (J)
    capacity: float = 1.0         # battery capacity (J)


class FlightBackend(ABC):
    """Take off, go to, land; state and battery. Implementations must not block."""

    @abstractmethod
    def take_off(self, z):
        """Climb to altitude ``z`` (m) over the current position (non-blocking)."""

    @abstractmethod
    def go_to(self, x, y, z):
        """Fly in a straight line to (x, y, z) in frame ``world`` (m) (non-blocking)."""

    @abstractmethod
    def land(self):
        """Land at the current position (non-blocking)."""

    @abstractmethod
    def state(self):
        """Return the current :class:`FlightState` (non-blocking)."""

    def battery(self):
        """Fraction of battery energy left, 0..1 (non-blocking)."""
        st = self.state()
        return max(0.0, min(1.0, st.battery / st.capacity)) if st.capacity > 0 else 0.0

    def ready(self):
        """Whether the aircraft can be commanded (its interface is up)."""
        return True

    def fly_via_depot(self, x, y, z):
        """Fly to (x, y, z) m through the depot for a battery swap (non-blocking)."""
        self.go_to(x, y, z)

    def return_home(self, home, z):
        """Fly back to ``home`` (x, y) m at altitude ``z`` and land there (non-blocking)."""
        self.go_to(float(home[0]), float(home[1]), z)
        self.land()

    def report(self, flight):
        """Take the committed leg of a decision (a ``flight`` field; simulated flights)."""

    def idle(self):
        """Whether no command is under way (the aircraft is where it was sent, or down)."""
        return True

    def check_deadline(self):
        """Report a command that is overdue (backends with their own flights; call it often)."""

    def shutdown(self, timeout_s=3.0):
        """Bring the aircraft down safely before the node ends (may block ``timeout_s``)."""
        return 'nothing'

    def emergency(self) -> str:
        """Stop the motors now if the aircraft may be in the air (non-blocking); what was done."""
        return 'nothing'


class SimFlightBackend(FlightBackend):
    """
    Flight simulated by the world node.

    The world node flies the accepted target of each decision (it holds the
    authoritative record) and reports the flight in the decision's log entry
    (departure, arrival time, battery J, battery-swap trips through the depot), which
    reaches the UAV on its turn topic; the uav node hands it to :meth:`report`.
    ``go_to`` only records the command, which in simulation the world already knows
    from the decision.

    :param node: the rclpy node (for logging).
    :param uav_name: the UAV's name (fleet file).
    :param home: (x, y) of the depot (m).
    :param capacity: battery capacity (J).
    :param on_flight: optional callable(dict) told of each flight report.

    """

    def __init__(self, node, uav_name, home, capacity, on_flight=None):
        self.node = node
        self.name = uav_name
        self._state = FlightState(x=float(home[0]), y=float(home[1]), battery=float(capacity),
                                  capacity=float(capacity))
        self.on_flight = on_flight
        self.commands = []

    def take_off(self, z):
        """Record the take-off (take-off time is 0 in the mission model)."""
        self._state.mode = 'flying'
        self._state.z = float(z)
        self.commands.append(('take_off', float(z)))

    def go_to(self, x, y, z):
        """Record the go-to command; the world simulates it."""
        self._state.goal = (float(x), float(y), float(z))
        self.commands.append(('go_to', float(x), float(y), float(z)))
        del self.commands[:-100]

    def land(self):
        """Record the landing."""
        self._state.mode = 'landed'
        self._state.z = 0.0
        self.commands.append(('land',))

    def state(self):
        """Return the state of the last flight report."""
        return self._state

    def report(self, data):
        """Follow the world's flight report of an accepted decision (non-blocking)."""
        if not isinstance(data, dict) or data.get('uav') != self.name:
            return
        st = self._state
        st.x, st.y = float(data.get('x', st.x)), float(data.get('y', st.y))
        st.t_arrive = float(data['t_arrive'])
        st.battery = float(data.get('battery', st.battery))
        st.mode = 'returning' if data.get('return') else 'flying'
        if self.on_flight is not None:
            self.on_flight(data)

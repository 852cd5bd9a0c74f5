"""
One simulated Crazyflie of the stand-in server: a kinematic model, a battery, faults (ROS-free).

Like Crazyswarm2's ``none`` simulator backend the robot follows its commands exactly,
here at a finite speed: a take-off climbs at ``climb_speed``, a go_to flies a straight
line at the speed its duration asks for (capped at ``max_speed``), a landing descends.
Its battery drains at ``energy_rate`` J/s while airborne; a landing on the charging pad
(within ``pad_radius`` of its home) fills it again (the mission's battery swap). Faults
for tests and demos: *dropped* (link loss: no pose, no status, no service answers),
*frozen* (it hangs in the air and stops obeying, but still reports) and ``drain`` (its
battery empties that many times faster than ``energy_rate``). Units: m, s, J.
"""

from dataclasses import dataclass, field
import math
from typing import Optional, Tuple


@dataclass
class RobotParams:
    """
    The model's constants; validated on creation.

    :ivar max_speed: horizontal speed limit (m/s).
    :ivar climb_speed: take-off and landing speed (m/s).
    :ivar capacity: battery energy when full (J).
    :ivar energy_rate: drain while airborne (J/s).
    :ivar pad_radius: a landing this close to home recharges (m).

    """

    max_speed: float = 2.0
    climb_speed: float = 1.0
    capacity: float = 2430.0
    energy_rate: float = 5.8
    pad_radius: float = 0.3

    def __post_init__(self):
        """Refuse impossible values."""
        for name in ('max_speed', 'climb_speed', 'capacity'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)!r}')
        if not self.energy_rate >= 0 or not self.pad_radius >= 0:
            raise ValueError('energy_rate and pad_radius must be >= 0')


@dataclass
class Robot:
    """
    One robot's state; :meth:`step` advances it by ``dt`` s.

    :ivar name: its name (crazyflies.yaml).
    :ivar home: (x, y) of its start and charging pad (m).

    """

    name: str
    home: Tuple[float, float]
    params: RobotParams = field(default_factory=RobotParams)
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    energy: float = 0.0            # J left
    goal: Optional[Tuple[float, float, float]] = None
    speed: float = 0.0             # m/s of the current go_to
    vz: float = 0.0                # m/s of the current climb or descent (signed)
    z_goal: float = 0.0
    dropped: bool = False
    frozen: bool = False
    flown: float = 0.0             # m flown in all (horizontal and vertical)
    drain: float = 1.0             # x energy_rate: a battery that drains faster (tests)

    def __post_init__(self):
        """Start on the pad, full."""
        self.x, self.y = (float(v) for v in self.home)
        self.energy = self.params.capacity

    @property
    def airborne(self) -> bool:
        """Whether it is off the ground."""
        return self.z > 1e-6 or self.vz > 0

    def take_off(self, height: float, duration: float) -> None:
        """Climb to ``height`` m (at the climb speed, or slower to take ``duration`` s)."""
        if self.frozen or self.energy <= 0:
            return
        self.z_goal = max(0.0, float(height))
        dz = abs(self.z_goal - self.z)
        self.vz = math.copysign(min(self.params.climb_speed,
                                    dz / duration if duration > 0 else math.inf),
                                self.z_goal - self.z) if dz > 0 else 0.0

    def land(self, duration: float) -> None:
        """Descend to the ground."""
        self.goal = None
        self.take_off(0.0, duration)

    def go_to(self, x: float, y: float, z: float, duration: float) -> None:
        """Fly straight to (x, y, z) m in ``duration`` s, or slower at the speed limit."""
        if self.frozen or not self.airborne:
            return
        self.goal = (float(x), float(y), float(z))
        dist = math.dist((self.x, self.y), self.goal[:2])
        self.speed = self.params.max_speed if duration <= 0 else \
            min(self.params.max_speed, dist / duration)
        self.take_off(z, duration)

    def stop(self) -> None:
        """Emergency: motors off, it falls (here: it is on the ground at once)."""
        self.goal, self.vz, self.z = None, 0.0, 0.0

    def step(self, dt: float) -> None:
        """Advance ``dt`` s: move toward the goals, drain the battery, recharge on the pad."""
        if self.frozen or self.dropped:
            if self.airborne:       # a hanging robot still burns energy
                self.energy = max(0.0, self.energy - self.drain * self.params.energy_rate * dt)
            return
        was_airborne = self.airborne
        if self.vz:
            dz = self.z_goal - self.z
            move = math.copysign(min(abs(dz), abs(self.vz) * dt), dz)
            self.z += move
            self.flown += abs(move)
            if abs(self.z_goal - self.z) < 1e-9:
                self.z, self.vz = self.z_goal, 0.0
        if self.goal is not None:
            gx, gy, _ = self.goal
            d = math.dist((self.x, self.y), (gx, gy))
            step = min(d, self.speed * dt)
            if d > 0:
                self.x += (gx - self.x) * step / d
                self.y += (gy - self.y) * step / d
                self.flown += step
            if step >= d:
                self.x, self.y, self.goal = gx, gy, None
        if was_airborne:
            self.energy = max(0.0, self.energy - self.drain * self.params.energy_rate * dt)
            if self.energy <= 0:
                self.stop()         # empty: it drops out of the air
        if not self.airborne and math.dist((self.x, self.y), self.home) <= self.params.pad_radius:
            self.energy = self.params.capacity

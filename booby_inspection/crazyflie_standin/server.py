"""
The stand-in ``crazyflie_server``: Crazyswarm2's per-robot interface over simulated robots.

For tests, demos and users without hardware, like Crazyswarm2's ``none`` backend: for
every robot of the fleet (the first ``uavs`` enabled robots of ``fleet_file``) it serves
``/<cf>/takeoff``, ``/<cf>/land``, ``/<cf>/go_to``, ``/<cf>/notify_setpoints_stop``,
``/<cf>/arm`` and ``/<cf>/emergency`` with the crazyflie_interfaces types, plus
``/all/land`` and ``/all/emergency`` (advertised last: the "server ready" signal), and
publishes ``/<cf>/pose`` (geometry_msgs/PoseStamped, frame ``world``) and
``/<cf>/status`` (crazyflie_interfaces/Status: battery voltage, pm_state, flying bits).
The robots (:mod:`.robot`) fly in real time at a finite speed from their pads (the core's
pads by the mission's depot, :func:`~..nodes.parameters.robot_pads`), drain their
batteries and recharge on landing on their pads.

``faults`` (e.g. ``cf2:drop@8,cf3:freeze@12``) drops a robot (link loss: it stops
reporting and answering) or freezes it (it stops obeying) that many s after its take-off;
``drain`` (e.g. ``cf2:40``) makes a robot's battery empty that many times faster.
``trace_file`` writes every robot's pose and energy at each pose publication (CSV), and
both robots' at a crash, so a test can check what the mission recorded against what the
robots did.

Like Crazyswarm2's server it publishes ``/tf`` world -> ``<cf>`` of every reporting robot
at the pose rate. Robots that touch crash (``crashes``, on by default): two airborne
robots inside each other's ellipsoid (the mission's separation rule, by default
Crazyswarm2's ``check_ellipsoid_collisions``: :mod:`..core.pose_separation`), checked
along each physics step, both fall to the floor and are gone as a dropped robot (no
pose, no status, no service answers); the server logs ``crash: ...`` with both names,
positions and the time, and ``crashes: N`` when it ends.

Needs the crazyflie_interfaces types (``scripts/build_interfaces``, or Crazyswarm2's own).
"""

import time

from geometry_msgs.msg import PoseStamped
from rclpy.node import Node

from .robot import Robot, RobotParams
from ..core import battery as lipo
from ..core.pose_separation import colliding_pairs, mission_rule
from ..nodes.parameters import (declare_fleet, declare_mission_config, declare_params,
                                load_mission_map, node_params, robot_pads)
from ..nodes.runtime import run_node, steady_clock
from ..nodes.tf_frames import tf_available, tf_publisher, transforms

CRASH_PREFIX = 'crash: '        # the log line of a crash (tests and benchmarks count them)

PARAMS = node_params('crazyflie_server')    # core/param_registry.py


def parse_drain(spec, names):
    """Return {robot: factor} of a ``drain`` spec; ValueError if it is invalid."""
    out = {}
    for part in filter(None, (p.strip() for p in spec.split(','))):
        name, _, factor = part.partition(':')
        if name not in names or not factor.replace('.', '', 1).isdigit() or float(factor) <= 0:
            raise ValueError(f'drain: {part!r} needs ROBOT:FACTOR (a positive number) with a '
                             f'robot of {", ".join(names)}')
        out[name] = float(factor)
    return out


def parse_faults(spec, names):
    """Return {robot: (kind, delay s)} of a ``faults`` spec; ValueError if it is invalid."""
    out = {}
    for part in filter(None, (p.strip() for p in spec.split(','))):
        name, _, rest = part.partition(':')
        kind, _, delay = rest.partition('@')
        if name not in names or kind not in ('drop', 'freeze'):
            raise ValueError(f'faults: {part!r} needs ROBOT:drop@S or ROBOT:freeze@S with a '
                             f'robot of {", ".join(names)}')
        out[name] = (kind, float(delay or 0.0))
    return out


class CrazyflieServer(Node):
    """
    The stand-in server; dependencies may be injected (else read from parameters).

    :param config: MissionConfig (default: the node's parameters; gives the depot,
        the battery capacity and energy rate).
    :param pipe_map: PipeMap (default: loaded from ``config.map``).
    :param names: robot names (default: the first ``uavs`` robots of ``fleet_file``).

    """

    def __init__(self, config=None, pipe_map=None, names=None, **kwargs):
        from crazyflie_interfaces.msg import Status
        from crazyflie_interfaces.srv import Arm, GoTo, Land, NotifySetpointsStop, Takeoff
        from std_srvs.srv import Empty
        super().__init__('crazyflie_server', **kwargs)
        self.config = config or declare_mission_config(self)
        self.p = p = declare_params(self, PARAMS)
        pipe_map = pipe_map if pipe_map is not None else load_mission_map(self.config)
        self.names = list(names) if names else declare_fleet(self, int(self.config.uavs))
        home = tuple(float(v) for v in pipe_map.cell_to_xy(*self.config.depot))
        params = RobotParams(max_speed=p.max_speed, climb_speed=self.config.climb_speed,
                             capacity=self.config.battery_capacity,
                             energy_rate=self.config.energy_rate)
        pads = robot_pads(self.config, pipe_map, self.names)    # each robot on its own pad
        self.robots = {name: Robot(name, pads[name], params) for name in self.names}
        self.faults = parse_faults(p.faults, self.names)
        for name, factor in parse_drain(p.drain, self.names).items():
            self.robots[name].drain = factor
        self.took_off = {}          # name -> wall time of its first take-off
        self.Status = Status
        self.robot_services = {name: [] for name in self.names}
        self.pose_pubs, self.status_pubs = {}, {}
        for name in self.names:
            self.pose_pubs[name] = self.create_publisher(PoseStamped, f'/{name}/pose', 10)
            self.status_pubs[name] = self.create_publisher(Status, f'/{name}/status', 10)
            for kind, srv, handler in (
                    ('takeoff', Takeoff, self._takeoff), ('land', Land, self._land),
                    ('go_to', GoTo, self._go_to),
                    ('notify_setpoints_stop', NotifySetpointsStop, self._notify),
                    ('arm', Arm, self._notify), ('emergency', Empty, self._emergency)):
                self.robot_services[name].append(self.create_service(
                    srv, f'/{name}/{kind}', lambda req, res, n=name, h=handler: h(n, req, res)))
        self.tf_pub = tf_publisher(self) if tf_available() else None    # world -> <cf>
        self.crashes = []           # (a, b, wall s) of every crash
        self.radii, self.threshold = mission_rule(self.config)
        self.create_service(Land, '/all/land', self._land_all)
        self.create_service(Empty, '/all/emergency', self._emergency_all)   # last: ready
        self.trace = open(p.trace_file, 'w', encoding='utf-8') if p.trace_file else None
        if self.trace:
            self.trace.write('t,robot,x,y,z,energy\n')
        steady = steady_clock()
        self._t_step = self._t_start = time.monotonic()
        self.create_timer(1.0 / p.physics_rate, self.step, clock=steady)
        self.create_timer(1.0 / p.pose_rate, self.publish_poses, clock=steady)
        self.create_timer(1.0 / p.status_rate, self.publish_status, clock=steady)
        self.get_logger().info(f'crazyflie_server (stand-in): {len(self.names)} robots on their '
                               f'pads by the depot ({home[0]:.2f}, {home[1]:.2f}) m, up to '
                               f'{p.max_speed:g} m/s')

    # -- services --------------------------------------------------------------
    @staticmethod
    def _seconds(duration):
        return duration.sec + duration.nanosec * 1e-9

    def _takeoff(self, name, req, res):
        self.took_off.setdefault(name, time.monotonic())
        self.robots[name].take_off(req.height, self._seconds(req.duration))
        return res

    def _land(self, name, req, res):
        self.robots[name].land(self._seconds(req.duration))
        return res

    def _go_to(self, name, req, res):
        robot = self.robots[name]
        goal = req.goal
        if req.relative:
            goal.x, goal.y, goal.z = goal.x + robot.x, goal.y + robot.y, goal.z + robot.z
        robot.go_to(goal.x, goal.y, goal.z, self._seconds(req.duration))
        return res

    def _notify(self, name, req, res):
        return res

    def _emergency(self, name, req, res):
        self.robots[name].stop()
        return res

    def _land_all(self, req, res):
        for name in self.names:
            if not self.robots[name].dropped:
                self._land(name, req, res)
        return res

    def _emergency_all(self, req, res):
        for name in self.names:
            if not self.robots[name].dropped:
                self.robots[name].stop()
        return res

    # -- the robots ------------------------------------------------------------
    def step(self):
        """Physics timer: advance every robot by the wall time since the last step."""
        now = time.monotonic()
        dt, self._t_step = now - self._t_step, now
        before = ({name: (r.x, r.y, r.z) for name, r in self.robots.items() if not r.dropped}
                  if self.p.crashes else None)      # for the crash check along the step
        for name, robot in self.robots.items():
            fault = self.faults.get(name)
            if fault and name in self.took_off and now - self.took_off[name] >= fault[1]:
                self._inject(name, fault[0])
            robot.step(dt)
        if self.p.crashes:
            after = {name: (self.robots[name].x, self.robots[name].y, self.robots[name].z)
                     for name in before}
            for a, b, scaled in colliding_pairs(before, after, self.radii, self.threshold):
                if not (self.robots[a].dropped or self.robots[b].dropped):
                    self._crash(a, b, scaled, now)

    def _crash(self, a, b, scaled, now):
        """Robots ``a`` and ``b`` touched: log it, both fall and are gone."""
        where = ' and '.join(f'{n} at ({r.x:.3f}, {r.y:.3f}, {r.z:.3f}) m' for n, r in
                             ((n, self.robots[n]) for n in (a, b)))
        self.crashes.append((a, b, time.time()))
        self.get_logger().error(
            f'{CRASH_PREFIX}{where}, {now - self._t_start:.2f} s after the server started '
            f'(wall {time.time():.3f}), scaled distance {scaled:.2f} < {self.threshold:g}: '
            'both fall')
        for name in (a, b):
            self._trace_line(time.time(), name, self.robots[name])   # where they met
            self.robots[name].stop()
            self._drop(name)

    def _drop(self, name):
        self.robots[name].dropped = True
        for srv in self.robot_services[name]:     # it answers nothing any more
            self.destroy_service(srv)
        self.robot_services[name] = []

    def _inject(self, name, kind):
        robot = self.robots[name]
        del self.faults[name]
        if kind == 'freeze':
            robot.frozen = True
        else:
            self._drop(name)
        self.get_logger().warning(f'{name}: {kind} (test fault) at ({robot.x:.2f}, '
                                  f'{robot.y:.2f}, {robot.z:.2f})')

    def publish_poses(self):
        """Pose timer: /<cf>/pose and /tf of every robot that still reports (and the trace)."""
        stamp = self.get_clock().now().to_msg()
        wall = time.time()
        frames = []
        for name, robot in self.robots.items():
            if robot.dropped:
                continue
            frames.append((name, robot.x, robot.y, robot.z))
            msg = PoseStamped()
            msg.header.frame_id = 'world'
            msg.header.stamp = stamp
            msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = \
                robot.x, robot.y, robot.z
            msg.pose.orientation.w = 1.0
            self.pose_pubs[name].publish(msg)
            self._trace_line(wall, name, robot)
        if self.tf_pub is not None and frames:
            self.tf_pub.publish(transforms(stamp, frames))

    def _trace_line(self, wall, name, robot):
        if self.trace:
            self.trace.write(f'{wall:.4f},{name},{robot.x:.4f},{robot.y:.4f},{robot.z:.4f},'
                             f'{robot.energy:.3f}\n')

    def publish_status(self):
        """Status timer: /<cf>/status (battery voltage, pm_state, flying) of every robot."""
        Status = self.Status
        stamp = self.get_clock().now().to_msg()
        for name, robot in self.robots.items():
            if robot.dropped:
                continue
            msg = Status()
            msg.header.stamp = stamp
            msg.header.frame_id = name
            frac = robot.energy / robot.params.capacity
            msg.battery_voltage = lipo.voltage(frac)
            msg.pm_state = Status.PM_STATE_LOW_POWER if msg.battery_voltage < \
                lipo.LOW_POWER_V else Status.PM_STATE_BATTERY
            msg.supervisor_info = Status.SUPERVISOR_INFO_CAN_FLY | (
                Status.SUPERVISOR_INFO_IS_FLYING if robot.airborne else 0)
            self.status_pubs[name].publish(msg)

    def destroy_node(self):
        """Log the crashes, close the trace, then destroy the node."""
        self.get_logger().info(f'crashes: {len(self.crashes)}')
        if self.trace:
            self.trace.close()
            self.trace = None
        return super().destroy_node()


def main(args=None):
    """Run the stand-in server (``ros2 run booby_inspection crazyflie_server``); blocks."""
    return run_node(CrazyflieServer, args, 'crazyflie_server', __doc__, PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())

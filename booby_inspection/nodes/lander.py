"""
Land robots whose uav node is gone: the mission runner's safety net in real time.

A uav node lands its robot on every way out it controls (the end, a failure, Ctrl-C,
an abort). A uav process that crashes or is killed cannot, and Crazyswarm2 does not
land a robot by itself, so the runner starts this for that robot::

    python -m booby_inspection.nodes.lander --ros-args -p robots:=[cf2]

It lands each robot through crazyflie_server (``/<cf>/land``), waits for touchdown,
and sends the emergency stop when landing fails (the same shutdown as the backend's).
"""

import time

import rclpy
from rclpy.signals import SignalHandlerOptions

from .crazyswarm_backend import CrazyswarmBackend, CrazyswarmSettings
from .parameters import declare_params, node_params
from .runtime import make_executor, wants_help

PARAMS = node_params('lander')    # core/param_registry.py


def main(args=None):
    """Land the ``robots`` (blocks until each is down or stopped); exit 0, or 1 if one is not."""
    if wants_help(args, 'lander', __doc__, PARAMS):
        return 0
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('lander')
    try:
        p = declare_params(node, PARAMS)
        settings = CrazyswarmSettings(altitude=p.inspection_altitude,
                                      takeoff_duration=p.takeoff_duration)
        backends = {name: CrazyswarmBackend(node, name, (0.0, 0.0), 1.0, settings,
                                            lambda *a: None, lambda *a: None)
                    for name in p.robots if name}
        executor = make_executor()
        executor.add_node(node)
        end = time.monotonic() + p.link_timeout
        while time.monotonic() < end and not all(       # discovered: services, pose, status
                b.linked() and b.flying is not None for b in backends.values()):
            executor.spin_once(timeout_sec=0.05)
        executor.remove_node(node)
        ok = True
        for name, backend in backends.items():
            backend.took_off = p.inspection_altitude        # it may be flying: bring it down
            backend.ground_z = 0.0               # its first pose here may be in the air
            done = backend.shutdown()
            ok = ok and done in ('landed', 'nothing')
            node.get_logger().warning(f'{name}: {done} (its uav node is gone)')
        return 0 if ok else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    raise SystemExit(main())

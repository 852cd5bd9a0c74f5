"""
The unit tier's guard: no test here imports rclpy, directly or through the package.

The unit tier must pass without the ROS 2 wheels installed. A test module that imports
rclpy when it is collected gets a collection error naming it; a test that imports it
while it runs fails. Both say to move the test to test/ros or test/system. The guard
sees only imports that happen in a process where rclpy was not loaded yet, which is the
case when the tier runs on its own (``scripts/quickstart test unit``, CI).
"""

import sys

import pytest

ROS_MODULES = ('rclpy', 'rosidl_parser', 'rosidl_runtime_py', 'rmw')


def ros_loaded():
    """Return the ROS client modules loaded in this process (names, sorted)."""
    return sorted(name for name in sys.modules if name.split('.')[0] in ROS_MODULES)


def misplaced(what):
    """Return the message for a unit-tier ``what`` (a module or a test) that loaded rclpy."""
    return (f'{what} imports rclpy ({", ".join(ros_loaded()[:3])}): the unit tier runs '
            'without the ROS 2 wheels; move it to test/ros or test/system')


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    """Turn the collection of a unit-tier module that loads rclpy into a collection error."""
    before = bool(ros_loaded())
    outcome = yield
    report = outcome.get_result()
    if isinstance(collector, pytest.Module) and not before and ros_loaded() and report.passed:
        report.outcome = 'failed'
        report.longrepr = misplaced(collector.nodeid)


@pytest.fixture(autouse=True)
def _no_rclpy(request):
    """Fail a unit test that imports rclpy while it runs."""
    before = bool(ros_loaded())
    yield
    if not before and ros_loaded():
        pytest.fail(misplaced(request.node.nodeid), pytrace=False)

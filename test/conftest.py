"""
Shared pytest fixtures: the repository root and a private ROS domain per test.

The suite runs in three tiers (test/unit, test/ros, test/system; README, Development).
Tests import the shared helpers beside this file (bad_inputs, forger, maps_for_tests,
mission_checks) and each other's modules by their bare name (``from test_ros_nodes import
mission``), whichever tier they are in: this folder and every tier folder go on sys.path.
"""

import hashlib
import itertools
import os
from pathlib import Path
import sys

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
TIERS = ('unit', 'ros', 'system')
_HERE = Path(__file__).resolve().parent
for _folder in [_HERE] + [_HERE / tier for tier in TIERS]:
    if str(_folder) not in sys.path:
        sys.path.insert(0, str(_folder))

# ROS_DOMAIN_ID values handed out to tests: 1..101 (0, the default, is left to
# whatever else runs on the machine; above 101 the DDS ports can clash on Linux).
# BOOBY_ROS_DOMAIN_RANGE=FIRST:COUNT narrows it, so that test runs started side by side on
# one host (several checkouts) never share a domain.
_DOMAIN_MIN, _DOMAIN_COUNT = 1, 101
if os.environ.get('BOOBY_ROS_DOMAIN_RANGE'):
    _first, _count = os.environ['BOOBY_ROS_DOMAIN_RANGE'].split(':')
    _DOMAIN_MIN, _DOMAIN_COUNT = int(_first), int(_count)
_counter = itertools.count()


def _run_offset():
    """
    Spread concurrent pytest runs on one host over the domain range.

    The same for every xdist worker of one run (they share PYTEST_XDIST_TESTRUNUID,
    or else have the controller as parent); BOOBY_ROS_DOMAIN_OFFSET overrides it.
    """
    if os.environ.get('BOOBY_ROS_DOMAIN_OFFSET'):
        return int(os.environ['BOOBY_ROS_DOMAIN_OFFSET'])
    run_id = os.environ.get('PYTEST_XDIST_TESTRUNUID')
    if not run_id:
        run_id = str(os.getppid() if os.environ.get('PYTEST_XDIST_WORKER') else os.getpid())
    return int(hashlib.sha256(run_id.encode()).hexdigest(), 16) % _DOMAIN_COUNT


def next_ros_domain_id():
    """
    Return a ROS_DOMAIN_ID in 1..101 that no other test of this run holds right now.

    The range is cut into one block per xdist worker: worker ``gwN`` of ``W`` hands out
    the ids of block N in turn, so parallel workers never share an id (a worker runs one
    test at a time) as long as the range holds at least W ids.
    """
    worker = os.environ.get('PYTEST_XDIST_WORKER', 'gw0')
    index = int(worker[2:]) if worker[2:].isdigit() else 0
    workers = max(1, int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1') or 1))
    block = max(1, _DOMAIN_COUNT // workers)
    slot = (index % workers) * block + next(_counter) % block + _run_offset()
    return _DOMAIN_MIN + slot % _DOMAIN_COUNT


@pytest.fixture(scope='session')
def repo_root():
    """Return the source tree root (the folder holding setup.py), as a Path."""
    return REPO_ROOT


@pytest.fixture
def ros_domain_id(monkeypatch):
    """
    Give the test its own ROS_DOMAIN_ID and keep DDS discovery on this host.

    Sets ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST in os.environ
    (undone after the test), so rclpy contexts created in the test and child
    processes started with the inherited environment use them. Returns the id.
    """
    domain_id = next_ros_domain_id()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain_id))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.delenv('ROS_STATIC_PEERS', raising=False)
    monkeypatch.delenv('ROS_LOCALHOST_ONLY', raising=False)
    return domain_id


@pytest.fixture
def ros_context(ros_domain_id):
    """Give an rclpy context on the test's own domain, shut down afterwards."""
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    context.try_shutdown()


def pytest_addoption(parser):
    """Add ``--serial``: which of the tests marked ``serial`` this run takes."""
    parser.addoption('--serial', choices=('include', 'exclude', 'only'), default='include',
                     help='tests marked serial (timing-sensitive under parallel load): '
                          'include them (default), exclude them (the parallel pass of '
                          'scripts/quickstart test) or run only them (its serial pass)')


def pytest_collection_modifyitems(config, items):
    """Deselect the tests ``--serial`` leaves out."""
    choice = config.getoption('serial')
    if choice == 'include':
        return
    keep, dropped = [], []
    for item in items:
        serial = item.get_closest_marker('serial') is not None
        (keep if serial == (choice == 'only') else dropped).append(item)
    if dropped:
        config.hook.pytest_deselected(items=dropped)
        items[:] = keep

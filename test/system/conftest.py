"""
The system tier: real processes over DDS, each test on a domain of its own.

Its tests run in parallel (scripts/quickstart test): the modules whose tests take longest
(real-time missions, the bad-input corpus, the fault and restart missions) are handed out
first, so that no long test starts last and holds the run up alone.
"""

LONGEST_FIRST = ('test_realtime_mission.py', 'test_bad_inputs.py', 'test_ros_faults.py',
                 'test_ros_restart.py', 'test_ros_mission.py')


def pytest_collection_modifyitems(config, items):
    """Order the tier's tests: LONGEST_FIRST's modules first, the rest as collected."""
    def rank(item):
        name = item.path.name
        return LONGEST_FIRST.index(name) if name in LONGEST_FIRST else len(LONGEST_FIRST)
    items.sort(key=rank)        # stable: each module keeps its own order

"""Packaging for booby_inspection (ament_python)."""

from glob import glob
import os

from setuptools import find_packages, setup

PACKAGE = 'booby_inspection'


def tree(folder):
    """Return data_files entries installing `folder` under share/<pkg>/, keeping sub-folders."""
    entries = {}
    for path in glob(os.path.join(folder, '**', '*'), recursive=True):
        if os.path.isfile(path):
            target = os.path.join('share', PACKAGE, os.path.dirname(path))
            entries.setdefault(target, []).append(path)
    return sorted(entries.items())


# Executables: each is found by `ros2 run booby_inspection <name>` through
# lib/booby_inspection/<name> (see setup.cfg).
CONSOLE_SCRIPTS = [
    'booby-inspection = booby_inspection.cli:main',
    'central_control = booby_inspection.nodes.central_control:main',
    'uav = booby_inspection.nodes.uav:main',
    'world = booby_inspection.nodes.world:main',
    'metrics = booby_inspection.nodes.metrics:main',
    'mission = booby_inspection.commands.mission_cmd:main',
    'crazyflie_server = booby_inspection.crazyflie_standin.server:main',
    'lander = booby_inspection.nodes.lander:main',
    'recorder = booby_inspection.nodes.recorder:main',
]

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ] + tree('config') + tree('maps'),
    install_requires=[
        # ROS 2 (rclpy, message packages) deliberately absent: a ROS install
        # provides them; requirements-ros.txt pins the wheels otherwise.
        'setuptools',
        'numpy>=1.24',
        'scipy>=1.10',
        'numba>=0.59',      # compiled inner loop of the ACO baseline (core/planners/aco_kernel.py)
        'scikit-learn>=1.3',
        'matplotlib>=3.7',
        'PyYAML>=6.0',
        'Pillow>=9.0',
        'tqdm>=4.60',
        'orjson>=3.9',      # optional at run time: the ROS protocol falls back to json
        'elkai>=2.0,<3',    # LKH-3 TSP heuristic for the minmax planner's giant tour
                            # (see core/planners/giant_tour.py for why this solver)
        'rosbags>=0.10',    # pure-Python rosbag2 (MCAP) writer: no rosbag2 in the ROS wheels
        'foxglove-sdk>=0.10',   # the live view: Foxglove WebSocket server (mission --foxglove)
    ],
    extras_require={
        'test': [
            'pytest>=7',
            'pytest-xdist>=3.5',        # the tiers' tests in parallel (scripts/quickstart test)
            'hypothesis>=6.80',
            'flake8>=7',
            'flake8-builtins',
            'flake8-comprehensions',
            'flake8-docstrings',
            'flake8-import-order',
            'flake8-quotes',
            'pydocstyle',
            'colcon-core',
            'colcon-ros',
            'colcon-python-setup-py',
            'dask[distributed]',
            'mcap>=1.1',                # an independent reader of the recorded bags
            'mcap-ros2-support>=0.5',
            'websockets>=12',           # a Foxglove WebSocket client for the live-view test
            'mypy>=1.11,<3',         # the type check of test/unit/test_types.py
            'types-PyYAML>=6.0,<7',     # yaml's types, for that check
        ],
        # `booby-inspection replay --out mission.mp4`: an ffmpeg binary from PyPI.
        'mp4': ['imageio-ffmpeg'],
        # `booby-inspection sweep --scheduler ADDRESS` on a Dask cluster.
        'dask': ['dask[distributed]'],
    },
    zip_safe=True,
    maintainer='booby_inspection developers',
    maintainer_email='dev@booby-inspection.invalid',
    description='Multi-UAV pipe-network inspection with the booby heuristic, on ROS 2 Jazzy.',
    license='Apache-2.0',
    entry_points={'console_scripts': CONSOLE_SCRIPTS},
)

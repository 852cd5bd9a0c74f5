"""booby_inspection.core must import without rclpy: the nodes wrap it, it never needs ROS."""

import json
import os
import subprocess
import sys

# Run in a fresh interpreter: this test process may have imported rclpy already.
PROBE = r"""
import importlib, json, pkgutil, sys, traceback
import booby_inspection.core as core
imported, failed = [core.__name__], {}
def onerror(name):
    failed[name] = traceback.format_exc()
for info in pkgutil.walk_packages(core.__path__, core.__name__ + '.', onerror=onerror):
    try:
        importlib.import_module(info.name)
        imported.append(info.name)
    except Exception:
        failed[info.name] = traceback.format_exc()
print(json.dumps({'imported': imported, 'failed': failed, 'modules': sorted(sys.modules)}))
"""

# Top-level modules that mean "this pulled in ROS".
ROS_MODULES = ('rclpy', 'rcl_interfaces', 'rosidl_runtime_py', 'rosidl_parser', 'rmw')


def _is_ros(name):
    top = name.split('.')[0]
    return top in ROS_MODULES or top.endswith('_msgs') or top.endswith('_srvs')


def test_core_modules_import_without_rclpy(repo_root):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(repo_root)] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))
    proc = subprocess.run([sys.executable, '-c', PROBE], cwd=repo_root, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    assert not report['failed'], 'core modules failed to import:\n' + '\n'.join(
        f'--- {name}\n{tb}' for name, tb in report['failed'].items())
    assert 'rclpy' not in report['modules']
    ros = sorted(m for m in report['modules'] if _is_ros(m))
    assert not ros, f'importing booby_inspection.core pulled in ROS modules: {ros}'
    # Every .py file of core/ was reached (a sub-package without __init__.py is not).
    core_dir = repo_root / 'booby_inspection' / 'core'
    expected = set()
    for path in core_dir.rglob('*.py'):
        parts = path.relative_to(repo_root).with_suffix('').parts
        if '__pycache__' in parts:
            continue
        expected.add('.'.join(parts[:-1] if parts[-1] == '__init__' else parts))
    missed = sorted(expected - set(report['imported']))
    assert not missed, f'modules not reachable as packages (missing __init__.py?): {missed}'

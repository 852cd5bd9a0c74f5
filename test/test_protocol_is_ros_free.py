"""booby_inspection.protocol (the topic table, the checks) must import without any ROS module."""

import json
import os
import subprocess
import sys

from test_core_is_ros_free import _is_ros

PROBE = r"""
import json, sys
import booby_inspection.protocol.checks, booby_inspection.protocol.topics
print(json.dumps(sorted(sys.modules)))
"""


def test_protocol_modules_import_without_ros(repo_root):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(repo_root)] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))
    proc = subprocess.run([sys.executable, '-c', PROBE], cwd=repo_root, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    modules = json.loads(proc.stdout.strip().splitlines()[-1])
    ros = sorted(m for m in modules if _is_ros(m) or m.split('.')[0] == 'booby_interfaces')
    assert not ros, f'importing booby_inspection.protocol pulled in ROS modules: {ros}'

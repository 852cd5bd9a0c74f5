"""booby_inspection.protocol (the topic table, the checks) must import without any ROS module."""

import json
import subprocess
import sys

from test_core_is_ros_free import _is_ros

PROBE = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
import booby_inspection.protocol.checks, booby_inspection.protocol.topics
print(json.dumps(sorted(sys.modules)))
"""


def test_protocol_modules_import_without_ros(repo_root):
    out = subprocess.check_output([sys.executable, '-c', PROBE, str(repo_root)],
                                  cwd=repo_root, text=True, timeout=120)
    modules = json.loads(out.strip().splitlines()[-1])
    ros = sorted(m for m in modules if _is_ros(m) or m.split('.')[0] == 'booby_interfaces')
    assert not ros, f'importing booby_inspection.protocol pulled in ROS modules: {ros}'

"""
Test-only: the ``mission`` runner with faulty children (``python test/fault_mission.py ...``).

``--fault CHILD:NAME:=VALUE`` (repeatable) starts that child from ``fault_nodes.py`` (the
production node with the test parameters) with the parameter set; CHILD is ``world``,
``central_control`` or ``uav_<name>`` (a UAV hosted with others: their process, with the
parameter in the node-name form ``uav_<name>:NAME:=VALUE``). ``--stubborn CHILD`` starts,
instead of CHILD, a process that ignores SIGINT and SIGTERM (the runner's stop must still
end it). Every other argument is ``mission``'s. The runner builds its spec as always
(``commands/mission_spec.py``); only these children's command lines change.
"""

import argparse
import os
import sys

from booby_inspection.commands import mission_cmd

FAULT_NODES = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'fault_nodes.py')
STUBBORN = ('import signal, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); '
            'signal.signal(signal.SIGINT, signal.SIG_IGN); print("stubborn", flush=True); '
            'time.sleep(600)')


def _faulty(argv, role, params):
    """Return ``argv`` (``python -m booby_inspection.nodes.X --ros-args ...``) from fault_nodes."""
    if not argv:
        return argv
    rest = list(argv[3:])
    return (argv[0], FAULT_NODES, role, *rest, *[x for p in params for x in ('-p', p)])


def adjust(faults, stubborn):
    """Return the spec change for ``faults`` ([(child, NAME:=VALUE)]) and ``stubborn`` children."""
    def change(spec):
        params = {}
        for child, param in faults:
            if child.startswith('uav_'):
                host = next(p for p in spec.processes if child[4:] in p.members)
                param = f'{child}:{param}' if len(host.members) > 1 else param
                child = host.name
            params.setdefault(child, []).append(param)
        for child, values in params.items():
            proc = spec.process(child)
            spec = spec.replace_process(child, argv=_faulty(proc.argv, proc.role, values),
                                        restart_argv=_faulty(proc.restart_argv, proc.role,
                                                             values))
        for child in stubborn:
            spec = spec.replace_process(child, argv=(spec.python, '-c', STUBBORN))
        return spec
    return change


def main(argv=None):
    """Run the mission with the faults of ``argv``; returns the runner's exit status (blocks)."""
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument('--fault', action='append', default=[])
    parser.add_argument('--stubborn', action='append', default=[])
    ours, rest = parser.parse_known_args(argv)
    faults = [tuple(f.split(':', 1)) for f in ours.fault]
    return mission_cmd.main(rest, adjust=adjust(faults, ours.stubborn))


if __name__ == '__main__':
    sys.exit(main())

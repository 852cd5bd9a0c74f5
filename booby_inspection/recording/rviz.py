"""
The RViz2 view of a mission (``config/booby.rviz``), written from the mission's topic list.

Fixed frame ``world`` (docs/crazyswarm.md "tf frames"); displays: a ground grid, the tf
frames (``world``, ``map``, one per robot), the zone map and the coverage grid (Map), the
detection markers (MarkerArray), and each UAV's path (Path) and pose (Pose), in the
colours of the Foxglove layout. Each display subscribes with the QoS of its topic's
publishers (:mod:`.topics`: latched topics transient local, telemetry best effort).
``python -m booby_inspection.recording.rviz [U] [OUT]`` writes it for a fleet of U
(default 8); ``rviz2 -d config/booby.rviz`` opens it. No ROS import.
"""

import sys
from typing import Dict, List, Sequence

import yaml

from . import topics as mt
from .layout import COLOURS, write_for_fleet
from .. import ros_protocol as rp

# RViz2 display class -> the message type it shows
DISPLAY_TYPES = {
    'rviz_default_plugins/Map': mt.GRID,
    'rviz_default_plugins/MarkerArray': mt.MARKERS,
    'rviz_default_plugins/Path': mt.PATH,
    'rviz_default_plugins/Pose': mt.POSE,
}
_DISPLAY_CLASS = {t: c for c, t in DISPLAY_TYPES.items()}


def topic_qos(kind: str) -> Dict[str, object]:
    """Return RViz2's topic QoS settings for a topic whose publishers use class ``kind``."""
    return {
        'Depth': 1 if kind == 'latched' else 10,
        'Durability Policy': 'Transient Local' if kind == 'latched' else 'Volatile',
        'History Policy': 'Keep Last',
        'Reliability Policy': 'Best Effort' if kind == 'telemetry' else 'Reliable',
    }


def _rgb(colour: str) -> str:
    return '; '.join(str(int(colour[i:i + 2], 16)) for i in (1, 3, 5))


def _display(name: str, topic: str, known, **settings) -> dict:
    msgtype, kind = known[topic]
    return {'Class': _DISPLAY_CLASS[msgtype], 'Enabled': True, 'Name': name,
            'Topic': dict(topic_qos(kind), Value=topic), 'Value': True, **settings}


def displays(names: Sequence[str]) -> List[dict]:
    """Return the RViz2 display list for UAVs ``names``."""
    known = mt.mission_topics(names)
    out = [
        {'Class': 'rviz_default_plugins/Grid', 'Enabled': True, 'Name': 'Grid',
         'Cell Size': 1, 'Plane Cell Count': 40, 'Reference Frame': '<Fixed Frame>',
         'Value': True},
        {'Class': 'rviz_default_plugins/TF', 'Enabled': True, 'Name': 'TF',
         'Marker Scale': 0.5, 'Show Arrows': False, 'Show Axes': True, 'Show Names': True,
         'Value': True},
        _display('zones', rp.TOPIC_ZONE_MAP, known, Alpha=0.45, **{'Color Scheme': 'map'}),
        _display('coverage', rp.TOPIC_COVERAGE, known, Alpha=0.6,
                 **{'Color Scheme': 'costmap'}),
        _display('detections', rp.TOPIC_MARKERS, known),
    ]
    for i, name in enumerate(names):
        colour = _rgb(COLOURS[i % len(COLOURS)])
        out.append(_display(f'{name} path', f'/{name}/path', known, Color=colour,
                            **{'Line Style': 'Lines', 'Line Width': 0.08}))
        out.append(_display(f'{name} pose', f'/{name}/pose', known, Color=colour, Shape='Axes',
                            **{'Axes Length': 0.5, 'Axes Radius': 0.05}))
    return out


def rviz_config(names: Sequence[str]) -> dict:
    """Return the whole RViz2 config (a dict, as the ``.rviz`` YAML holds it)."""
    return {
        'Panels': [{'Class': 'rviz_common/Displays', 'Name': 'Displays'},
                   {'Class': 'rviz_common/Views', 'Name': 'Views'}],
        'Visualization Manager': {
            'Class': '',
            'Displays': displays(names),
            'Enabled': True,
            'Global Options': {'Background Color': '48; 48; 48', 'Fixed Frame': rp.FRAME,
                               'Frame Rate': 30},
            'Name': 'root',
            'Tools': [{'Class': 'rviz_default_plugins/MoveCamera'},
                      {'Class': 'rviz_default_plugins/Select'},
                      {'Class': 'rviz_default_plugins/Measure'}],
            'Value': True,
            'Views': {'Current': {'Class': 'rviz_default_plugins/TopDownOrtho',
                                  'Name': 'Current View', 'Scale': 20, 'X': 15, 'Y': 15,
                                  'Target Frame': '<Fixed Frame>', 'Value': 'TopDownOrtho'},
                      'Saved': None},
        },
        'Window Geometry': {'Height': 900, 'Width': 1400},
    }


def rviz_text(names: Sequence[str]) -> str:
    """Return the ``.rviz`` file text for UAVs ``names``."""
    return ('# RViz2 view of a booby mission: rviz2 -d config/booby.rviz\n'
            '# written by python -m booby_inspection.recording.rviz; edit that, not this\n'
            + yaml.safe_dump(rviz_config(names), sort_keys=False, default_flow_style=False))


def main(argv=None):
    """Write the config for ``U`` UAVs (``cf1..cfU``) to ``OUT`` (default: stdout)."""
    return write_for_fleet(rviz_text, argv)


if __name__ == '__main__':
    sys.exit(main())

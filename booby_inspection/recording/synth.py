"""
The bag of an in-process mission: the ROS mission's topics rebuilt from a MissionResult.

``run --record DIR`` flies no ROS nodes, so this synthesises what they would have
published, stamped with the mission's sim time (ns): ``/clock``, ``/<uav>/pose`` and its
``/tf`` at every arrival (``/tf_static`` world -> map at 0, when the tf2_msgs types are
installed), ``/<uav>/path`` (every 60 sim s when it grew, and at the end),
``/booby/<uav>/status`` at each role change, ``/booby/detections`` at each defect found,
``/booby/coverage`` with ``/booby/detection_markers`` every ~2 % of the cells and at
the end, ``/booby/zone_map`` (when the planner zones the map), and the final
``/booby/metrics`` and ``/booby/world_summary``. The messages are built with the nodes'
own conversions (``nodes/conversions.py``) and serialized by rclpy, so this needs the
ROS message packages (not the core). ``/<uav>/battery`` is not synthesised: a result
keeps each tour's energy, not its charge over time.
"""

from typing import Dict, List, Tuple

import numpy as np

from . import topics as mt
from .bag import BagWriter
from .. import ros_protocol as rp

PATH_PERIOD = 60.0      # sim s between /<uav>/path messages (each has every pose so far)
ALTITUDE = 1.0          # m, the z of the poses (the uav node's default altitude)


def mission_events(pipe_map, result, zoning=None) -> List[Tuple[float, str, object]]:
    """
    Return the synthesised messages of ``result``: ``(t s, topic, rclpy message)``, by time.

    :param pipe_map: the mission's PipeMap.
    :param zoning: the planner's Zoning, for ``/booby/zone_map`` (None: not published).
    """
    from nav_msgs.msg import Path
    from ..nodes.codec import message
    from ..nodes.conversions import (clock_message, detection_message, grid_message,
                                     markers_message, metrics_message, pose_message, stamp,
                                     summary_message)
    from ..nodes.tf_frames import tf_available, transforms
    names = [tour.name for tour in result.tours]
    events = []
    tf = tf_available()
    if tf:
        events.append((0.0, rp.TOPIC_TF_STATIC, transforms(stamp(0.0),
                                                           [(rp.FRAME_MAP, 0.0, 0.0, 0.0)])))
    if zoning is not None:
        events.append((0.0, rp.TOPIC_ZONE_MAP, grid_message(pipe_map, zoning.labels)))
    arrivals = sorted((t, u, c) for u, tour in enumerate(result.tours)
                      for c, t in zip(tour.cells, tour.times))
    inspected = np.zeros(pipe_map.n_cells, dtype=np.int8)
    found = []
    defects = sorted((d['time'], d['cell'], d['uav']) for d in result.defects)
    every = max(1, pipe_map.n_cells // 50)
    paths = {name: Path() for name in names}
    path_due = dict.fromkeys(names, 0.0)
    k = 0
    for i, (t, u, cell) in enumerate(arrivals):
        name = names[u]
        events.append((t, rp.TOPIC_CLOCK, clock_message(t)))
        x, y = pipe_map.xy[cell]
        pose = pose_message(x, y, ALTITUDE, t, rp.FRAME)
        events.append((t, f'/{name}/pose', pose))
        if tf:
            events.append((t, rp.TOPIC_TF, transforms(pose.header.stamp,
                                                      [(name, x, y, ALTITUDE)])))
        paths[name].poses.append(pose)
        if t >= path_due[name]:
            path_due[name] = t + PATH_PERIOD
            events.append((t, f'/{name}/path', _path_copy(paths[name], pose)))
        inspected[cell] = 100
        while k < len(defects) and defects[k][0] <= t:
            td, dcell, duav = defects[k]
            k += 1
            found.append(dcell)
            events.append((td, rp.TOPIC_DETECTIONS, detection_message(
                pipe_map, names[duav], duav, dcell, td, len(found), len(defects))))
        if (i + 1) % every == 0 or i == len(arrivals) - 1:
            events.append((t, rp.TOPIC_COVERAGE, grid_message(pipe_map, inspected)))
            events.append((t, rp.TOPIC_MARKERS, markers_message(pipe_map, found)))
    end = float(result.makespan)
    for name in names:
        if paths[name].poses:
            events.append((end, f'/{name}/path', _path_copy(paths[name], paths[name].poses[-1])))
    for tour in result.tours:
        for t, role, zone in tour.roles:
            events.append((float(t), f'{rp.NS}/{tour.name}/status', message(
                'uav_status', uav=tour.name, role=role, zone=int(zone), mode='default')))
    events.append((end, rp.TOPIC_METRICS, metrics_message(result, final=True)))
    events.append((end, rp.TOPIC_SUMMARY, summary_message(result)))
    order = sorted(range(len(events)), key=lambda j: (events[j][0], j))
    return [events[j] for j in order]


def _path_copy(path, last):
    from nav_msgs.msg import Path
    msg = Path(poses=list(path.poses))
    msg.header.frame_id = rp.FRAME
    msg.header.stamp = last.header.stamp
    return msg


def write_result_bag(path: str, pipe_map, result, zoning=None) -> Dict[str, int]:
    """
    Write the bag of an in-process mission to folder ``path`` (blocks on file I/O).

    :returns: topic -> messages written.
    """
    from rclpy.serialization import serialize_message
    names = [tour.name for tour in result.tours]
    known = mt.mission_topics(names)
    writer = BagWriter(path)
    try:
        for t, topic, msg in mission_events(pipe_map, result, zoning):
            msgtype, kind = known[topic]
            writer.add_topic(topic, msgtype, kind)
            writer.write(topic, serialize_message(msg), int(round(t * 1e9)))
    finally:
        writer.close()
    return {t: n for t, n in writer.counts.items() if n}

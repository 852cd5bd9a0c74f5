"""
The Foxglove layout of a mission (``config/foxglove_layout.json``), built with foxglove-sdk.

A 3D panel (frame ``world``: the zone map and the coverage grid as maps, each UAV's
path and pose, the detection markers; it follows tf, ``/tf`` and ``/tf_static``,
showing the ``map`` frame and each robot's frame with its name), a plot of each UAV's
battery fraction, a plot of the defects found over time (the ``found`` and ``total``
fields of the typed ``/booby/detections``), the detections and final metrics as raw
messages, and the diagnostics. ``python -m booby_inspection.recording.layout [U] [OUT]``
writes it for a fleet of U (default 8). No ROS import.
"""

import sys
from typing import Sequence

from .. import ros_protocol as rp

COLOURS = ('#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2',
           '#17becf', '#bcbd22', '#7f7f7f')


def make_layout(names: Sequence[str]):
    """Return the ``foxglove.layouts.Layout`` for UAVs ``names``."""
    import foxglove.layouts as fl
    topics = {
        rp.TOPIC_ZONE_MAP: fl.BaseRendererRosOccupancyGridTopicSettings(
            visible=True, color_mode='map', alpha=0.45, frame_locked=True),
        rp.TOPIC_COVERAGE: fl.BaseRendererRosOccupancyGridTopicSettings(
            visible=True, color_mode='map', alpha=0.6, frame_locked=True),
        rp.TOPIC_MARKERS: fl.BaseRendererRosMarkerTopicSettings(visible=True),
    }
    battery = []
    for i, name in enumerate(names):
        colour = COLOURS[i % len(COLOURS)]
        topics[f'/{name}/path'] = fl.BaseRendererPosesTopicSettings(
            visible=True, type='line', line_width=0.08, gradient=(colour, colour))
        topics[f'/{name}/pose'] = fl.BaseRendererPoseTopicSettings(
            visible=True, type='arrow', color=colour, arrow_scale=(0.8, 0.3, 0.3))
        battery.append(fl.PlotSeries(value=f'/{name}/battery.percentage', label=name,
                                     color=colour, enabled=True,
                                     timestamp_method='receiveTime'))
    frames = {f'frame:{frame}': fl.BaseRendererLayerSettingsTransform(visible=True)
              for frame in (rp.FRAME, rp.FRAME_MAP, *names)}
    scene = fl.ThreeDeePanel(title='mission', config=fl.ThreeDeeConfig(
        follow_tf=rp.FRAME, fixed_frame=rp.FRAME, follow_mode='follow-none', topics=topics,
        transforms=frames, scene=fl.BaseRendererSceneSettings(
            transforms=fl.BaseRendererTransforms(visible=True, show_label=True,
                                                 label_size=0.4, axis_size=0.4)),
        camera_state=fl.ThreeDeeCameraState(perspective=False, distance=70.0, phi=0.0,
                                            theta_offset=0.0)))
    plots = [
        fl.PlotPanel(title='battery (fraction left)', config=fl.PlotConfig(
            paths=battery, show_legend=True, legend_display='floating', min_y_value=0.0,
            max_y_value=1.0, is_synced=True)),
        fl.PlotPanel(title='defects found', config=fl.PlotConfig(
            paths=[fl.PlotSeries(value=f'{rp.TOPIC_DETECTIONS}.found', label='found',
                                 enabled=True, timestamp_method='receiveTime'),
                   fl.PlotSeries(value=f'{rp.TOPIC_DETECTIONS}.total', label='hidden',
                                 enabled=True, timestamp_method='receiveTime',
                                 line_style='dashed')],
            show_legend=True, legend_display='floating', is_synced=True)),
    ]
    text = fl.SplitContainer(direction='row', items=[
        fl.SplitItem(content=fl.RawMessagesPanel(title='detections', config=fl.RawMessagesConfig(
            topic_path=rp.TOPIC_DETECTIONS))),
        fl.SplitItem(content=fl.RawMessagesPanel(title='metrics', config=fl.RawMessagesConfig(
            topic_path=rp.TOPIC_METRICS))),
        fl.SplitItem(content=fl.DiagnosticsSummaryPanel(config=fl.DiagnosticsSummaryConfig(
            topic_to_render=rp.TOPIC_DIAGNOSTICS, sort_by_level=True))),
    ])
    side = fl.SplitContainer(direction='column', items=[
        fl.SplitItem(content=plots[0]), fl.SplitItem(content=plots[1]),
        fl.SplitItem(content=text)])
    return fl.Layout(
        content=fl.SplitContainer(direction='row', items=[
            fl.SplitItem(proportion=1.6, content=scene), fl.SplitItem(content=side)]))


def layout_json(names: Sequence[str]) -> str:
    """Return the layout of UAVs ``names`` as the JSON text Foxglove imports."""
    return make_layout(names).to_json() + '\n'


def write_for_fleet(text_for, argv=None):
    """
    Write ``text_for(names)`` for ``[U] [OUT]`` of ``argv``: UAVs ``cf1..cfU`` (8), to OUT.

    Without OUT it goes to stdout; blocks on file I/O. Returns 0 (an exit status).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    uavs = int(argv[0]) if argv else 8
    text = text_for([f'cf{i + 1}' for i in range(uavs)])
    if len(argv) > 1:
        with open(argv[1], 'w', encoding='utf-8') as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


def main(argv=None):
    """Write the layout for ``U`` UAVs (``cf1..cfU``) to ``OUT`` (default: stdout)."""
    return write_for_fleet(layout_json, argv)


if __name__ == '__main__':
    sys.exit(main())

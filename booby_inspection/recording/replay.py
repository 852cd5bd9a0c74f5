"""
The replay animation of a mission: UAVs moving, coverage growing, defects appearing, a clock.

Reads a MissionResult from its JSON file or from a recorded bag (its
``/booby/world_summary`` carries the world's result), and draws ``frames`` frames over
the mission's sim time with matplotlib: GIF through Pillow (always), MP4 through ffmpeg
(on the PATH, or the binary of the ``imageio-ffmpeg`` package: ``pip install
booby_inspection[mp4]``). A UAV moves in a straight line between two arrivals (the
flown leg follows the pipes; the animation does not). No ROS import.
"""

import os
from typing import Optional

import numpy as np

from ..core.errors import ConfigError


def load_result(path: str):
    """Return the MissionResult of a result JSON file or of a bag folder (blocks on I/O)."""
    from ..core.result import MissionResult
    if os.path.isdir(path):
        from .bag import read_messages
        from .. import ros_protocol as rp
        summary = None
        for _, _, msg in read_messages(path, {rp.TOPIC_SUMMARY}):
            summary = msg
        if summary is None:
            raise ConfigError(f'{path}: the bag has no {rp.TOPIC_SUMMARY} message (the '
                              "mission's result); was it recorded to the end?")
        return MissionResult.from_dict(rp.loads(summary.result_json))
    if not os.path.isfile(path):
        raise ConfigError(f'{path}: no such result file or bag folder')
    return MissionResult.from_json(path)


def positions(pipe_map, result, t: float) -> np.ndarray:
    """Return the UAVs' positions, (U, 2) m, at sim time ``t`` s (the depot before the start)."""
    depot = np.asarray(pipe_map.cell_to_xy(*result.depot), dtype=float)
    out = np.tile(depot, (len(result.tours), 1))
    for u, tour in enumerate(result.tours):
        times = np.asarray(tour.times, dtype=float)
        if not times.size:
            continue
        xy = pipe_map.xy[np.asarray(tour.cells)]
        i = int(np.searchsorted(times, t, side='right'))
        if i == 0:          # flying to the first cell since t = 0
            w = min(1.0, t / times[0]) if times[0] > 0 else 1.0
            out[u] = depot + w * (xy[0] - depot)
        elif i >= times.size:
            out[u] = xy[-1]
        else:
            span = times[i] - times[i - 1]
            w = (t - times[i - 1]) / span if span > 0 else 1.0
            out[u] = xy[i - 1] + w * (xy[i] - xy[i - 1])
    return out


class ReplayFigure:
    """One figure of the replay, redrawn for any sim time by :meth:`draw` (non-blocking)."""

    def __init__(self, pipe_map, result, dpi=100):
        from ..plotting import _pyplot, draw_depot, draw_network
        self.map, self.result = pipe_map, result
        plt = _pyplot()
        self.fig, self.ax = plt.subplots(figsize=(8, 6), dpi=dpi)
        draw_network(self.ax, pipe_map)
        draw_depot(self.ax, pipe_map, tuple(result.depot))
        self.cell_time = np.full(pipe_map.n_cells, np.inf)
        for tour in result.tours:
            for cell, t in zip(tour.cells, tour.times):
                self.cell_time[cell] = min(self.cell_time[cell], t)
        self.defects = np.array([(d['cell'], d['time']) for d in result.defects]).reshape(-1, 2)
        self.covered = self.ax.scatter([], [], s=10, c='#2a9d8f', linewidths=0, zorder=3)
        self.found = self.ax.scatter([], [], s=40, c='#c51b8a', marker='X', linewidths=0.3,
                                     edgecolors='black', zorder=5)
        colours = plt.get_cmap('tab20')
        n = len(result.tours)
        self.uavs = self.ax.scatter(np.zeros(n), np.zeros(n), s=60, zorder=6,
                                    c=[colours(u % 20) for u in range(n)], edgecolors='black')
        self.labels = [self.ax.text(0, 0, tour.name, fontsize=7, zorder=7)
                       for tour in result.tours]
        self.clock = self.ax.set_title('mission\nt', fontsize=10)
        self.fig.tight_layout()

    def draw(self, t: float) -> list:
        """Show the mission at sim time ``t`` s."""
        seen = self.cell_time <= t
        self.covered.set_offsets(self.map.xy[seen] if seen.any() else np.empty((0, 2)))
        hit = self.defects[self.defects[:, 1] <= t, 0].astype(int) if len(self.defects) \
            else np.empty(0, dtype=int)
        self.found.set_offsets(self.map.xy[hit] if hit.size else np.empty((0, 2)))
        xy = positions(self.map, self.result, t)
        self.uavs.set_offsets(xy)
        for label, (x, y) in zip(self.labels, xy):
            label.set_position((x + 0.3, y + 0.3))
        r = self.result
        self.clock.set_text(f'{r.planner}, {r.map_name}, U = {r.n_uavs}\nt = {t:6.0f} s   '
                            f'{int(seen.sum())}/{self.map.n_cells} cells   '
                            f'{hit.size}/{len(self.defects)} defects')
        return [self.covered, self.found, self.uavs, self.clock, *self.labels]

    def close(self):
        """Release the figure."""
        from ..plotting import _pyplot
        _pyplot().close(self.fig)


def ffmpeg_path() -> Optional[str]:
    """Return an ffmpeg binary (PATH, else imageio-ffmpeg's), or None."""
    import shutil
    found = shutil.which('ffmpeg')
    if found:
        return found
    try:
        import imageio_ffmpeg
        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        return None


def write_animation(out: str, pipe_map, result, frames: int = 120, fps: int = 12,
                    dpi: int = 100, still: Optional[str] = None) -> str:
    """
    Write the replay of ``result`` to ``out`` (.gif or .mp4; blocks, seconds per 100 frames).

    :param still: also write the frame at 60 % of the makespan to this PNG (or None).
    :raises ConfigError: an unknown extension, or .mp4 without ffmpeg.
    """
    from matplotlib import animation
    ext = os.path.splitext(out)[1].lower()
    if ext == '.gif':
        writer = animation.PillowWriter(fps=fps)
    elif ext == '.mp4':
        ffmpeg = ffmpeg_path()
        if ffmpeg is None:
            raise ConfigError(f'--out {out}: MP4 needs ffmpeg, on the PATH or from the '
                              'imageio-ffmpeg package (pip install "booby_inspection[mp4]" '
                              'or pip install imageio-ffmpeg); a .gif needs neither')
        import matplotlib
        matplotlib.rcParams['animation.ffmpeg_path'] = ffmpeg
        writer = animation.FFMpegWriter(fps=fps)
    else:
        raise ConfigError(f'--out {out}: write a .gif or an .mp4')
    figure = ReplayFigure(pipe_map, result, dpi=dpi)
    end = max(float(result.makespan), 1e-9)
    times = np.linspace(0.0, end, max(2, int(frames)))
    try:
        if still:
            figure.draw(0.6 * end)
            figure.fig.savefig(still, dpi=dpi)
        anim = animation.FuncAnimation(figure.fig, figure.draw, frames=times, blit=False)
        anim.save(out, writer=writer, dpi=dpi)
    finally:
        figure.close()
    return out

"""The picture of a mission: zones, each UAV's path, defects coloured by detection time."""

import numpy as np

from .plotting import _pyplot, draw_depot, draw_network


def render_mission_png(path, pipe_map, result, scenario=None, zoning=None, dpi=140):
    """
    Write a two-panel PNG of ``result`` to ``path`` (blocks on file I/O).

    Left: zones (if ``zoning``), the UAVs' flown paths (battery-swap trips dashed
    through the depot). Right: defects coloured by detection time (s) over the
    network, hotspot circles when ``scenario`` is given.
    """
    plt = _pyplot()
    fig, (ax_paths, ax_det) = plt.subplots(1, 2, figsize=(15, 7.5))
    depot = tuple(result.depot)
    depot_xy = pipe_map.cell_to_xy(*depot)

    draw_network(ax_paths, pipe_map)
    if zoning is not None:
        cmap = plt.get_cmap('tab10' if zoning.k <= 10 else 'tab20')
        xy = pipe_map.xy
        ax_paths.scatter(xy[:, 0], xy[:, 1], s=3, c=zoning.labels % cmap.N, cmap=cmap,
                         vmin=0, vmax=cmap.N - 1, alpha=0.55, linewidths=0, zorder=2)
    colours = plt.get_cmap('tab20')
    for u, tour in enumerate(result.tours):
        pts = [depot_xy]
        for cell in tour.waypoints:
            pts.append(depot_xy if cell < 0 else pipe_map.xy[cell])
        pts = np.array(pts)
        ax_paths.plot(pts[:, 0], pts[:, 1], linewidth=0.6, color=colours(u % 20), alpha=0.9,
                      zorder=3, label=tour.name if len(result.tours) <= 16 else None)
    draw_depot(ax_paths, pipe_map, depot)
    ax_paths.set_title(f'{result.planner}: {len(result.tours)} UAV paths'
                       + (f' over {zoning.k} zones' if zoning is not None else ''))
    ax_paths.legend(loc='upper right', fontsize=6, ncol=2, framealpha=0.8)

    draw_network(ax_det, pipe_map)
    if scenario is not None:
        from .plotting import draw_defects
        draw_defects(ax_det, pipe_map, scenario)
    cells = np.array([d['cell'] for d in result.defects], dtype=np.int64)
    times = np.array([d['time'] for d in result.defects], dtype=float)
    if cells.size:
        sc = ax_det.scatter(pipe_map.xy[cells, 0], pipe_map.xy[cells, 1], c=times, s=18,
                            cmap='viridis', edgecolors='black', linewidths=0.3, zorder=6)
        fig.colorbar(sc, ax=ax_det, shrink=0.8, label='detection time (s)')
    draw_depot(ax_det, pipe_map, depot)
    m = result.metrics()
    ax_det.set_title(f'{m["defects_found"]}/{m["defects_total"]} defects, mean detection '
                     f'{m["mean_detection_time"]:.0f} s, makespan {m["makespan"]:.0f} s')
    fig.suptitle(f'{result.map_name}: U = {result.n_uavs}, {result.severity}, '
                 f'seed {result.seed}; total {m["total_distance"]:.0f} m, '
                 f'max tour {m["max_tour_length"]:.0f} m')
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path

"""
Pictures of maps, depots and defect scenarios (matplotlib, Agg backend, imported lazily).

Each ``draw_*`` function draws on a given matplotlib Axes in metric map coordinates (m),
so other plots (zones, tours, coverage) can build on the same picture.
"""

import numpy as np

PAPER = '#f6f3ea'      # background: drawing paper
PIPE = '#1c2b4a'       # pipes: dark navy ink
DEPOT = '#d62728'
HOTSPOT = '#e6550d'
DEFECT = '#c51b8a'


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def map_extent(pipe_map):
    """(left, right, bottom, top) of the grid in metres."""
    height, width = pipe_map.shape
    x0, y0 = pipe_map.origin[0], pipe_map.origin[1]
    return (x0, x0 + width * pipe_map.resolution, y0, y0 + height * pipe_map.resolution)


def draw_network(ax, pipe_map, crop=True, margin_m=5.0):
    """
    Draw the pipe cells dark on a light background; axes in m, equal aspect.

    :param ax: matplotlib Axes.
    :param pipe_map: the PipeMap.
    :param crop: limit the view to the network's bounding box plus ``margin_m`` (m).
    :param margin_m: margin around the network when cropping (m).

    """
    from matplotlib.colors import ListedColormap
    ax.imshow(pipe_map.occupied.astype(np.uint8), cmap=ListedColormap([PAPER, PIPE]),
              vmin=0, vmax=1, extent=map_extent(pipe_map), origin='upper',
              interpolation='nearest')
    ax.set_facecolor(PAPER)
    ax.set_aspect('equal')
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    if crop:
        r0, c0, r1, c1 = pipe_map.bounding_box()
        (x0, y1), (x1, y0) = pipe_map.cell_to_xy([r0, r1], [c0, c1])
        half = pipe_map.resolution / 2 + margin_m
        left, right, bottom, top = map_extent(pipe_map)
        ax.set_xlim(max(left, x0 - half), min(right, x1 + half))
        ax.set_ylim(max(bottom, y0 - half), min(top, y1 + half))


def draw_depot(ax, pipe_map, depot):
    """Mark the depot grid cell ``(row, col)`` with a labelled star."""
    x, y = pipe_map.cell_to_xy(depot[0], depot[1])
    ax.plot([x], [y], marker='*', markersize=16, color=DEPOT, markeredgecolor='white',
            linestyle='none', zorder=5, label=f'depot ({depot[0]}, {depot[1]})')


def draw_defects(ax, pipe_map, scenario):
    """Draw each hotspot as a circle of its radius (m) and each defect as a marker."""
    from matplotlib.patches import Circle
    radius_m = scenario.radius_cells * pipe_map.resolution
    for k, cell in enumerate(scenario.hotspots):
        x, y = pipe_map.xy[cell]
        ax.add_patch(Circle((x, y), radius_m, fill=False, linestyle='--', linewidth=1.0,
                            edgecolor=HOTSPOT, zorder=3,
                            label='hotspot (r = %g m)' % radius_m if k == 0 else None))
    xy = pipe_map.xy[scenario.defects]
    ax.plot(xy[:, 0], xy[:, 1], marker='o', markersize=3, color=DEFECT, linestyle='none',
            zorder=4, label=f'defects ({len(scenario.defects)})')


def render_map_png(path, pipe_map, depot=None, scenario=None, title=None, dpi=150):
    """Render the map (and optionally depot and defects) to a PNG file at ``path``."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 10))
    try:
        draw_network(ax, pipe_map)
        if scenario is not None:
            draw_defects(ax, pipe_map, scenario)
        if depot is not None:
            draw_depot(ax, pipe_map, depot)
        if depot is not None or scenario is not None:
            ax.legend(loc='upper right', fontsize=8, framealpha=0.9)
        ax.set_title(title or f'{pipe_map.name}: {pipe_map.n_cells} network cells, '
                     f'{pipe_map.resolution:g} m cells')
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)
    finally:
        plt.close(fig)
    return path

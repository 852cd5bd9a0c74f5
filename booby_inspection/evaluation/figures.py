"""
Figures 12-16 of the paper from a sweep: one PNG per metric, one panel per severity.

Paper form (section 5.2): x = number of UAVs (linear), y = the metric on a
log2 scale, one line per planner (mean over runs, markers) with its 95 %
confidence band (shaded; Student t over runs). Matplotlib, Agg backend.
"""

import os

import numpy as np

FIGURES = (
    ('fig12_mean_detection_time.png', 'mean_detection_time', 'Mean detection time (s)'),
    ('fig13_total_distance.png', 'total_distance', 'Total travelled distance (m)'),
    ('fig14_running_time.png', 'running_time', 'Running time (s)'),
    ('fig15_max_tour_length.png', 'max_tour_length', 'Maximum tour length (m)'),
    ('fig16_avg_energy.png', 'avg_energy', 'Average consumed energy (J)'),
)
COLORS = {'booby': '#d62728', 'aco': '#2ca02c', 'pso': '#9467bd', 'ota': '#1f77b4',
          'random': '#7f7f7f'}
MARKERS = {'booby': 'o', 'aco': 's', 'pso': '^', 'ota': 'D', 'random': 'v'}
PANEL_TITLES = {'simple': '(a) simple (3 x 10 defects)', 'average': '(b) average (9 x 20 defects)',
                'advanced': '(c) advanced (27 x 30 defects)'}


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def metric_figure(table, metric, ylabel, title=None):
    """
    Draw one metric's figure: a panel per severity, a line and 95 % band per planner.

    :param table: a :class:`~.aggregate.RunTable`.
    :param metric: a column of the table (e.g. ``'total_distance'``).
    :param ylabel: y-axis label with its unit.
    :param title: figure title (default: the label).
    :returns: the matplotlib Figure (close it with ``plt.close(fig)``).
    """
    plt = _pyplot()
    n = max(1, len(table.severities))
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 4.0), squeeze=False)
    for ax, severity in zip(axes[0], table.severities):
        drawn = []
        for planner in table.planners:
            us, means, cis = table.series(planner, severity, metric)
            keep = np.isfinite(means) & (means > 0)
            if not keep.any():
                continue
            us, means, cis = us[keep], means[keep], cis[keep]
            color = COLORS.get(planner)
            ax.plot(us, means, marker=MARKERS.get(planner, 'o'), markersize=4, color=color,
                    label=planner, linewidth=1.4)
            low = np.maximum(means - cis, means * 1e-3)
            ax.fill_between(us, low, means + cis, color=color, alpha=0.18, linewidth=0)
            drawn.append(means)
        ax.set_yscale('log', base=2)
        if drawn:  # frame the means; a wide band of few runs must not flatten the lines
            every = np.concatenate(drawn)
            ax.set_ylim(every.min() / 2, every.max() * 2)
        ax.set_xticks(table.uavs)
        ax.set_xlabel('number of UAVs U')
        ax.set_ylabel(ylabel)
        ax.set_title(PANEL_TITLES.get(severity, severity), fontsize=10)
        ax.grid(True, which='major', alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc='upper center', ncol=len(labels), frameon=False,
                   bbox_to_anchor=(0.5, 1.0))
    runs = sorted({table.runs(p, s, u) for p in table.planners for s in table.severities
                   for u in table.uavs} - {0})
    runs_text = f'{runs[0]}' if len(runs) == 1 else f'{runs[0]}-{runs[-1]}' if runs else '0'
    fig.suptitle(f'{title or ylabel}: mean over {runs_text} runs, 95 % confidence band',
                 y=0.02, fontsize=9, va='bottom')
    fig.tight_layout(rect=(0, 0.05, 1, 0.92))
    return fig


def write_figures(table, out_dir):
    """
    Write Figures 12-16 as PNGs into ``out_dir`` (blocks; about 1 s).

    :returns: the list of written paths.
    """
    plt = _pyplot()
    paths = []
    for filename, metric, ylabel in FIGURES:
        fig = metric_figure(table, metric, ylabel)
        path = os.path.join(out_dir, filename)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths

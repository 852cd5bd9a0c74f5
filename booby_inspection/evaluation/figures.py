"""
Figures 12-16 of the paper from a sweep: one PNG per metric, one column per severity.

Paper form (section 5.2): x = number of UAVs (linear), y = the metric on a
log2 scale, one line per planner (mean over runs). So that every planner shows:

- random, whose values are 60-400x the others' on most metrics, is drawn on its
  own panel below each severity's (its own log2 range), instead of setting the
  range that squeezes the four others into one band;
- each planner has its own colour, marker and line style, and ACO's markers are
  open and drawn on top, so no line hides another;
- the 95 % confidence band of the mean (Student t over runs) is shaded only for
  cells with at least :data:`MIN_BAND_RUNS` runs; the caption gives n.

Matplotlib, Agg backend.
"""

import os

import numpy as np

FIGURES = (
    ('fig12_mean_detection_time.png', 'mean_detection_time', 'Mean detection time (s)'),
    ('fig13_total_distance.png', 'total_distance', 'Total travelled distance (m)'),
    ('fig14_running_time.png', 'running_time', 'Running time, planner CPU (s)'),
    ('fig15_max_tour_length.png', 'max_tour_length', 'Maximum tour length (m)'),
    ('fig16_avg_energy.png', 'avg_energy', 'Average consumed energy (J)'),
)
COLORS = {'booby': '#d62728', 'aco': '#2ca02c', 'pso': '#9467bd', 'ota': '#1f77b4',
          'random': '#7f7f7f'}
MARKERS = {'booby': 'o', 'aco': 's', 'pso': '^', 'ota': 'D', 'random': 'v'}
STYLES = {'booby': '-', 'aco': '--', 'pso': '-.', 'ota': ':', 'random': '-'}
ON_TOP = {'aco': 4}          # zorder: ACO's open squares over PSO/OTA's lines
OWN_PANEL = ('random',)      # planners drawn on their own panel under the others
MIN_BAND_RUNS = 5            # fewer runs: no confidence band (it would fill the panel)
PANEL_TITLES = {'simple': '(a) simple (3 x 10 defects)', 'average': '(b) average (9 x 20 defects)',
                'advanced': '(c) advanced (27 x 30 defects)'}


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _draw(ax, table, planners, severity, metric):
    """Draw the lines (and bands where n allows) of ``planners``; return their means."""
    drawn = []
    for planner in planners:
        us, means, cis = table.series(planner, severity, metric)
        keep = np.isfinite(means) & (means > 0)
        if not keep.any():
            continue
        us, means, cis = us[keep], means[keep], cis[keep]
        color = COLORS.get(planner)
        open_marker = planner in ON_TOP
        ax.plot(us, means, marker=MARKERS.get(planner, 'o'), markersize=6 if open_marker else 4,
                color=color, linestyle=STYLES.get(planner, '-'), label=planner, linewidth=1.4,
                markerfacecolor='none' if open_marker else color,
                zorder=ON_TOP.get(planner, 2))
        runs = np.array([table.runs(planner, severity, u) for u in us])
        band = runs >= MIN_BAND_RUNS
        if band.any():
            low = np.maximum(means - cis, means * 1e-3)
            ax.fill_between(us, np.where(band, low, means), np.where(band, means + cis, means),
                            color=color, alpha=0.15, linewidth=0, where=band)
        drawn.append(means)
    ax.set_yscale('log', base=2)
    if drawn:  # frame the means; a wide band of few runs must not flatten the lines
        every = np.concatenate(drawn)
        ax.set_ylim(every.min() / 1.5, every.max() * 1.5)
    ax.set_xticks(table.uavs)
    ax.grid(True, which='major', alpha=0.3)
    return drawn


def metric_figure(table, metric, ylabel, title=None):
    """
    Draw one metric's figure: a column per severity, random on its own panel below.

    :param table: a :class:`~.aggregate.RunTable`.
    :param metric: a column of the table (e.g. ``'total_distance'``).
    :param ylabel: y-axis label with its unit.
    :param title: figure title (default: the label).
    :returns: the matplotlib Figure (close it with ``plt.close(fig)``); its axes are
        the main panels (one per severity) then the own panels (``ax.own_panel``).
    """
    plt = _pyplot()
    n = max(1, len(table.severities))
    own = [p for p in table.planners if p in OWN_PANEL]
    main = [p for p in table.planners if p not in OWN_PANEL]
    rows = 2 if own and main else 1
    fig, axes = plt.subplots(rows, n, figsize=(4.6 * n, 5.2 if rows == 2 else 4.0),
                             squeeze=False, sharex='col',
                             gridspec_kw={'height_ratios': [3, 1.2]} if rows == 2 else None)
    for col, severity in enumerate(table.severities):
        top = axes[0][col]
        _draw(top, table, main or own, severity, metric)
        top.set_ylabel(ylabel)
        top.set_title(PANEL_TITLES.get(severity, severity), fontsize=10)
        if rows == 2:
            bottom = axes[1][col]
            _draw(bottom, table, own, severity, metric)
            bottom.own_panel = True
            bottom.set_ylabel(f'{", ".join(own)} (own scale)', fontsize=8)
            bottom.set_xlabel('number of UAVs U')
        else:
            top.set_xlabel('number of UAVs U')
    handles, labels = [], []
    for row in axes:
        h, lab = row[0].get_legend_handles_labels()
        handles += h
        labels += lab
    if handles:
        fig.legend(handles, labels, loc='upper center', ncol=len(labels), frameon=False,
                   bbox_to_anchor=(0.5, 1.0))
    runs = sorted({table.runs(p, s, u) for p in table.planners for s in table.severities
                   for u in table.uavs} - {0})
    runs_text = f'{runs[0]}' if len(runs) == 1 else f'{runs[0]}-{runs[-1]}' if runs else '0'
    band = (f'95 % confidence band where n >= {MIN_BAND_RUNS}' if runs and runs[-1] >=
            MIN_BAND_RUNS else f'no confidence band (n < {MIN_BAND_RUNS})')
    fig.suptitle(f'{title or ylabel}: mean over n = {runs_text} runs per point; {band}'
                 + ('; random on its own log2 scale below' if rows == 2 else ''),
                 y=0.01, fontsize=9, va='bottom')
    fig.tight_layout(rect=(0, 0.04, 1, 0.93))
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

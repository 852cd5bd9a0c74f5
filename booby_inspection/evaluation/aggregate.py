"""
Turn stored run records into a tidy table, per-cell statistics and Table 7.

Tidy = one row per run (:data:`COLUMNS`). A *cell* is (planner, severity, U);
its statistics over runs are the mean, the standard deviation and the 95 %
confidence half-width of the mean (Student t, n - 1 degrees of freedom).
Units: s, m, m, s, J for the five metrics; ratios are metric / lower bound.
``running_time`` is the planner's CPU time (record version 2, see :mod:`.runner`),
``running_wall_time`` the same calls on the wall clock.
"""

import csv
import math

import numpy as np
from scipy import stats

from ..core.result import METRIC_NAMES

SEVERITY_ORDER = ('simple', 'average', 'advanced')
PLANNER_ORDER = ('booby', 'aco', 'pso', 'ota', 'random')
RATIO_COLUMNS = ('ratio_total_distance', 'ratio_makespan', 'ratio_mean_detection_time')
# the separation flown (MissionResult.separation): m, fraction of the ellipsoid, count
SEPARATION_COLUMNS = ('closest_approach', 'closest_fraction', 'conflicts')
COLUMNS = (('planner', 'uavs', 'severity', 'run', 'seed') + METRIC_NAMES + RATIO_COLUMNS
           + ('running_wall_time', 'makespan', 'wall_time', 'defects_found', 'defects_total',
              'battery_swaps', 'warmup_time', 'warmup_cpu_time', 'mission_cpu_time', 'code',
              'map', 'n_cells', 'key') + SEPARATION_COLUMNS)


def record_row(record):
    """Return the tidy row (dict over :data:`COLUMNS`) of one stored run record."""
    metrics = record['metrics']
    ratios = record.get('bound_ratios') or {}
    row = {k: record[k] for k in ('planner', 'uavs', 'severity', 'run', 'seed', 'key')}
    for name in METRIC_NAMES + ('running_wall_time', 'makespan', 'wall_time',
                                'defects_found', 'defects_total', 'battery_swaps'):
        row[name] = metrics.get(name)
    for name in ('warmup_time', 'warmup_cpu_time', 'mission_cpu_time'):
        row[name] = record.get(name)
    row['code'] = record.get('code')
    for name in RATIO_COLUMNS:
        row[name] = ratios.get(name[len('ratio_'):])
    row['map'] = record.get('map')
    row['n_cells'] = record.get('n_cells')
    for name in SEPARATION_COLUMNS:     # None in records older than the separation
        row[name] = metrics.get(name)
    return row


def _order(values, preferred):
    known = [v for v in dict.fromkeys(preferred) if v in values]
    return known + sorted(v for v in values if v not in preferred)


class RunTable:
    """
    The runs of a sweep, with per-cell statistics.

    :param rows: tidy rows (dicts over :data:`COLUMNS`).
    :param planner_order: report order of the planners (default: the paper's).

    """

    def __init__(self, rows, planner_order=PLANNER_ORDER):
        self.rows = list(rows)
        self.planners = _order({r['planner'] for r in self.rows}, tuple(planner_order))
        self.severities = _order({r['severity'] for r in self.rows}, SEVERITY_ORDER)
        self.uavs = sorted({int(r['uavs']) for r in self.rows})
        rank_p = {p: i for i, p in enumerate(self.planners)}
        rank_s = {s: i for i, s in enumerate(self.severities)}
        self.rows.sort(key=lambda r: (rank_p[r['planner']], int(r['uavs']),
                                      rank_s[r['severity']], int(r['run'])))
        self._cells = {}
        for r in self.rows:
            self._cells.setdefault((r['planner'], r['severity'], int(r['uavs'])), []).append(r)

    @classmethod
    def from_records(cls, records, planner_order=PLANNER_ORDER):
        """Build from stored run records (see :mod:`.store`)."""
        return cls([record_row(r) for r in records], planner_order)

    def __len__(self):
        """Return the number of runs."""
        return len(self.rows)

    def values(self, planner, severity, uavs, metric):
        """Return the finite values of ``metric`` over the runs of one cell (numpy array)."""
        rows = self._cells.get((planner, severity, int(uavs)), [])
        vals = np.array([np.nan if r[metric] is None else float(r[metric]) for r in rows])
        return vals[np.isfinite(vals)]

    def by_seed(self, planner, severity, uavs, metric):
        """Return ``{seed: value}`` of ``metric`` over one cell's runs (finite values only)."""
        out = {}
        for r in self._cells.get((planner, severity, int(uavs)), []):
            v = r[metric]
            if v is not None and math.isfinite(float(v)):
                out[int(r['seed'])] = float(v)
        return out

    def paired(self, planners, severity, uavs, metric):
        """
        Return ``(seeds, {planner: values})``: ``metric`` of the seeds every planner has.

        Runs of one cell share their seeds across planners, so the arrays line up
        run by run (paired comparison); seeds missing for one planner are left out.
        """
        cols = {p: self.by_seed(p, severity, uavs, metric) for p in planners}
        seeds = sorted(set.intersection(*(set(c) for c in cols.values()))) if cols else []
        return seeds, {p: np.array([cols[p][s] for s in seeds]) for p in planners}

    def seed_series(self, planner, severity, metric, uavs=None):
        """
        Return ``(us, {seed: values at us})`` of one planner: the seeds present at every U.

        :param uavs: the fleet sizes to use (default: all of the table's).
        """
        us = [u for u in (uavs or self.uavs) if self.runs(planner, severity, u)]
        cols = [self.by_seed(planner, severity, u, metric) for u in us]
        if not cols:
            return us, {}
        seeds = sorted(set.intersection(*(set(c) for c in cols)))
        return us, {s: [c[s] for c in cols] for s in seeds}

    def runs(self, planner, severity, uavs):
        """Return the number of runs stored for one cell."""
        return len(self._cells.get((planner, severity, int(uavs)), []))

    def mean(self, planner, severity, uavs, metric):
        """Return the mean of ``metric`` over a cell's runs (NaN when it has none)."""
        vals = self.values(planner, severity, uavs, metric)
        return float(vals.mean()) if vals.size else float('nan')

    def stats(self, planner, severity, uavs, metric):
        """Return ``(n, mean, std, ci95 half-width)`` of ``metric`` over a cell's runs."""
        vals = self.values(planner, severity, uavs, metric)
        n = int(vals.size)
        if n == 0:
            return 0, float('nan'), float('nan'), float('nan')
        mean = float(vals.mean())
        if n == 1:
            return 1, mean, 0.0, float('nan')
        std = float(vals.std(ddof=1))
        return n, mean, std, float(stats.t.ppf(0.975, n - 1) * std / math.sqrt(n))

    def series(self, planner, severity, metric):
        """Return ``(uavs, means, ci95)`` arrays of one planner's line in one panel."""
        us, means, cis = [], [], []
        for u in self.uavs:
            n, mean, _, ci = self.stats(planner, severity, u, metric)
            if n:
                us.append(u)
                means.append(mean)
                cis.append(0.0 if math.isnan(ci) else ci)
        return np.array(us), np.array(means), np.array(cis)

    def has(self, planner, severity=None):
        """Return True when ``planner`` has runs (in ``severity`` if given)."""
        return any(key[0] == planner and (severity is None or key[1] == severity)
                   for key in self._cells)

    def summary_rows(self):
        """Return one row per (planner, severity, U, metric) with n, mean, std, ci95."""
        out = []
        for p in self.planners:
            for s in self.severities:
                for u in self.uavs:
                    for m in METRIC_NAMES + ('running_wall_time', 'makespan', 'wall_time'):
                        n, mean, std, ci = self.stats(p, s, u, m)
                        if n:
                            out.append({'planner': p, 'severity': s, 'uavs': u, 'metric': m,
                                        'n': n, 'mean': mean, 'std': std, 'ci95': ci})
        return out


def write_csv(path, rows, columns):
    """Write dict rows to CSV ``path`` with the given column order (blocks on I/O)."""
    with open(path, 'w', newline='', encoding='utf-8') as f:
        writer = csv.DictWriter(f, fieldnames=list(columns), extrasaction='ignore')
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _fmt(row.get(k)) for k in columns})
    return path


def _fmt(value):
    if value is None:
        return ''
    if isinstance(value, float):
        return '' if math.isnan(value) else repr(value)
    return value


# Paper Table 7 (booby vs OTA): {severity: {U: (% diff in max tour length, time ratio)}}.
# The text extraction of the paper drops the advanced U = 16 row; a stray "-38 / 2"
# printed after the table is most likely it.
PAPER_TABLE7 = {
    'simple': {2: (19.1, 8), 4: (-6.7, 8), 6: (-12.6, 8), 8: (-19.5, 8), 10: (-26.2, 9),
               12: (-16.6, 8), 14: (-36.1, 8), 16: (-35.4, 7)},
    'average': {2: (22.0, 4), 4: (-13.5, 4), 6: (-19.2, 4), 8: (-19.1, 4), 10: (-26.2, 4),
                12: (-20.7, 4), 14: (-36.5, 4), 16: (-32.5, 4)},
    'advanced': {2: (23.4, 2), 4: (-6.7, 2), 6: (-14.7, 2), 8: (-18.3, 2), 10: (-25.4, 2),
                 12: (-16.1, 2), 14: (-35.5, 2), 16: (-38.0, 2)},
}
TABLE7_COLUMNS = ('severity', 'uavs', 'runs', 'booby_max_tour_length', 'ota_max_tour_length',
                  'pct_diff_length', 'booby_running_time', 'ota_running_time', 'time_ratio',
                  'paper_pct_diff_length', 'paper_time_ratio')


def table7(table):
    """
    Return Table 7 rows: booby vs OTA per severity and U (means over runs).

    ``pct_diff_length`` = (booby - OTA) / OTA x 100 of the maximum tour length
    (negative: booby's longest tour is shorter); ``time_ratio`` = OTA running
    time / booby running time (> 1: booby is faster). Empty without both planners.
    """
    rows = []
    if not (table.has('booby') and table.has('ota')):
        return rows
    for s in table.severities:
        for u in table.uavs:
            b_len = table.mean('booby', s, u, 'max_tour_length')
            o_len = table.mean('ota', s, u, 'max_tour_length')
            b_t = table.mean('booby', s, u, 'running_time')
            o_t = table.mean('ota', s, u, 'running_time')
            if math.isnan(b_len) or math.isnan(o_len):
                continue
            paper = PAPER_TABLE7.get(s, {}).get(u, (None, None))
            rows.append({
                'severity': s, 'uavs': u,
                'runs': min(table.runs('booby', s, u), table.runs('ota', s, u)),
                'booby_max_tour_length': b_len, 'ota_max_tour_length': o_len,
                'pct_diff_length': (b_len - o_len) / o_len * 100 if o_len else float('nan'),
                'booby_running_time': b_t, 'ota_running_time': o_t,
                'time_ratio': o_t / b_t if b_t else float('nan'),
                'paper_pct_diff_length': paper[0], 'paper_time_ratio': paper[1],
            })
    return rows


def table7_markdown(rows):
    """Return Table 7 as a markdown table (rows from :func:`table7`)."""
    if not rows:
        return '_Table 7 needs runs of both booby and ota._\n'
    lines = ['| severity | U | runs | booby max tour (m) | OTA max tour (m) | % diff in length '
             '| time ratio OTA/booby | paper % diff | paper time ratio |',
             '|---|---:|---:|---:|---:|---:|---:|---:|---:|']
    for r in rows:
        pct = r['pct_diff_length']
        mark = '**' if pct <= -10 else ''
        paper_pct, paper_t = r['paper_pct_diff_length'], r['paper_time_ratio']
        paper_pct = '' if paper_pct is None else f'{paper_pct:.1f}'
        paper_t = '' if paper_t is None else f'{paper_t:g}'
        lines.append(f'| {r["severity"]} | {r["uavs"]} | {r["runs"]} | '
                     f'{r["booby_max_tour_length"]:.1f} | {r["ota_max_tour_length"]:.1f} | '
                     f'{mark}{pct:.1f}{mark} | {r["time_ratio"]:.2f} | {paper_pct} | '
                     f'{paper_t} |')
    lines.append('')
    lines.append('Bold: booby at least 10 % shorter (the paper highlights those). % diff = '
                 '(booby - OTA) / OTA x 100 of the mean maximum tour length; time ratio = mean '
                 'OTA running time / mean booby running time (planner CPU times).')
    return '\n'.join(lines) + '\n'

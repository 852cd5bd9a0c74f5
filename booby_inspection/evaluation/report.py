"""
Write every output of a sweep folder from its stored runs (no mission is flown).

Outputs in the folder: ``runs.csv`` (tidy, one row per run), ``summary.csv``
(mean, std, 95 % CI per planner, severity, U and metric), ``fig12..fig16*.png``
(Figures 12-16), ``table7.md`` and ``table7.csv`` (booby vs OTA) and
``report.md`` (the sweep, the claims with their verdicts, Table 7, the figures).
"""

from collections import Counter
from dataclasses import dataclass
import datetime
import os

from .aggregate import (COLUMNS, PLANNER_ORDER, RunTable, table7, TABLE7_COLUMNS, table7_markdown,
                        write_csv)
from .claims import evaluate_claims, VERDICTS
from .figures import FIGURES, write_figures
from .store import RunStore
from ..core.errors import ConfigError
from ..core.result import METRIC_NAMES


@dataclass
class ReportOutcome:
    """
    What :func:`build_report` wrote.

    :ivar table: the RunTable of the stored runs.
    :ivar claims: the ClaimResults.
    :ivar paths: ``{name: path}`` of the written files.

    """

    table: object
    claims: list
    paths: dict


def build_report(out_dir, figures=True):
    """
    Rebuild CSVs, figures, Table 7 and report.md of sweep folder ``out_dir`` (blocks; ~2 s).

    :param out_dir: a folder written by a sweep (see :mod:`.store`).
    :param figures: also draw Figures 12-16.
    :returns: a :class:`ReportOutcome`.
    :raises ConfigError: when the folder holds no stored run.
    """
    store = RunStore(out_dir)
    records = store.records()
    if not records:
        raise ConfigError(f'{store.root} holds no finished sweep run (expected {store.runs_dir}'
                          '/*.json): run `booby-inspection sweep --out DIR` first')
    manifest = store.read_manifest() or {}
    order = tuple((manifest.get('profile') or {}).get('planners') or ()) + PLANNER_ORDER
    table = RunTable.from_records(records, planner_order=order)
    paths = {}
    paths['runs.csv'] = write_csv(os.path.join(store.root, 'runs.csv'), table.rows, COLUMNS)
    paths['summary.csv'] = write_csv(os.path.join(store.root, 'summary.csv'),
                                     table.summary_rows(),
                                     ('planner', 'severity', 'uavs', 'metric', 'n', 'mean',
                                      'std', 'ci95'))
    t7 = table7(table)
    paths['table7.csv'] = write_csv(os.path.join(store.root, 'table7.csv'), t7, TABLE7_COLUMNS)
    t7_md = table7_markdown(t7)
    with open(os.path.join(store.root, 'table7.md'), 'w', encoding='utf-8') as f:
        f.write('# Table 7: maximum tour length, booby versus OTA\n\n' + t7_md)
    paths['table7.md'] = os.path.join(store.root, 'table7.md')
    if figures:
        for path in write_figures(table, store.root):
            paths[os.path.basename(path)] = path
    claims = evaluate_claims(table, t7)
    text = report_markdown(table, claims, t7_md, manifest, figures)
    paths['report.md'] = os.path.join(store.root, 'report.md')
    with open(paths['report.md'], 'w', encoding='utf-8') as f:
        f.write(text)
    return ReportOutcome(table=table, claims=claims, paths=paths)


def report_markdown(table, claims, table7_md, manifest, figures=True):
    """Return the text of report.md."""
    profile = manifest.get('profile') or {}
    runs = Counter(table.runs(p, s, u) for p in table.planners for s in table.severities
                   for u in table.uavs)
    runs.pop(0, None)
    counts = Counter(c.verdict for c in claims)
    wall = sum(float(r['wall_time'] or 0) for r in table.rows)
    lines = [
        '# Evaluation report: booby versus ACO, PSO, OTA and random',
        '',
        f'Generated {datetime.datetime.now().isoformat(timespec="seconds")} by '
        '`booby-inspection report` from the stored runs; every verdict below is computed '
        'from them (see docs/evaluation.md for the rules).',
        '',
        '## The sweep',
        '',
        f'- map: `{os.path.basename(str(manifest.get("map", "?")))}` '
        f'({_first(table.rows, "n_cells")} network cells)',
        f'- profile(s): {", ".join(manifest.get("profiles") or [profile.get("name", "?")])}; '
        f'base seed {profile.get("base_seed", "?")} (run r uses seed base_seed + r)',
        f'- planners: {", ".join(table.planners)}; U: {", ".join(map(str, table.uavs))}; '
        f'severities: {", ".join(table.severities)}',
        f'- runs stored: {len(table)}; runs per (planner, severity, U) cell: '
        + ', '.join(f'{n} ({k} cells)' for n, k in sorted(runs.items())),
        f'- summed mission wall time: {wall:,.0f} s (CPU time of the sweep, about)',
        f'- parameter fingerprint: `{manifest.get("fingerprint", "?")}`',
        '',
        '## Claims of the paper (sections 5.2 and 6)',
        '',
        'Verdicts: ' + ', '.join(f'{counts.get(v, 0)} {v}' for v in VERDICTS) + '.',
        '',
        'Conventions: a *setting* is a (severity, U) pair; comparisons use the means over '
        'runs; "decreases with U" means strictly from each U to the next (Spearman rho <= '
        '-0.7 counts as *mostly*); "exponential" growth means faster than U and a log-linear '
        "fit beating a power-law fit. Unlike the paper, PSO's mean detection time is "
        'measured (its plan is flown); claims about detection times compare with ACO, OTA '
        'and random as the paper does, and mention PSO apart.',
        '',
        '| # | where | claim | verdict | our numbers |',
        '|---|---|---|---|---|',
    ]
    for c in claims:
        lines.append(f'| {c.cid} | {c.where} | {_cell(c.text)} | **{c.verdict}** | '
                     f'{_cell(c.evidence)} |')
    lines += ['', '## Table 7: maximum tour length, booby versus OTA', '', table7_md.rstrip(),
              '', '## Means over runs', '']
    lines += _means_table(table)
    if figures:
        lines += ['', '## Figures 12-16', '',
                  'x = number of UAVs, y = metric on a log2 scale, one panel per severity, one '
                  'line per planner with its 95 % confidence band over runs.', '']
        for filename, _, label in FIGURES:
            lines.append(f'![{label}]({filename})')
            lines.append('')
    return '\n'.join(lines).rstrip() + '\n'


def _first(rows, key):
    return rows[0].get(key) if rows else '?'


def _cell(text):
    return str(text).replace('|', '\\|').replace('\n', ' ')


def _means_table(table):
    """Return markdown lines: one row per (severity, U), one column per planner and metric."""
    out = []
    for metric in METRIC_NAMES:
        out.append(f'**{metric}**')
        out.append('')
        out.append('| severity | U | ' + ' | '.join(table.planners) + ' |')
        out.append('|---|---:|' + '---:|' * len(table.planners))
        for s in table.severities:
            for u in table.uavs:
                cells = []
                for p in table.planners:
                    n, mean, _, ci = table.stats(p, s, u, metric)
                    if not n:
                        cells.append('')
                    elif ci == ci:  # not NaN
                        cells.append(f'{mean:.4g} +- {ci:.2g}')
                    else:
                        cells.append(f'{mean:.4g}')
                out.append(f'| {s} | {u} | ' + ' | '.join(cells) + ' |')
        out.append('')
    return out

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
from .claim_checks import THRESHOLDS
from .claims import energy_note, evaluate_claims, FAILS, HOLDS, PARTLY, UNTESTED, VERDICTS
from .figures import FIGURES, write_figures
from .stats import ALPHA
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
    cpu = sum(float(r.get('mission_cpu_time') or 0) for r in table.rows)
    codes = Counter(r.get('code') for r in table.rows)
    decided = sum(c.verdict in (HOLDS, FAILS, PARTLY) for c in claims)
    tested = sum(c.verdict != UNTESTED for c in claims)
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
        f'- summed mission CPU time: {cpu:,.0f} s (wall time {wall:,.0f} s; CPU / cores = '
        "the sweep's wall time on free cores)",
        '- code version(s): ' + ', '.join(
            f'`{_code_label(manifest, d)}` ({k} runs)' for d, k in codes.most_common()),
        f'- parameter fingerprint: `{manifest.get("settings_fingerprint", "?")}`',
        "- running time = the planner's own CPU time (thread CPU clock) after an untimed "
        'warm-up mission per worker; its wall-clock time is `running_wall_time` in runs.csv',
        '',
        '## Claims of the paper (sections 5.2 and 6)',
        '',
        'Verdicts: ' + ', '.join(f'{counts.get(v, 0)} {v}' for v in VERDICTS) + '.',
        '',
    ]
    if tested and decided < tested:
        lines += [f'**{tested - decided} of {tested} tested claims are not decided with the '
                  'runs stored: those verdicts are provisional; more runs per cell (the '
                  '`paper` profile) would decide them.**', '']
    note = energy_note(table)
    lines += [
        'Rules: runs of one cell share their seeds across planners, so every comparison is '
        'paired by seed: a one-sided Wilcoxon signed-rank test per direction, Holm-corrected '
        f'over the settings of the claim, each direction at {ALPHA / 2:g} (two-sided '
        f'{ALPHA:g}). A setting is decided *yes* or *no* when its corrected p-value is below '
        'that level; a claim holds when every setting is decided yes (C13: more than half), '
        'does not hold when some are decided no and none yes, is *partly* true with both, and '
        'is *not decided* otherwise. "Lowest" against several rivals is an '
        'intersection-union test; "decreases with U" tests the per-seed slope of log(metric) '
        'on log(U); "similar" is a paired TOST. With n runs the smallest one-sided p-value is '
        '2^-n, so a family of 9 settings needs n >= 9. Thresholds: ' + ', '.join(
            f'{k} {v}' for k, v in THRESHOLDS.items()) + ". Unlike the paper, PSO's mean "
        'detection time is measured (its plan is flown); detection-time claims compare with '
        'ACO, OTA and random as the paper does.',
        '',
    ]
    if note:
        lines += ['Energy: ' + note, '']
    lines += [
        '| id | where | claim | verdict | test | p (Holm) | our numbers |',
        '|---|---|---|---|---|---|---|',
    ]
    for c in claims:
        lines.append(f'| {c.cid} | {c.where} | {_cell(c.text)} | **{c.label}** | '
                     f'{_cell(c.test)} | {_cell(c.p)} | {_cell(c.evidence)} |')
    lines += ['', '## Table 7: maximum tour length, booby versus OTA', '', table7_md.rstrip(),
              '', '## Means over runs', '']
    lines += _means_table(table)
    lines += _separation_table(table)
    if figures:
        lines += ['', '## Figures 12-16', '',
                  'x = number of UAVs, y = metric on a log2 scale, one panel per severity, one '
                  'line per planner with its 95 % confidence band over runs.', '']
        for filename, _, label in FIGURES:
            lines.append(f'![{label}]({filename})')
            lines.append('')
    return '\n'.join(lines).rstrip() + '\n'


def _code_label(manifest, digest):
    for code in manifest.get('codes') or []:
        if code.get('digest') == digest:
            describe = code.get('describe')
            return f'{digest} {describe}' if describe else str(digest)
    return str(digest)


def _first(rows, key):
    return rows[0].get(key) if rows else '?'


def _cell(text):
    return str(text).replace('|', '\\|').replace('\n', ' ')


def _separation_table(table):
    """Return markdown lines: the closest approach and the conflicts of every cell."""
    out = ['**separation** (closest approach of two airborne UAVs, m, over the runs; '
           "conflicts: times two came inside each other's ellipsoid, summed)", '',
           '| severity | U | ' + ' | '.join(table.planners) + ' |',
           '|---|---:|' + '---:|' * len(table.planners)]
    for s in table.severities:
        for u in table.uavs:
            cells = []
            for p in table.planners:
                closest = table.values(p, s, u, 'closest_approach')
                conflicts = table.values(p, s, u, 'conflicts')
                if not table.runs(p, s, u) or not (closest.size or conflicts.size):
                    cells.append('')
                    continue
                low = f'{closest.min():.3f} m' if closest.size else '-'
                cells.append(f'{low}, {int(conflicts.sum())} conflicts')
            out.append(f'| {s} | {u} | ' + ' | '.join(cells) + ' |')
    out.append('')
    return out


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

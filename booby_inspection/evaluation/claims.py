"""
The paper's claims (sections 5.2 and 6), each checked against a sweep's numbers.

Every verdict is computed from the :class:`~.aggregate.RunTable` at report time,
never written in advance: ``holds``, ``partly`` (true in some settings or only
under the looser of two readings), ``does not hold``, or ``not tested`` (the
sweep lacks the planners, severities or fleet sizes the claim needs).

Conventions, stated in the report too: a *setting* is a (severity, U) pair;
comparisons use the means over runs; "X decreases with U" means the mean
strictly decreases from each U to the next (``mostly`` when Spearman's rho of
mean against U is <= -0.7 without being strict); "grows exponentially" means
that over the U range the running time grows faster than U itself and a
log-linear fit (log t = a + c U) is closer than a power-law fit
(log t = a + b log U).
"""

from dataclasses import dataclass
import math

import numpy as np
from scipy import stats

from ..core.result import METRIC_NAMES

HOLDS = 'holds'
PARTLY = 'partly'
FAILS = 'does not hold'
UNTESTED = 'not tested'
VERDICTS = (HOLDS, PARTLY, FAILS, UNTESTED)
MAX_LISTED = 6  # exceptions listed per claim in the evidence

# The benchmarks the paper times detections for (it could not for PSO, section 5.2).
MDT_BENCHMARKS = ('aco', 'ota', 'random')
BENCHMARKS = ('aco', 'pso', 'ota', 'random')
UNITS = {'mean_detection_time': 's', 'total_distance': 'm', 'max_tour_length': 'm',
         'running_time': 's', 'avg_energy': 'J', 'makespan': 's', 'wall_time': 's'}


@dataclass
class ClaimResult:
    """
    One claim's verdict.

    :ivar cid: short id (C1...).
    :ivar where: where the paper makes it (section, figure or table).
    :ivar text: the claim, as the paper makes it (paraphrased closely).
    :ivar verdict: one of :data:`VERDICTS`.
    :ivar evidence: our numbers behind the verdict.

    """

    cid: str
    where: str
    text: str
    verdict: str
    evidence: str


def _g(value):
    """Format a number with 3 significant digits (no exponent for ordinary sizes)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return 'n/a'
    if value == 0:
        return '0'
    digits = max(0, 2 - int(math.floor(math.log10(abs(value)))))
    return f'{value:,.{min(digits, 4)}f}'


def _pct(fraction):
    return f'{fraction * 100:.0f} %'


def _by_fraction(ok, total):
    if total == 0:
        return UNTESTED
    if ok == total:
        return HOLDS
    return FAILS if ok == 0 else PARTLY


def _settings(table, planners, uavs=None):
    """Return the (severity, U) pairs where every planner of ``planners`` has runs."""
    out = []
    for s in table.severities:
        for u in table.uavs:
            if uavs is not None and u not in uavs:
                continue
            if all(table.runs(p, s, u) for p in planners):
                out.append((s, u))
    return out


def _present(table, planners):
    return [p for p in planners if table.has(p)]


def _listing(items):
    items = list(items)
    more = len(items) - MAX_LISTED
    text = '; '.join(items[:MAX_LISTED])
    return text + (f'; and {more} more' if more > 0 else '')


def _lowest(table, metric, rivals, uavs=None):
    """Return (ok count, settings, exceptions) of 'booby has the lowest mean ``metric``'."""
    rivals = _present(table, rivals)
    if not table.has('booby') or not rivals:
        return 0, [], []
    settings = _settings(table, ['booby'] + rivals, uavs)
    ok, bad = 0, []
    unit = UNITS.get(metric, '')
    for s, u in settings:
        b = table.mean('booby', s, u, metric)
        best = min(rivals, key=lambda p: table.mean(p, s, u, metric))
        r = table.mean(best, s, u, metric)
        if b < r:
            ok += 1
        else:
            bad.append(f'{s} U={u}: {best} {_g(r)} {unit} vs booby {_g(b)} {unit}')
    return ok, settings, bad


def _lowest_claim(table, metric, rivals, uavs=None, label=''):
    ok, settings, bad = _lowest(table, metric, rivals, uavs)
    if not settings:
        return UNTESTED, 'needs booby and ' + '/'.join(rivals) + ' runs' + label
    text = (f'booby lowest in {ok} of {len(settings)} settings{label} (vs '
            f'{", ".join(_present(table, rivals))})')
    if bad:
        text += '. Not in: ' + _listing(bad)
    return _by_fraction(ok, len(settings)), text


def trend(uavs, means):
    """
    Classify how a mean changes with U.

    :returns: ``'decreasing'`` or ``'increasing'`` (strictly, step by step),
        ``'mostly decreasing'`` / ``'mostly increasing'`` (Spearman rho <= -0.7 /
        >= 0.7), ``'no clear trend'``, or ``'n/a'`` with fewer than 2 points.
    """
    means = np.asarray(means, dtype=float)
    if means.size < 2 or not np.isfinite(means).all():
        return 'n/a'
    steps = np.diff(means)
    if (steps < 0).all():
        return 'decreasing'
    if (steps > 0).all():
        return 'increasing'
    if means.size >= 3:
        rho = stats.spearmanr(uavs, means)[0]
        if rho <= -0.7:
            return 'mostly decreasing'
        if rho >= 0.7:
            return 'mostly increasing'
    return 'no clear trend'


def _trend_claim(table, planners, metric, direction):
    """Check 'the mean ``metric`` of each of ``planners`` goes ``direction`` with U'."""
    planners = _present(table, planners)
    if not planners or len(table.uavs) < 2:
        return UNTESTED, 'needs those planners at 2 or more fleet sizes'
    strict = mostly = total = 0
    parts = []
    for p in planners:
        for s in table.severities:
            us, means, _ = table.series(p, s, metric)
            if us.size < 2:
                continue
            total += 1
            kind = trend(us, means)
            strict += kind == direction
            mostly += kind in (direction, 'mostly ' + direction)
            parts.append(f'{p} {s}: {kind} ({_g(means[0])} at U={us[0]} -> {_g(means[-1])} '
                         f'at U={us[-1]} {UNITS.get(metric, "")})')
    if total == 0:
        return UNTESTED, 'needs runs at 2 or more fleet sizes'
    if strict == total:
        verdict = HOLDS
    elif mostly > 0:
        verdict = PARTLY
    else:
        verdict = FAILS
    return verdict, f'{strict} of {total} series strictly {direction}: ' + '; '.join(parts)


def _reduction(table, severity, rival, metric='mean_detection_time'):
    """Return the mean over U of booby's relative reduction vs ``rival`` (1 - booby/rival)."""
    vals = []
    for u in table.uavs:
        b, r = table.mean('booby', severity, u, metric), table.mean(rival, severity, u, metric)
        if np.isfinite(b) and np.isfinite(r) and r > 0:
            vals.append(1 - b / r)
    return float(np.mean(vals)) if vals else float('nan')


def _enhancement_claim(table, severity, target):
    """Check 'booby's mean detection time is ``target`` better than all benchmarks'."""
    rivals = [p for p in _present(table, MDT_BENCHMARKS) if table.has(p, severity)]
    if not table.has('booby', severity) or not rivals:
        return UNTESTED, f'needs booby and benchmark runs in {severity}'
    red = {p: _reduction(table, severity, p) for p in rivals}
    worst = min(red.values())
    mean = float(np.mean(list(red.values())))
    pso = ''
    if table.has('pso', severity):
        pso = _pct(_reduction(table, severity, 'pso'))
        pso = f'; vs pso (timed here by flying its plan) {pso}'
    text = (f"{severity}: booby's mean detection time is lower by (mean over U) "
            + ', '.join(f'{_pct(v)} vs {p}' for p, v in red.items())
            + f'; smallest {_pct(worst)}, mean over benchmarks {_pct(mean)}{pso}. '
            f'Strict reading (at least {_pct(target)} vs every benchmark): '
            f'{"yes" if worst >= target else "no"}; loose reading (mean over benchmarks): '
            f'{"yes" if mean >= target else "no"}')
    if worst >= target:
        return HOLDS, text
    return (PARTLY if mean >= target else FAILS), text


def _growth(us, means):
    """Return (growth factor over the U range, exponential-looking?) of a running time."""
    us, means = np.asarray(us, float), np.asarray(means, float)
    keep = np.isfinite(means) & (means > 0)
    us, means = us[keep], means[keep]
    if us.size < 2:
        return float('nan'), None
    factor = means[-1] / means[0]
    if us.size < 3:
        return factor, factor > us[-1] / us[0]
    y = np.log(means)
    sse_exp = np.sum((np.polyval(np.polyfit(us, y, 1), us) - y) ** 2)
    sse_pow = np.sum((np.polyval(np.polyfit(np.log(us), y, 1), np.log(us)) - y) ** 2)
    return factor, bool(factor > us[-1] / us[0] and sse_exp < sse_pow)


def _exponential_claim(table):
    if not table.has('booby') or len(table.uavs) < 2:
        return UNTESTED, 'needs booby at 2 or more fleet sizes'
    parts, flags = [], {}
    for p in ['booby'] + _present(table, ('pso', 'aco')):
        for s in table.severities:
            us, means, _ = table.series(p, s, 'running_time')
            factor, expo = _growth(us, means)
            if expo is None:
                continue
            flags.setdefault(p, []).append(expo)
            parts.append(f'{p} {s}: x{_g(factor)} from U={int(us[0])} to U={int(us[-1])}'
                         f'{" (exponential-looking)" if expo else ""}')
    if 'booby' not in flags:
        return UNTESTED, 'needs booby running times at 2 or more fleet sizes'
    booby_ok = not any(flags['booby'])
    others = {p: all(v) for p, v in flags.items() if p != 'booby'}
    text = (f'U range x{table.uavs[-1] / table.uavs[0]:g}. ' + '; '.join(parts))
    if not booby_ok:
        return FAILS, text
    if others and all(others.values()):
        return HOLDS, text
    if not others:
        return PARTLY, text + '. (no PSO or ACO runs to compare)'
    flat = [p for p, v in others.items() if not v]
    return PARTLY, text + ('. booby does not grow exponentially, but neither does '
                           + ' nor '.join(flat))


def _speedup_claim(table, targets):
    """Check booby's mean running-time speed-up over random per severity (mean over U)."""
    if not (table.has('booby') and table.has('random')):
        return UNTESTED, 'needs booby and random runs'
    ok = total = 0
    parts = []
    for s, target in targets.items():
        ratios = [table.mean('random', s, u, 'running_time')
                  / table.mean('booby', s, u, 'running_time')
                  for u in table.uavs if table.runs('booby', s, u) and table.runs('random', s, u)]
        if not ratios:
            continue
        total += 1
        speedup = float(np.mean(ratios))
        ok += speedup >= target
        parts.append(f'{s}: x{_g(speedup)} (claim >= x{target:g}; range '
                     f'x{_g(min(ratios))}-x{_g(max(ratios))} over U)')
    return _by_fraction(ok, total), ('random running time / booby running time, mean over U: '
                                     + '; '.join(parts))


def _similar_claim(table, metric, rivals, uavs, tolerance=0.10):
    rivals = _present(table, rivals)
    settings = _settings(table, ['booby'] + rivals, uavs)
    if not settings or not rivals:
        return UNTESTED, f'needs booby and {"/".join(rivals)} at U in {sorted(uavs)}'
    ok = total = 0
    parts = []
    for s, u in settings:
        b = table.mean('booby', s, u, metric)
        for p in rivals:
            r = table.mean(p, s, u, metric)
            diff = (b - r) / r
            total += 1
            ok += abs(diff) <= tolerance
            parts.append(f'{s} U={u} vs {p}: {diff * 100:+.0f} %')
    return _by_fraction(ok, total), (f'within +-{tolerance * 100:.0f} % in {ok} of {total} '
                                     'comparisons: ' + _listing(parts))


def _random_fastest_benchmark(table):
    rivals = _present(table, ('aco', 'pso', 'ota'))
    if not table.has('random') or not rivals:
        return UNTESTED, 'needs random and other benchmark runs'
    settings = _settings(table, ['random'] + rivals)
    ok, bad = 0, []
    for s, u in settings:
        r = table.mean('random', s, u, 'running_time')
        best = min(rivals, key=lambda p: table.mean(p, s, u, 'running_time'))
        if r < table.mean(best, s, u, 'running_time'):
            ok += 1
        else:
            bad.append(f'{s} U={u}: {best} {_g(table.mean(best, s, u, "running_time"))} s vs '
                       f'random {_g(r)} s')
    text = f'random fastest benchmark in {ok} of {len(settings)} settings'
    return _by_fraction(ok, len(settings)), text + ('. Not in: ' + _listing(bad) if bad else '')


def _mdt_vs_random(table, target=0.13):
    settings = _settings(table, ['booby', 'random'])
    if not settings:
        return UNTESTED, 'needs booby and random runs'
    red = [(s, u, 1 - table.mean('booby', s, u, 'mean_detection_time')
            / table.mean('random', s, u, 'mean_detection_time')) for s, u in settings]
    ok = sum(r >= target for _, _, r in red)
    worst = min(red, key=lambda x: x[2])
    text = (f'reduction >= {_pct(target)} in {ok} of {len(red)} settings; smallest '
            f'{_pct(worst[2])} ({worst[0]} U={worst[1]}), largest {_pct(max(r for *_, r in red))}')
    return _by_fraction(ok, len(red)), text


def _aco_worse(table):
    rivals = _present(table, ('random', 'ota'))
    settings = _settings(table, ['aco'] + rivals)
    if not rivals or not settings:
        return UNTESTED, 'needs aco, random and ota runs'
    ok, bad = 0, []
    for s, u in settings:
        a = table.mean('aco', s, u, 'mean_detection_time')
        worst_rival = max(rivals, key=lambda p: table.mean(p, s, u, 'mean_detection_time'))
        w = table.mean(worst_rival, s, u, 'mean_detection_time')
        if a > w:
            ok += 1
        else:
            bad.append(f'{s} U={u}: aco {_g(a)} s vs {worst_rival} {_g(w)} s')
    text = f'aco worse than both {"/".join(rivals)} in {ok} of {len(settings)} settings'
    return _by_fraction(ok, len(settings)), text + ('. Not in: ' + _listing(bad) if bad else '')


def _table7_length(rows):
    if not rows:
        return UNTESTED, 'needs booby and ota runs'
    better = [r for r in rows if r['pct_diff_length'] <= -10]
    n = len(rows)
    text = (f'booby >= 10 % shorter in {len(better)} of {n} settings; % diff ranges '
            f'{min(r["pct_diff_length"] for r in rows):+.1f} to '
            f'{max(r["pct_diff_length"] for r in rows):+.1f} (paper: -38.0 to +23.4, booby '
            f'longer only at U=2)')
    if len(better) * 2 > n:
        return HOLDS, text
    return (PARTLY if better else FAILS), text


def _table7_time(rows):
    if not rows:
        return UNTESTED, 'needs booby and ota runs'
    faster = [r for r in rows if r['time_ratio'] > 1]
    per_sev = {}
    for r in rows:
        per_sev.setdefault(r['severity'], []).append(r['time_ratio'])
    means = ', '.join(f'{s} x{_g(float(np.mean(v)))}' for s, v in per_sev.items())
    text = (f'booby faster than OTA in {len(faster)} of {len(rows)} settings; time ratio '
            f'OTA/booby (mean over U) {means}'
            + ' (paper: x8 simple, x4 average, x2 advanced)')
    return _by_fraction(len(faster), len(rows)), text


def _energy_not_decreasing(table):
    planners = _present(table, ('ota', 'aco'))
    if not planners or len(table.uavs) < 2:
        return UNTESTED, 'needs ota/aco at 2 or more fleet sizes'
    verdict, text = _trend_claim(table, planners, 'avg_energy', 'decreasing')
    flipped = {HOLDS: FAILS, FAILS: HOLDS}.get(verdict, verdict)
    return flipped, text


def _significant_at_max_u(table):
    """At the largest U: booby lowest in each metric, its 95 % CI clear of every rival's."""
    rivals = _present(table, BENCHMARKS)
    if not table.has('booby') or not rivals:
        return UNTESTED, 'needs booby and benchmark runs'
    u = table.uavs[-1]
    ok = total = 0
    bad = []
    for s in table.severities:
        for m in METRIC_NAMES:
            here = [p for p in rivals if table.values(p, s, u, m).size]
            if not table.values('booby', s, u, m).size or not here:
                continue
            total += 1
            _, b, _, b_ci = table.stats('booby', s, u, m)
            b_hi = b + (0 if math.isnan(b_ci) else b_ci)
            lows = {}
            for p in here:
                _, r, _, r_ci = table.stats(p, s, u, m)
                lows[p] = r - (0 if math.isnan(r_ci) else r_ci)
            if b_hi < min(lows.values()):
                ok += 1
            else:
                best = min(here, key=lambda p: table.mean(p, s, u, m))
                bad.append(f'{s} {m}: booby {_g(b)} vs {best} {_g(table.mean(best, s, u, m))}')
    if total == 0:
        return UNTESTED, f'no runs at U={u}'
    text = (f'at U={u}: booby lowest with non-overlapping 95 % CIs in {ok} of {total} '
            '(severity, metric) pairs')
    return _by_fraction(ok, total), text + ('. Not in: ' + _listing(bad) if bad else '')


def evaluate_claims(table, table7_rows):
    """
    Check every claim of the paper's sections 5.2 and 6 against ``table``.

    :param table: a :class:`~.aggregate.RunTable`.
    :param table7_rows: rows of :func:`~.aggregate.table7`.
    :returns: a list of :class:`ClaimResult`, in the paper's order.
    """
    big_u = [u for u in table.uavs if u > 2]
    checks = [
        ('5.2.1, Fig. 12', 'Booby has the lowest mean detection time in all settings (vs ACO, '
         'OTA and random; the paper did not time PSO).',
         lambda: _lowest_claim(table, 'mean_detection_time', MDT_BENCHMARKS)),
        ('5.2.1', 'Booby reduces the mean detection time by at least 13 % compared with '
         'random.', lambda: _mdt_vs_random(table)),
        ('5.2.1', 'As U increases, the mean detection time of booby, OTA and random '
         'decreases.', lambda: _trend_claim(table, ('booby', 'ota', 'random'),
                                            'mean_detection_time', 'decreasing')),
        ('5.2.1', "ACO's mean detection time increases with the number of UAVs.",
         lambda: _trend_claim(table, ('aco',), 'mean_detection_time', 'increasing')),
        ('5.2.1', "ACO's mean detection time is worse than random's and OTA's.",
         lambda: _aco_worse(table)),
        ('5.2.2, Fig. 13', 'Booby has the lowest total travelled distance when U > 2.',
         lambda: _lowest_claim(table, 'total_distance', BENCHMARKS, big_u, ' with U > 2')),
        ('5.2.2', "At U = 2 booby's total distance is similar to OTA's and ACO's (we read "
         '"similar" as within 10 %).',
         lambda: _similar_claim(table, 'total_distance', ('ota', 'aco'), {2})),
        ('5.2.3, Fig. 14', 'Random has the shortest running time of the benchmarks.',
         lambda: _random_fastest_benchmark(table)),
        ('5.2.3, Fig. 14', 'Booby solves every scenario faster than all the other algorithms.',
         lambda: _lowest_claim(table, 'running_time', BENCHMARKS)),
        ('5.2.3, 6', 'Average speed-up of booby over random: at least 3x in simple, 3x in '
         'average, 1.2x in advanced severity.',
         lambda: _speedup_claim(table, {'simple': 3.0, 'average': 3.0, 'advanced': 1.2})),
        ('5.2.3', "Booby's running time does not grow exponentially with U, unlike PSO's and "
         "ACO's.", lambda: _exponential_claim(table)),
        ('5.2.4, Fig. 15', 'Booby consistently has the lowest (average) maximum tour length '
         '(the paper compares with OTA and ACO).',
         lambda: _lowest_claim(table, 'max_tour_length', ('ota', 'aco'))),
        ('5.2.4, Table 7', 'Booby reduces the maximum tour length by more than 10 % vs OTA in '
         'most scenarios.', lambda: _table7_length(table7_rows)),
        ('5.2.4, Table 7', 'Booby is faster than OTA in all cases.',
         lambda: _table7_time(table7_rows)),
        ('5.2.5, Fig. 16', 'Average consumed energy decreases with U for PSO and random.',
         lambda: _trend_claim(table, ('pso', 'random'), 'avg_energy', 'decreasing')),
        ('5.2.5', 'That decrease is not seen for OTA and ACO.',
         lambda: _energy_not_decreasing(table)),
        ('5.2.5', "Booby's average consumed energy decreases as UAVs are added (scalable).",
         lambda: _trend_claim(table, ('booby',), 'avg_energy', 'decreasing')),
        ('5.2.5', "At U = 2, 4, 6 booby's average energy is comparable to OTA's and ACO's "
         '(within 10 %).',
         lambda: _similar_claim(table, 'avg_energy', ('ota', 'aco'), {2, 4, 6})),
        ('6', 'Booby uses less energy than the benchmarks (lowest average energy).',
         lambda: _lowest_claim(table, 'avg_energy', BENCHMARKS)),
        ('6', 'Simple severity: 59 % better mean detection time than all benchmarks.',
         lambda: _enhancement_claim(table, 'simple', 0.59)),
        ('6', 'Advanced severity: 13 % better mean detection time than all benchmarks.',
         lambda: _enhancement_claim(table, 'advanced', 0.13)),
        ('6', "Booby's mean detection time decreases as UAVs are added.",
         lambda: _trend_claim(table, ('booby',), 'mean_detection_time', 'decreasing')),
        ('6', 'Booby outperforms all the benchmarks significantly as the number of UAVs '
         'grows (read: at the largest U, lowest in each metric with 95 % CIs apart).',
         lambda: _significant_at_max_u(table)),
    ]
    out = []
    for i, (where, text, check) in enumerate(checks, start=1):
        verdict, evidence = check()
        out.append(ClaimResult(cid=f'C{i}', where=where, text=text, verdict=verdict,
                               evidence=evidence))
    return out

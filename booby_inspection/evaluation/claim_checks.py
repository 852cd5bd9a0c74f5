"""
The tests behind the paper's claims: each builds one family of paired comparisons.

A check returns a :class:`Check`: one :class:`~.stats.Comparison` per setting
(a (severity, U) pair, a (planner, severity) trend, a rival...), every one
claimed negative (``d < 0``) on per-seed paired differences; :mod:`.claims`
Holm-corrects the family and turns the decisions into a verdict. Every numeric
threshold of a claim is in :data:`THRESHOLDS`. Running times are the planners'
own CPU times (s) unless a claim says otherwise.
"""

from dataclasses import dataclass, field

import numpy as np

from .stats import compare, Comparison, intersect, one_sided, slopes, TEST_NAME

TREND_TEST = 'Wilcoxon signed-rank of per-seed log-log slopes, Holm'
TOST_TEST = 'paired TOST (two Wilcoxon signed-rank tests), Holm'

# Every threshold of every claim, in one place (fractions; ratios are x-fold).
THRESHOLDS = {
    'similar': 0.10,          # C7, C18: "similar" / "comparable" = paired ratio within +-10 %
    'mdt_vs_random': 0.13,    # C2: at least 13 % lower mean detection time than random
    'table7_shorter': 0.10,   # C13: booby's max tour at least 10 % shorter than OTA's
    'enh_simple': 0.59,       # C20: 59 % better mean detection time (simple), vs each benchmark
    'enh_advanced': 0.13,     # C21: 13 % better (advanced), vs each benchmark
    'speedup': {'simple': 3.0, 'average': 3.0, 'advanced': 1.2},   # C10: random / booby time
    'superlinear': 1.0,       # C11: elasticity d log(time) / d log(U) above 1 = "exponential"
}
MDT_BENCHMARKS = ('aco', 'ota', 'random')
BENCHMARKS = ('aco', 'pso', 'ota', 'random')


@dataclass
class Check:
    """
    One claim's family of comparisons.

    :ivar comparisons: one Comparison per setting, each claimed ``d < 0``.
    :ivar mode: ``'all'`` (the claim is universal) or ``'most'`` (more than half).
    :ivar note: descriptive numbers printed before the decisions.
    :ivar untested: why nothing could be tested ('' when something was).
    :ivar test: the test, for the report.

    """

    comparisons: list = field(default_factory=list)
    mode: str = 'all'
    note: str = ''
    untested: str = ''
    test: str = TEST_NAME


def present(table, planners):
    """Return the planners of ``planners`` that have runs in ``table``."""
    return [p for p in planners if table.has(p)]


def settings(table, planners, uavs=None):
    """Return the (severity, U) pairs where every planner of ``planners`` has runs."""
    return [(s, u) for s in table.severities for u in table.uavs
            if (uavs is None or u in uavs) and all(table.runs(p, s, u) for p in planners)]


def _ratio(a, b):
    with np.errstate(divide='ignore', invalid='ignore'):
        r = a / b
    r = r[np.isfinite(r)]
    return float(np.median(r)) if r.size else float('nan')


def lower(table, metric, a, rivals, s, u, factor=1.0):
    """
    Comparison "``a`` < ``factor`` x every rival" on ``metric`` at (s, u), paired by seed.

    One rival is a plain paired test; several form an intersection-union test.
    """
    parts = []
    for r in rivals:
        _, v = table.paired([a, r], s, u, metric)
        ratio = _ratio(v[a], v[r])
        parts.append(compare(f'{a} < {r}', v[a] - factor * v[r],
                             f'{a}/{r} median {ratio:.3g}'))
    c = intersect(f'{s} U={u}', parts)
    return c


def lowest(table, metric, a, rivals, uavs=None, factor=1.0, mode='all'):
    """Check "``a`` has the lowest ``metric`` (below ``factor`` x each rival) in each setting"."""
    rivals = present(table, rivals)
    pairs = settings(table, [a] + rivals, uavs) if rivals and table.has(a) else []
    if not pairs:
        return Check(untested=f'needs {a} and {"/".join(rivals) or "rival"} runs')
    return Check([lower(table, metric, a, rivals, s, u, factor) for s, u in pairs], mode,
                 f'{a} vs {", ".join(rivals)}.')


def similar(table, metric, a, rivals, uavs, tol):
    """Check "``a`` within +-``tol`` of each rival" (paired two one-sided tests) at ``uavs``."""
    rivals = present(table, rivals)
    pairs = settings(table, [a] + rivals, uavs) if rivals and table.has(a) else []
    missing = sorted(set(uavs) - {u for _, u in pairs})
    gap = f' U = {", ".join(map(str, missing))} not swept.' if missing else ''
    if not pairs:
        return Check(untested=f'needs {a} and {"/".join(rivals)} at U in {sorted(uavs)}.{gap}')
    out = []
    for s, u in pairs:
        for r in rivals:
            _, v = table.paired([a, r], s, u, metric)
            n, hi_less, hi_greater = one_sided(v[a] - (1 + tol) * v[r])
            _, lo_less, lo_greater = one_sided(v[a] - (1 - tol) * v[r])
            out.append(Comparison(f'{s} U={u} vs {r}', n, max(hi_less, lo_greater),
                                  min(1.0, 2 * min(hi_greater, lo_less)),
                                  f'{a}/{r} median {_ratio(v[a], v[r]):.3g}'))
    return Check(out, 'all', f'within +-{tol * 100:.0f} %.{gap}', test=TOST_TEST)


def trend(table, planners, metric, sign=-1, relative_to=None):
    """
    Check "``metric`` of each planner decreases (sign -1) or increases (+1) with U".

    Per seed, the slope of log(metric) on log(U) over the swept U (its elasticity);
    the claim per (planner, severity) is that the slopes are centred below 0
    (sign -1) or above 0. With ``relative_to`` (rival names) the metric is the
    planner's over each rival's, seed by seed (one comparison per rival).
    """
    out = []
    if len(table.uavs) < 2:
        return Check(untested='needs 2 or more fleet sizes')
    for p in present(table, planners):
        rivals = list(relative_to) if relative_to else [None]
        for r in rivals:
            if r is not None and not table.has(r):
                continue
            for s in table.severities:
                us, mine = table.seed_series(p, s, metric)
                if r is not None:
                    us_r, theirs = table.seed_series(r, s, metric, us)
                    keep = [i for i, u in enumerate(us) if u in us_r]
                    mine = {k: [v[i] / theirs[k][us_r.index(us[i])] for i in keep]
                            for k, v in mine.items() if k in theirs}
                    us = [us[i] for i in keep]
                if len(us) < 2 or not mine:
                    continue
                b = slopes(us, mine)
                name = f'{p}/{r}' if r else p
                out.append(compare(f'{name} {s}', -sign * b,
                                   f'elasticity median {np.median(b):+.2f}'
                                   if b.size else ''))
    if not out:
        return Check(untested=f'needs {"/".join(planners)} at 2 or more fleet sizes')
    word = 'decreasing' if sign < 0 else 'increasing'
    return Check(out, 'all', f'claimed {word} in U = {table.uavs[0]}..{table.uavs[-1]}; '
                 'per seed, slope of log(metric) on log(U).', test=TREND_TEST)


def exponential(table):
    """C11: booby's CPU time grows at most linearly in U (elasticity < 1), ACO/PSO faster."""
    if not table.has('booby') or len(table.uavs) < 2:
        return Check(untested='needs booby at 2 or more fleet sizes')
    k = THRESHOLDS['superlinear']
    out = []
    for p in ['booby'] + present(table, ('pso', 'aco')):
        sign = 1 if p == 'booby' else -1
        for s in table.severities:
            us, per = table.seed_series(p, s, 'running_time')
            if len(us) < 2 or not per:
                continue
            b = slopes(us, per)
            out.append(compare(f'{p} {s}', sign * (b - k), f'elasticity median '
                               f'{np.median(b):.2f}' if b.size else ''))
    return Check(out, 'all', f'"exponential" read as CPU-time elasticity in U above {k:g} '
                 f'(booby claimed below, PSO/ACO above).', test=TREND_TEST)


def per_seed_over_u(table, a, r, s, metric, fn):
    """Return per-seed means over U of ``fn(a value, r value)`` (seeds at every common U)."""
    us, mine = table.seed_series(a, s, metric)
    us_r, theirs = table.seed_series(r, s, metric, us)
    out = []
    for seed, vals in mine.items():
        if seed in theirs:
            pairs = [(vals[i], theirs[seed][us_r.index(u)]) for i, u in enumerate(us)
                     if u in us_r]
            if pairs:
                out.append(float(np.mean([fn(x, y) for x, y in pairs])))
    return np.array(out)


def enhancement(table, severity, target):
    """C20/C21: booby's detection time at least ``target`` lower vs each benchmark (U mean)."""
    rivals = [p for p in present(table, MDT_BENCHMARKS) if table.has(p, severity)]
    if not table.has('booby', severity) or not rivals:
        return Check(untested=f'needs booby and benchmark runs in {severity}')
    out = []
    for r in rivals:
        red = per_seed_over_u(table, 'booby', r, severity, 'mean_detection_time',
                              lambda b, x: 1 - b / x)
        out.append(compare(f'vs {r}', target - red,
                           f'reduction median {np.median(red) * 100:.0f} %' if red.size else ''))
    note = f'{severity}: per seed, reduction 1 - booby/rival averaged over U, vs each benchmark.'
    if table.has('pso', severity):
        red = per_seed_over_u(table, 'booby', 'pso', severity, 'mean_detection_time',
                              lambda b, x: 1 - b / x)
        if red.size:
            note += f' (PSO, flown here, not in the family: median {np.median(red) * 100:.0f} %.)'
    return Check(out, 'all', note)


def speedup(table, targets):
    """C10: random CPU time / booby CPU time, geometric mean over U, at least the target."""
    if not (table.has('booby') and table.has('random')):
        return Check(untested='needs booby and random runs')
    out = []
    for s, target in targets.items():
        if not table.has('booby', s):
            continue
        logs = per_seed_over_u(table, 'random', 'booby', s, 'running_time',
                               lambda x, b: np.log(x / b))
        out.append(compare(f'{s} (>= x{target:g})', np.log(target) - logs,
                           f'speed-up median x{np.exp(np.median(logs)):.2f}' if logs.size else ''))
    return Check(out, 'all', 'CPU times; per seed, geometric mean over U of random/booby.')


def worse(table, metric, a, rivals, uavs=None):
    """Check that ``a`` has a higher ``metric`` than every rival, in each setting."""
    rivals = present(table, rivals)
    pairs = settings(table, [a] + rivals, uavs) if rivals and table.has(a) else []
    if not pairs:
        return Check(untested=f'needs {a} and {"/".join(rivals) or "rival"} runs')
    out = []
    for s, u in pairs:
        parts = []
        for r in rivals:
            _, v = table.paired([a, r], s, u, metric)
            parts.append(compare(f'{a} > {r}', v[r] - v[a],
                                 f'{a}/{r} median {_ratio(v[a], v[r]):.3g}'))
        out.append(intersect(f'{s} U={u}', parts))
    return Check(out, 'all', f'{a} vs {", ".join(rivals)}.')


def at_max_u(table, metrics):
    """C23: at the largest U, booby lowest in each metric vs every benchmark with runs."""
    rivals = present(table, BENCHMARKS)
    if not table.has('booby') or not rivals:
        return Check(untested='needs booby and benchmark runs')
    u = table.uavs[-1]
    out = []
    for s in table.severities:
        for m in metrics:
            here = [p for p in rivals if table.values(p, s, u, m).size]
            if table.values('booby', s, u, m).size and here:
                c = lower(table, m, 'booby', here, s, u)
                c.label = f'{s} {m}'
                out.append(c)
    return Check(out, 'all', f'U={u}; each (severity, metric) vs every benchmark.')

"""
Paired tests of significance behind the claims' verdicts (scipy.stats; ROS-free).

Runs of one cell share seeds across planners (run r has seed base_seed + r for
every planner, U and severity), so two planners are compared by the per-seed
differences, never by two means. Every comparison is a pair of one-sided
Wilcoxon signed-rank tests (exact distribution for small n, zero differences
dropped): ``p_yes`` for the direction the claim asserts, ``p_no`` for the
opposite. Within a claim the p-values of its settings are Holm-corrected, each
direction at ``ALPHA / 2`` (together a two-sided test at ``ALPHA``); a setting is
decided *yes* or *no* when its corrected p-value is below that level, and is
*undecided* otherwise. With n paired runs the smallest possible one-sided
p-value is 2^-n, so n = 2 can never decide anything, and a family of 9
settings needs n >= 9.

A setting whose claim joins several comparisons ("booby lower than every
rival") is an intersection-union test: ``p_yes`` is the largest of its
comparisons' ``p_yes`` (no correction needed), ``p_no`` the smallest ``p_no``
times the number of comparisons (Bonferroni).
"""

from dataclasses import dataclass
import math

import numpy as np
from scipy import stats

ALPHA = 0.05          # two-sided family-wise level of every claim
YES, NO, UNDECIDED = 'yes', 'no', 'undecided'
TEST_NAME = 'paired Wilcoxon signed-rank, Holm over settings'


@dataclass
class Comparison:
    """
    One paired comparison (or an intersection of several), before the family correction.

    :ivar label: what is compared, e.g. ``'simple U=8: booby < aco'``.
    :ivar n: paired runs.
    :ivar p_yes: one-sided p-value for the claimed direction.
    :ivar p_no: one-sided p-value for the opposite direction.
    :ivar effect: a summary of the effect (median paired difference, ratio...).
    :ivar decision: YES, NO or UNDECIDED after :func:`decide`.
    :ivar p_adj: the Holm-adjusted p-value of the decided direction (or of p_yes).

    """

    label: str
    n: int
    p_yes: float
    p_no: float
    effect: str = ''
    decision: str = UNDECIDED
    p_adj: float = float('nan')


def one_sided(d):
    """
    Return ``(n, p_less, p_greater)`` of Wilcoxon signed-rank tests of differences ``d``.

    ``p_less`` tests "the differences are centred below 0". Zero differences are
    dropped; with none left both p-values are 1.
    """
    d = np.asarray(d, dtype=float)
    d = d[np.isfinite(d)]
    n = int(d.size)
    nz = d[d != 0]
    if nz.size == 0:
        return n, 1.0, 1.0
    less = stats.wilcoxon(nz, alternative='less', zero_method='wilcox').pvalue
    greater = stats.wilcoxon(nz, alternative='greater', zero_method='wilcox').pvalue
    return n, float(less), float(greater)


def compare(label, d, effect=''):
    """Return the Comparison "``d`` < 0" (``d``: paired differences, claimed negative)."""
    n, p_less, p_greater = one_sided(d)
    return Comparison(label, n, p_less, p_greater, effect)


def intersect(label, parts):
    """Join Comparisons that must all hold (intersection-union test; see the module doc)."""
    parts = list(parts)
    if not parts:
        return Comparison(label, 0, 1.0, 1.0)
    p_yes = max(c.p_yes for c in parts)
    p_no = min(1.0, min(c.p_no for c in parts) * len(parts))
    effect = '; '.join(c.effect for c in parts if c.effect)
    return Comparison(label, min(c.n for c in parts), p_yes, p_no, effect)


def holm(pvalues):
    """Return Holm's step-down adjusted p-values (same order; each capped at 1)."""
    p = np.asarray(pvalues, dtype=float)
    m = p.size
    if m == 0:
        return p
    order = np.argsort(p, kind='stable')
    adj = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adj[i] = running
    return adj


def decide(comparisons, alpha=ALPHA):
    """
    Holm-correct a claim's comparisons and set each one's decision (in place).

    Each direction is corrected separately at ``alpha / 2``.
    :returns: the comparisons.
    """
    if not comparisons:
        return comparisons
    level = alpha / 2
    yes = holm([c.p_yes for c in comparisons])
    no = holm([c.p_no for c in comparisons])
    for c, py, pn in zip(comparisons, yes, no):
        if py < level:
            c.decision, c.p_adj = YES, float(py)
        elif pn < level:
            c.decision, c.p_adj = NO, float(pn)
        else:
            c.decision, c.p_adj = UNDECIDED, float(min(py, pn))
    return comparisons


def slopes(us, per_seed):
    """
    Return one least-squares slope of log(value) against log(U) per seed.

    :param us: the fleet sizes (x).
    :param per_seed: ``{seed: values at us}``; seeds with a missing or non-positive
        value are left out.
    :returns: float array of slopes (the elasticity d log value / d log U).
    """
    x = np.log(np.asarray(us, dtype=float))
    out = []
    for values in per_seed.values():
        y = np.asarray(values, dtype=float)
        if y.size != x.size or not np.all(np.isfinite(y)) or np.any(y <= 0):
            continue
        out.append(np.polyfit(x, np.log(y), 1)[0])
    return np.array(out)


def fmt_p(p):
    """Format a p-value for the report (two significant digits, ``<0.0001`` below)."""
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return 'n/a'
    if p < 1e-4:
        return '<0.0001'
    return f'{p:.2g}'


def min_runs(family_size, alpha=ALPHA):
    """Return the smallest n at which a perfect separation can be decided in a family."""
    n = 1
    while 2.0 ** -n * family_size >= alpha / 2:
        n += 1
    return n

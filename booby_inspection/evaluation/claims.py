"""
The paper's claims (sections 5.2 and 6), each decided by paired tests on a sweep's runs.

Every verdict is computed from the :class:`~.aggregate.RunTable` at report time,
never written in advance, and never from two means: each claim is a family of
paired comparisons (:mod:`.claim_checks`), Holm-corrected (:mod:`.stats`), and

- ``holds``: decided *yes* in every setting the claim covers (for a "most"
  claim: in more than half);
- ``does not hold``: decided *no* somewhere and *yes* nowhere (for "most": no in
  at least half);
- ``partly``: decided yes in some settings and no in others;
- ``not decided``: some settings undecided and none against (reported as
  "not decided with n = ..."; more runs per cell would decide it);
- ``not tested``: the sweep lacks the planners, severities or fleet sizes.

Each claim has a fixed id (C1...), its paper section, its threshold in
:data:`~.claim_checks.THRESHOLDS`, the test used and the corrected p-values.
"""

from dataclasses import dataclass
import math

import numpy as np

from . import claim_checks as cc
from .stats import decide, fmt_p, NO, UNDECIDED, YES

HOLDS = 'holds'
PARTLY = 'partly'
FAILS = 'does not hold'
NOT_DECIDED = 'not decided'
UNTESTED = 'not tested'
VERDICTS = (HOLDS, PARTLY, FAILS, NOT_DECIDED, UNTESTED)
MAX_LISTED = 6  # settings listed per claim in the evidence
T = cc.THRESHOLDS


@dataclass
class ClaimResult:
    """
    One claim's verdict.

    :ivar cid: fixed id (C1...).
    :ivar where: where the paper makes it (section, figure or table).
    :ivar text: the claim, as the paper makes it (paraphrased closely).
    :ivar verdict: one of :data:`VERDICTS`.
    :ivar evidence: our numbers behind the verdict (per-setting effects and p-values).
    :ivar test: the test used.
    :ivar p: the Holm-corrected p-values that decided it (summary).
    :ivar n: paired runs per comparison, e.g. ``'10'`` or ``'2-3'``.

    """

    cid: str
    where: str
    text: str
    verdict: str
    evidence: str
    test: str = ''
    p: str = ''
    n: str = ''

    @property
    def label(self):
        """Return the verdict as printed: ``not decided with n = 2`` for an undecided one."""
        return f'{self.verdict} with n = {self.n}' if self.verdict == NOT_DECIDED else \
            self.verdict


def _listing(items):
    items = list(items)
    more = len(items) - MAX_LISTED
    return '; '.join(items[:MAX_LISTED]) + (f'; and {more} more' if more > 0 else '')


def _n_text(comparisons):
    ns = sorted({c.n for c in comparisons})
    if not ns:
        return '0'
    return str(ns[0]) if len(ns) == 1 else f'{ns[0]}-{ns[-1]}'


def judge(check):
    """Return ``(verdict, evidence, p summary, n text)`` of a :class:`~.claim_checks.Check`."""
    comps = check.comparisons
    if check.untested or not comps:
        return UNTESTED, check.untested or 'nothing to compare', '', ''
    decide(comps)
    yes = [c for c in comps if c.decision == YES]
    no = [c for c in comps if c.decision == NO]
    und = [c for c in comps if c.decision == UNDECIDED]
    k = len(comps)
    if check.mode == 'most':
        verdict = HOLDS if 2 * len(yes) > k else FAILS if 2 * len(no) >= k else NOT_DECIDED
    elif len(yes) == k:
        verdict = HOLDS
    elif yes and no:
        verdict = PARTLY
    elif no:
        verdict = FAILS
    else:
        verdict = NOT_DECIDED
    n = _n_text(comps)
    text = (f'{check.note} yes in {len(yes)}, no in {len(no)}, undecided in {len(und)} of {k} '
            f'(n = {n}).')
    shown = no + und if yes else comps
    if shown:
        text += ' ' + ('Not yes: ' if yes else '') + _listing(
            f'{c.label} {c.decision} ({c.effect}; p={fmt_p(c.p_adj)})' for c in shown)
    parts = []
    for name, group in (('yes', yes), ('no', no)):
        if group:
            parts.append(f'{name} max {fmt_p(max(c.p_adj for c in group))}')
    if und:
        parts.append(f'undecided min {fmt_p(min(c.p_adj for c in und))}')
    return verdict, text.strip(), '; '.join(parts), n


def energy_note(table):
    """
    Return how average energy relates to distance in these runs (J per m), or ''.

    In this model a UAV spends energy at a constant rate while flying at a
    constant speed, so avg_energy = k x total_distance / U; the note gives k and
    its largest relative deviation over the runs.
    """
    ks = []
    for r in table.rows:
        e, d, u = r.get('avg_energy'), r.get('total_distance'), r.get('uavs')
        if e is not None and d and u:
            ks.append(float(e) * int(u) / float(d))
    if not ks:
        return ''
    ks = np.array(ks)
    k = float(np.median(ks))
    dev = float(np.max(np.abs(ks / k - 1)))
    return (f'avg_energy = {k:.3g} J/m x total_distance / U in every run (largest deviation '
            f'{dev * 100:.2g} %): the energy claims C15-C19 restate distance claims per UAV '
            'and add no evidence beyond them.')


def _claims(table, table7_rows):
    big_u = [u for u in table.uavs if u > 2]
    s2 = T['similar']
    energy = energy_note(table)
    return [
        ('C1', '5.2.1, Fig. 12', 'Booby has the lowest mean detection time in all settings '
         '(vs ACO, OTA and random; the paper did not time PSO).',
         lambda: cc.lowest(table, 'mean_detection_time', 'booby', cc.MDT_BENCHMARKS)),
        ('C2', '5.2.1', f'Booby reduces the mean detection time by at least '
         f'{T["mdt_vs_random"] * 100:.0f} % compared with random.',
         lambda: cc.lowest(table, 'mean_detection_time', 'booby', ('random',),
                           factor=1 - T['mdt_vs_random'])),
        ('C3', '5.2.1', 'As U increases, the mean detection time of booby, OTA and random '
         'decreases.', lambda: cc.trend(table, ('booby', 'ota', 'random'),
                                        'mean_detection_time')),
        ('C4', '5.2.1', "ACO's mean detection time increases with the number of UAVs.",
         lambda: cc.trend(table, ('aco',), 'mean_detection_time', sign=1)),
        ('C5', '5.2.1', "ACO's mean detection time is worse than random's and OTA's.",
         lambda: cc.worse(table, 'mean_detection_time', 'aco', ('random', 'ota'))),
        ('C6', '5.2.2, Fig. 13', 'Booby has the lowest total travelled distance when U > 2.',
         lambda: cc.lowest(table, 'total_distance', 'booby', cc.BENCHMARKS, big_u)),
        ('C7', '5.2.2', "At U = 2 booby's total distance is similar to OTA's and ACO's "
         f'(read: within {s2 * 100:.0f} %).',
         lambda: cc.similar(table, 'total_distance', 'booby', ('ota', 'aco'), {2}, s2)),
        ('C24', '5.2.2', 'PSO had low performance (read: a longer total distance than booby, '
         'ACO and OTA).', lambda: cc.worse(table, 'total_distance', 'pso',
                                           ('booby', 'aco', 'ota'))),
        ('C8', '5.2.3, Fig. 14', 'Random has the shortest running time of the benchmarks.',
         lambda: cc.lowest(table, 'running_time', 'random', ('aco', 'pso', 'ota'))),
        ('C9', '5.2.3, Fig. 14', 'Booby solves every scenario faster than all the other '
         'algorithms.', lambda: cc.lowest(table, 'running_time', 'booby', cc.BENCHMARKS)),
        ('C10', '5.2.3, 6', 'Average speed-up of booby over random: at least 3x in simple, 3x '
         'in average, 1.2x in advanced severity.', lambda: cc.speedup(table, T['speedup'])),
        ('C11', '5.2.3', "Booby's running time does not grow exponentially with U, unlike "
         "PSO's and ACO's.", lambda: cc.exponential(table)),
        ('C12', '5.2.4, Fig. 15', 'Booby consistently has the lowest (average) maximum tour '
         'length (the paper compares with OTA and ACO).',
         lambda: cc.lowest(table, 'max_tour_length', 'booby', ('ota', 'aco'))),
        ('C13', '5.2.4, Table 7', 'Booby reduces the maximum tour length by more than '
         f'{T["table7_shorter"] * 100:.0f} % vs OTA in most scenarios.',
         lambda: _table7_length(table, table7_rows)),
        ('C14', '5.2.4, Table 7', 'Booby is faster than OTA in all cases.',
         lambda: cc.lowest(table, 'running_time', 'booby', ('ota',))),
        ('C25', '5.2.5', 'PSO and random have lower (average) maximum tour lengths when more '
         'UAVs are added.', lambda: cc.trend(table, ('pso', 'random'), 'max_tour_length')),
        ('C15', '5.2.5, Fig. 16', 'Average consumed energy decreases with U for PSO and '
         'random.', lambda: _energy(cc.trend(table, ('pso', 'random'), 'avg_energy'), energy)),
        ('C16', '5.2.5', 'That decrease is not seen for OTA and ACO (read: their average '
         'energy rises with U).',
         lambda: _energy(cc.trend(table, ('ota', 'aco'), 'avg_energy', sign=1), energy)),
        ('C17', '5.2.5', 'Booby is more scalable in energy (read: its average energy falls '
         "relative to OTA's and ACO's as U grows).",
         lambda: _energy(cc.trend(table, ('booby',), 'avg_energy',
                                  relative_to=cc.present(table, ('ota', 'aco'))), energy)),
        ('C18', '5.2.5', "At U = 2, 4, 6 booby's average energy is comparable to OTA's and "
         f"ACO's (within {s2 * 100:.0f} %).",
         lambda: _energy(cc.similar(table, 'avg_energy', 'booby', ('ota', 'aco'), {2, 4, 6},
                                    s2), energy)),
        ('C19', '6', 'Booby uses less energy than the benchmarks (lowest average energy).',
         lambda: _energy(cc.lowest(table, 'avg_energy', 'booby', cc.BENCHMARKS), energy)),
        ('C20', '6', f'Simple severity: {T["enh_simple"] * 100:.0f} % better mean detection '
         'time than all benchmarks (read: vs each, mean over U).',
         lambda: cc.enhancement(table, 'simple', T['enh_simple'])),
        ('C21', '6', f'Advanced severity: {T["enh_advanced"] * 100:.0f} % better mean '
         'detection time than all benchmarks (read: vs each, mean over U).',
         lambda: cc.enhancement(table, 'advanced', T['enh_advanced'])),
        ('C22', '6', "Booby's mean detection time decreases as UAVs are added.",
         lambda: cc.trend(table, ('booby',), 'mean_detection_time')),
        ('C23', '6', 'Booby outperforms all the benchmarks significantly as the number of UAVs '
         'grows (read: at the largest U, lowest in each metric).',
         lambda: cc.at_max_u(table, ('mean_detection_time', 'total_distance', 'max_tour_length',
                                     'running_time', 'avg_energy'))),
    ]


def _energy(check, note):
    if note:
        check.note = (check.note + ' ' + note).strip()
    return check


def _table7_length(table, rows):
    check = cc.lowest(table, 'max_tour_length', 'booby', ('ota',),
                      factor=1 - T['table7_shorter'], mode='most')
    if rows:
        pct = [r['pct_diff_length'] for r in rows if not math.isnan(r['pct_diff_length'])]
        if pct:
            check.note += (f' Mean % diff ranges {min(pct):+.1f} to {max(pct):+.1f} (paper: '
                           '-38.0 to +23.4, booby longer only at U=2).')
    return check


def evaluate_claims(table, table7_rows):
    """
    Decide every claim of the paper's sections 5.2 and 6 on ``table``.

    :param table: a :class:`~.aggregate.RunTable`.
    :param table7_rows: rows of :func:`~.aggregate.table7` (for the descriptive ranges).
    :returns: a list of :class:`ClaimResult`, in the paper's order.
    """
    out = []
    for cid, where, text, make in _claims(table, table7_rows):
        check = make()
        verdict, evidence, p, n = judge(check)
        out.append(ClaimResult(cid=cid, where=where, text=text, verdict=verdict,
                               evidence=evidence, test=check.test if n else '', p=p, n=n))
    return out

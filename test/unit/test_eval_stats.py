"""Paired tests behind the claims: Wilcoxon, Holm, intersection-union, trends, TOST."""

from booby_inspection.evaluation.aggregate import RunTable
from booby_inspection.evaluation.claims import evaluate_claims
from booby_inspection.evaluation.stats import (compare, decide, holm, intersect, min_runs,
                                               NO, one_sided, UNDECIDED, YES)
import numpy as np
import pytest


def test_exact_one_sided_wilcoxon_and_the_floor_of_small_n():
    n, less, greater = one_sided(-np.arange(1.0, 11.0))
    assert n == 10 and less == pytest.approx(2.0 ** -10) and greater == pytest.approx(1.0)
    assert one_sided([0.0, 0.0]) == (2, 1.0, 1.0)            # no difference: no evidence
    assert one_sided([-1.0, -2.0])[1] == pytest.approx(0.25)  # n = 2 can never go below 1/4
    assert min_runs(9) == 9 and min_runs(1) == 6


def test_holm_step_down():
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([0.5, 0.001]) == pytest.approx([0.5, 0.002])


def test_decide_corrects_the_family_and_both_directions():
    down = -np.arange(1.0, 11.0)
    family = [compare(f's{i}', down) for i in range(9)] + [compare('up', -down)]
    decide(family)
    assert [c.decision for c in family] == [YES] * 9 + [NO]
    # The same perfect separation in a family of 30 is no longer enough with n = 10.
    big = decide([compare(f's{i}', down) for i in range(30)])
    assert {c.decision for c in big} == {UNDECIDED}


def test_intersection_needs_every_rival():
    good = compare('a', -np.arange(1.0, 11.0))
    bad = compare('b', np.arange(1.0, 11.0))
    joined = intersect('both', [good, bad])
    assert joined.p_yes == pytest.approx(1.0) and joined.p_no == pytest.approx(2 * 2.0 ** -10)


def _rec(planner, uavs, seed, energy_per_uav, severity='simple'):
    dist = energy_per_uav * uavs / 5.8
    metrics = {'mean_detection_time': 10.0, 'total_distance': dist,
               'max_tour_length': dist / uavs, 'running_time': 0.1, 'avg_energy': energy_per_uav,
               'makespan': 1.0, 'wall_time': 1.0, 'defects_found': 1, 'defects_total': 1,
               'battery_swaps': 0}
    return {'key': f'{planner}_{uavs}_{seed}', 'planner': planner, 'uavs': uavs,
            'severity': severity, 'run': seed, 'seed': seed, 'metrics': metrics}


def test_c17_reads_scalability_relative_to_the_others():
    # Every planner's energy falls with U, booby's more slowly than OTA's and ACO's:
    # booby/rival rises from U = 2 to 16, so booby is not "more scalable".
    recs = []
    for s in range(1, 11):
        wobble = 1 + 0.01 * s
        for u in (2, 8, 16):
            recs.append(_rec('booby', u, s, 1000 * wobble / u ** 0.5))
            recs.append(_rec('ota', u, s, 900 * wobble / u))
            recs.append(_rec('aco', u, s, 880 * wobble / u))
    claims = {c.cid: c for c in evaluate_claims(RunTable.from_records(recs), [])}
    assert claims['C17'].verdict == 'does not hold'
    # C18 says which fleet sizes it lacks.
    assert 'U = 4, 6 not swept' in claims['C18'].evidence

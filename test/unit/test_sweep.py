"""The evaluation sweep: profiles, parallel runs, resume, Dask, figures, Table 7, claims."""

import csv
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from booby_inspection.cli import main
from booby_inspection.core.errors import ConfigError
from booby_inspection.evaluation.aggregate import RunTable
from booby_inspection.evaluation.claims import evaluate_claims, VERDICTS
from booby_inspection.evaluation.figures import FIGURES, metric_figure
from booby_inspection.evaluation.profiles import load_profile, profile_from_dict
from booby_inspection.evaluation.report import build_report
from booby_inspection.evaluation.store import RunStore
from booby_inspection.evaluation.sweep import run_sweep
import pytest
import yaml

PLANNERS = ['booby', 'aco', 'pso', 'ota', 'random']
# Small map, 2 runs, short ACO/PSO searches: 40 missions of about 0.05 s each.
TINY = {
    'planners': PLANNERS,
    'uavs': [2, 4],
    'severities': ['simple', 'average'],
    'runs': 2,
    'base_seed': 7,
    'map': str(Path(__file__).resolve().parents[2] / 'maps' / 'small_floor.yaml'),
    'params': {'aco': {'max_iterations': 15, 'patience': 4},
               'pso': {'max_iterations': 15, 'patience': 4}},
}
N_TINY = 5 * 2 * 2 * 2
# Columns that are measured clocks, not outcomes of the seeded mission.
CLOCKS = {'running_time', 'running_wall_time', 'wall_time', 'warmup_time', 'warmup_cpu_time',
          'mission_cpu_time'}


def tiny_profile(**changes):
    """Return the TINY Profile with some keys changed."""
    return profile_from_dict(dict(TINY, **changes), name='tiny')


def write_profile(path, **changes):
    """Write the TINY profile YAML (with changes) to ``path``; return its path as str."""
    path.write_text(yaml.safe_dump(dict(TINY, **changes)))
    return str(path)


def read_csv(path):
    """Return the rows of a CSV file as dicts."""
    with open(path, newline='', encoding='utf-8') as f:
        return list(csv.DictReader(f))


def outcome_rows(folder):
    """Return runs.csv of ``folder`` without the clock columns, for exact comparison."""
    return [{k: v for k, v in row.items() if k not in CLOCKS}
            for row in read_csv(os.path.join(folder, 'runs.csv'))]


@pytest.fixture(scope='module')
def reference(tmp_path_factory):
    """Run the TINY sweep once, uninterrupted, on 2 local processes; return its folder."""
    folder = tmp_path_factory.mktemp('reference')
    outcome = run_sweep(tiny_profile(), folder, jobs=2, progress=False)
    assert outcome.done == N_TINY and not outcome.failed
    build_report(folder)
    return str(folder)


# -- profiles -----------------------------------------------------------------

def test_bundled_profiles_are_the_paper_grid_and_a_quick_subset():
    paper = load_profile('paper')
    assert paper.planners == PLANNERS
    assert paper.uavs == [2, 4, 6, 8, 10, 12, 14, 16]
    assert paper.severities == ['simple', 'average', 'advanced'] and paper.runs == 30
    tasks = paper.tasks()
    assert len(tasks) == 5 * 8 * 3 * 30 == len({t.key for t in tasks})
    assert {t.seed for t in tasks if t.run == 4} == {paper.base_seed + 4}
    quick = load_profile('quick')
    assert set(quick.planners) == set(PLANNERS) and set(quick.severities) == set(
        paper.severities)
    # Same seeds: every quick run is a run of the paper grid.
    assert {(t.key, t.seed) for t in quick.tasks()} <= {(t.key, t.seed) for t in tasks}


@pytest.mark.parametrize('changes,message', [
    ({'planners': ['booby', 'nope']}, 'unknown planner'),
    ({'colour': 'red'}, 'unknown key'),
    ({'runs': 0}, 'runs must be'),
    ({'uavs': [2, 2]}, 'distinct'),
])
def test_bad_profiles_are_rejected(changes, message):
    with pytest.raises(ConfigError, match=message):
        tiny_profile(**changes)


@pytest.mark.parametrize('argv,message', [
    (['--profile', 'nonesuch'], 'unknown sweep profile'),
    (['--map', 'maps/tiny_floor.yaml'], 'needs 180 defects'),  # checked before any run
    (['--map', 'maps/nowhere.yaml'], 'not found'),
    (['--jobs', '0'], '--jobs must be'),
])
def test_cli_bad_input_is_one_line_exit_2(tmp_path, capsys, argv, message):
    profile = write_profile(tmp_path / 'tiny.yaml')
    out = tmp_path / 'sweep'
    assert main(['sweep', '--profile', profile, '--out', str(out), '--no-progress'] + argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


# -- the pipeline -------------------------------------------------------------

def test_cli_sweep_end_to_end(tmp_path, capsys, repo_root, monkeypatch, reference):
    monkeypatch.chdir(repo_root)
    out = tmp_path / 'sweep'
    rc = main(['sweep', '--profile', write_profile(tmp_path / 'tiny.yaml'), '--jobs', '2',
               '--out', str(out), '--no-progress'])
    assert rc == 0
    text = capsys.readouterr().out
    assert f'{N_TINY} run(s) flown, 0 already stored' in text and 'C1 ' in text
    assert len(os.listdir(out / 'runs')) == N_TINY
    rows = read_csv(out / 'runs.csv')
    assert len(rows) == N_TINY and len({r['key'] for r in rows}) == N_TINY
    assert {'planner', 'uavs', 'severity', 'seed', 'run', 'mean_detection_time',
            'total_distance', 'max_tour_length', 'running_time', 'avg_energy',
            'ratio_total_distance', 'makespan', 'wall_time'} <= set(rows[0])
    assert {(r['run'], r['seed']) for r in rows} == {('0', '7'), ('1', '8')}
    assert all(int(r['defects_found']) == int(r['defects_total']) > 0 for r in rows)
    for name in ('summary.csv', 'table7.csv', 'table7.md', 'report.md') + tuple(
            f[0] for f in FIGURES):
        assert (out / name).stat().st_size > 200, name
    # Seeded missions: a second sweep gives the same outcomes (clocks aside).
    assert outcome_rows(out) == outcome_rows(reference)
    # A rerun flies nothing.
    assert main(['sweep', '--profile', str(tmp_path / 'tiny.yaml'), '--out', str(out),
                 '--no-progress', '--no-report']) == 0
    assert f'0 run(s) flown, {N_TINY} already stored' in capsys.readouterr().out


def test_figures_show_every_planner_random_apart_no_band_with_two_runs(reference):
    import matplotlib.pyplot as plt
    table = RunTable.from_records(RunStore(reference).records())
    for _, metric, label in FIGURES:
        fig = metric_figure(table, metric, label)
        axes = fig.axes
        assert len(axes) == 4                      # 2 severities x (main, random's own)
        main, own = axes[:2], axes[2:]
        for ax, severity in zip(main, ['simple', 'average']):
            assert ax.get_yscale() == 'log' and ax.yaxis.get_transform().base == 2
            assert severity in ax.get_title()
            assert [line.get_label() for line in ax.get_lines()] == PLANNERS[:-1]
        for ax in own:
            assert getattr(ax, 'own_panel', False)
            assert [line.get_label() for line in ax.get_lines()] == ['random']
        for ax in axes:
            assert len(ax.collections) == 0        # n = 2: no confidence band
            for line in ax.get_lines():
                assert list(line.get_xdata()) == [2, 4]
        styles = {(line.get_marker(), line.get_linestyle())
                  for ax in main for line in ax.get_lines()}
        assert len(styles) == len(PLANNERS) - 1    # no two planners drawn alike
        assert 'n = 2' in fig._suptitle.get_text()
        plt.close(fig)


def test_figures_shade_bands_once_n_allows():
    import matplotlib.pyplot as plt
    recs = [_record(p, u, s, 10.0 * s, 100.0 * s, 0.1) for p in ('booby', 'ota')
            for u in (2, 4) for s in range(1, 7)]
    fig = metric_figure(RunTable.from_records(recs), 'total_distance', 'm')
    assert [len(ax.collections) for ax in fig.axes] == [2]
    assert 'n = 6' in fig._suptitle.get_text()
    plt.close(fig)


def test_report_has_a_computed_verdict_per_claim_and_table7(reference):
    text = open(os.path.join(reference, 'report.md'), encoding='utf-8').read()
    table = RunTable.from_records(RunStore(reference).records())
    claims = evaluate_claims(table, [])
    assert len(claims) >= 20
    for claim in claims:
        assert claim.verdict in VERDICTS
        assert f'| {claim.cid} | {claim.where} |' in text
        assert f'**{claim.label}**' in text
        if claim.verdict != 'not tested':     # the test and its p-values are printed
            assert claim.test and claim.p and f'| {claim.p} |' in text
    rows = [line for line in text.splitlines() if line.startswith('| C')]
    assert len(rows) == len(claims)
    assert len({c.cid for c in claims}) == len(claims)
    # Two runs per cell can never decide a claim: the report says so.
    assert all(c.verdict in ('not decided', 'not tested') for c in claims)
    assert 'not decided with n = 2' in text and 'provisional' in text
    assert '59 %' in text and 'Table 7' in text and 'fig12_mean_detection_time.png' in text
    t7 = read_csv(os.path.join(reference, 'table7.csv'))
    assert [(r['severity'], r['uavs']) for r in t7] == [
        ('simple', '2'), ('simple', '4'), ('average', '2'), ('average', '4')]
    for r in t7:
        pct = (float(r['booby_max_tour_length']) - float(r['ota_max_tour_length'])) / float(
            r['ota_max_tour_length']) * 100
        assert float(r['pct_diff_length']) == pytest.approx(pct)
        assert float(r['time_ratio']) == pytest.approx(
            float(r['ota_running_time']) / float(r['booby_running_time']))
    # Severity "advanced" was not swept: its claim is "not tested", not guessed.
    advanced = [c for c in claims if c.text.startswith('Advanced severity')]
    assert advanced and advanced[0].verdict == 'not tested'


def _record(planner, uavs, seed, mdt, dist, run_time):
    metrics = {'mean_detection_time': mdt, 'total_distance': dist,
               'max_tour_length': dist / uavs, 'running_time': run_time,
               'avg_energy': dist * 5.8 / uavs, 'makespan': dist / uavs, 'wall_time': 1.0,
               'defects_found': 30, 'defects_total': 30, 'battery_swaps': 0}
    return {'key': f'{planner}{uavs}_{seed}', 'planner': planner, 'uavs': uavs,
            'severity': 'simple', 'run': seed, 'seed': seed, 'metrics': metrics}


def _by_cid(records):
    return {c.cid: c for c in evaluate_claims(RunTable.from_records(records), [])}


def test_verdicts_follow_paired_tests_not_means():
    seeds = range(1, 11)
    noise = {s: 1 + 0.01 * s for s in seeds}    # per-seed scenario difficulty, shared

    def sweep(booby_mdt, n_seeds=10, booby_time=0.01):
        out = []
        for s in list(seeds)[:n_seeds]:
            for u in (2, 4):
                out.append(_record('booby', u, s, booby_mdt * noise[s] / u, 100, booby_time))
                out.append(_record('random', u, s, 100 * noise[s] / u, 900, 0.1))
        return out

    fast, slow = _by_cid(sweep(10)), _by_cid(sweep(1000, booby_time=1.0))
    assert fast['C1'].verdict == 'holds' and slow['C1'].verdict == 'does not hold'
    assert fast['C9'].verdict == 'holds' and slow['C9'].verdict == 'does not hold'
    assert fast['C22'].verdict == 'holds'        # booby's detection time falls with U
    assert 'p' in fast['C1'].p or fast['C1'].p   # a p-value is reported
    # The same effect on 2 seeds decides nothing (2^-2 > 0.025).
    two = _by_cid(sweep(10, n_seeds=2))
    assert two['C1'].verdict == 'not decided' and two['C1'].label == 'not decided with n = 2'
    # Means apart but seeds disagreeing: booby wins on 5 seeds by far, loses on 5: undecided.
    mixed = []
    for s in seeds:
        for u in (2, 4):
            mixed.append(_record('booby', u, s, (1 if s % 2 else 300) / u, 100, 0.01))
            mixed.append(_record('random', u, s, 100 / u, 900, 0.1))
    assert _by_cid(mixed)['C1'].verdict == 'not decided'


def test_c21_needs_every_benchmark_not_the_mean_over_them():
    recs = []
    for s in range(1, 13):
        for u in (2, 4):
            for planner, mdt in (('booby', 50), ('random', 2000), ('aco', 45), ('ota', 60)):
                rec = _record(planner, u, s, mdt * (1 + 0.02 * s) / u, 100, 0.1)
                rec['severity'] = 'advanced'
                recs.append(rec)
    c21 = _by_cid(recs)['C21']
    # 97 % better than random carries the mean over benchmarks past 13 %, but booby is
    # worse than ACO and only 17 % better than OTA: the claim does not hold.
    assert c21.verdict in ('does not hold', 'partly')
    assert 'vs aco no' in c21.evidence


def test_energy_is_stated_as_a_function_of_distance():
    recs = [_record(p, u, s, 10.0, 100.0 * u, 0.1) for p in ('booby', 'ota')
            for u in (2, 4) for s in (1, 2)]
    c15 = _by_cid(recs)['C19']
    assert '5.8 J/m x total_distance / U' in c15.evidence


# -- resume -------------------------------------------------------------------

def test_interrupted_sweep_resumes_without_loss_or_duplicates(tmp_path, repo_root,
                                                              monkeypatch, reference):
    monkeypatch.chdir(repo_root)
    out = tmp_path / 'sweep'
    profile = tiny_profile()
    # 1. A partial sweep, as if stopped after 7 runs.
    first = run_sweep(profile, out, jobs=2, progress=False, limit=7)
    assert first.done == 7 and len(RunStore(out).done_keys()) == 7
    # 2. Interrupted mid-way: Ctrl-C while storing the 6th run of the second sweep.
    real_put = RunStore.put
    calls = []

    def flaky_put(self, record, result=None):
        calls.append(record['key'])
        if len(calls) == 6:
            raise KeyboardInterrupt
        real_put(self, record, result)

    monkeypatch.setattr(RunStore, 'put', flaky_put)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(profile, out, jobs=2, progress=False)
    monkeypatch.setattr(RunStore, 'put', real_put)
    assert len(RunStore(out).done_keys()) == 7 + 5
    # 3. A writer killed mid-write leaves a temporary file behind, never a record.
    (out / 'runs' / '.booby_U02_simple_r000.json.999.tmp').write_text('{"key": "boo')
    # 4. The rerun flies exactly the missing runs.
    last = run_sweep(profile, out, jobs=2, progress=False)
    assert (last.skipped, last.done, last.failed) == (12, N_TINY - 12, {})
    names = os.listdir(out / 'runs')
    assert len(names) == N_TINY and not [n for n in names if n.endswith('.tmp')]
    build_report(out, figures=False)
    assert outcome_rows(out) == outcome_rows(reference)


def test_a_folder_of_other_settings_is_refused_and_a_larger_grid_extends(tmp_path, repo_root,
                                                                         monkeypatch):
    monkeypatch.chdir(repo_root)
    small = tiny_profile(planners=['ota'], runs=1)
    assert run_sweep(small, tmp_path, jobs=1, progress=False).done == 4
    grown = tiny_profile(planners=['ota'], runs=2)
    outcome = run_sweep(grown, tmp_path, jobs=1, progress=False)
    assert (outcome.skipped, outcome.done) == (4, 4)
    other = tiny_profile(planners=['ota'], params={'battery_reserve': 10.0})
    with pytest.raises(ConfigError, match='other settings'):
        run_sweep(other, tmp_path, jobs=1, progress=False)


def test_a_folder_of_another_code_version_is_refused_unless_asked(tmp_path, repo_root,
                                                                  monkeypatch):
    from booby_inspection.evaluation import runner
    monkeypatch.chdir(repo_root)
    small = tiny_profile(planners=['ota'], runs=1)
    assert run_sweep(small, tmp_path, jobs=1, progress=False).done == 4
    codes = {r['code'] for r in RunStore(tmp_path).records()}
    assert codes == {runner.code_version()['digest']}
    other = dict(runner.code_version(), digest='0123456789abcdef', describe='v0-test')
    monkeypatch.setattr(runner, 'code_version', lambda: other)
    grown = tiny_profile(planners=['ota'], runs=2)
    with pytest.raises(ConfigError, match='another code version'):
        run_sweep(grown, tmp_path, jobs=1, progress=False)
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(1) as pool:   # in-process workers see the patched version
        outcome = run_sweep(grown, tmp_path, progress=False, executor=pool, allow_mixed=True)
    assert outcome.done == 4 and not outcome.failed
    manifest = RunStore(tmp_path).read_manifest()
    assert [c['digest'] for c in manifest['codes']] == [codes.pop(), '0123456789abcdef']


def test_a_bundled_profile_name_wins_over_a_folder_of_that_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    os.mkdir('quick')                       # the natural --out of --profile quick
    assert load_profile('quick').name == 'quick'
    assert load_profile('quick').runs == load_profile(
        os.path.join(os.path.dirname(load_profile('paper').path), 'quick.yaml')).runs


def test_records_time_the_planner_on_the_cpu_after_a_warm_up(reference):
    rows = read_csv(os.path.join(reference, 'runs.csv'))
    for r in rows:
        cpu, wall = float(r['running_time']), float(r['running_wall_time'])
        assert 0 < cpu and 0 < wall
    # One warm-up per planner and worker process (2 workers): the other runs had none.
    for planner in PLANNERS:
        warm = [r for r in rows if r['planner'] == planner and float(r['warmup_time']) > 0]
        assert 1 <= len(warm) <= 2


def test_a_failed_run_is_reported_not_stored_and_retried(tmp_path, monkeypatch):
    from concurrent.futures import ThreadPoolExecutor

    from booby_inspection.evaluation import runner

    real_run_one = runner.run_one

    def broken_ota(planner, **kwargs):
        if planner == 'ota':
            raise RuntimeError('planner crashed')
        return real_run_one(planner, **kwargs)

    profile = tiny_profile(planners=['booby', 'ota'], runs=1)
    monkeypatch.setattr(runner, 'run_one', broken_ota)
    with ThreadPoolExecutor(2) as pool:  # in-process, so the patch applies
        outcome = run_sweep(profile, tmp_path, executor=pool, progress=False)
    assert outcome.done == 4 and sorted(outcome.failed) == [
        'ota_U02_average_r000', 'ota_U02_simple_r000', 'ota_U04_average_r000',
        'ota_U04_simple_r000']
    assert 'planner crashed' in outcome.failed['ota_U02_simple_r000']
    assert all(k.startswith('booby') for k in RunStore(tmp_path).done_keys())
    monkeypatch.setattr(runner, 'run_one', real_run_one)
    again = run_sweep(profile, tmp_path, jobs=1, progress=False)
    assert (again.skipped, again.done, again.failed) == (4, 4, {})


def test_sigkilled_sweep_process_keeps_every_finished_run(tmp_path, repo_root):
    profile = write_profile(tmp_path / 'kill.yaml', planners=['booby', 'ota', 'random'],
                            runs=8)
    total = 3 * 2 * 2 * 8
    out = tmp_path / 'sweep'
    argv = [sys.executable, '-m', 'booby_inspection.cli', 'sweep', '--profile', profile,
            '--out', str(out), '--jobs', '2', '--no-progress', '--no-report']
    proc = subprocess.Popen(argv, cwd=repo_root, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            runs = out / 'runs'
            if runs.is_dir() and len(os.listdir(runs)) >= 10:
                break
            time.sleep(0.01)
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its worker processes
    finally:
        proc.wait(timeout=30)
    survivors = [n for n in os.listdir(out / 'runs') if n.endswith('.json')]
    assert 0 < len(survivors) < total, 'the kill should land mid-sweep'
    for name in survivors:  # every stored run is complete
        record = json.loads((out / 'runs' / name).read_text())
        assert record['key'] + '.json' == name
    proc = subprocess.run(argv, cwd=repo_root, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert f'{len(survivors)} already stored' in proc.stdout
    assert len(RunStore(out).records()) == total
    assert not [n for n in os.listdir(out / 'runs') if not n.endswith('.json')]


# -- Dask ---------------------------------------------------------------------

def test_dask_scheduler_path_gives_the_same_runs(tmp_path, capsys, repo_root, monkeypatch,
                                                 reference):
    distributed = pytest.importorskip('distributed')
    monkeypatch.chdir(repo_root)
    profile = write_profile(tmp_path / 'tiny.yaml')
    out = tmp_path / 'sweep'
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        rc = main(['sweep', '--profile', profile, '--out', str(out), '--no-progress',
                   '--scheduler', cluster.scheduler_address])
    assert rc == 0
    text = capsys.readouterr().out
    assert 'Dask scheduler' in text and f'{N_TINY} run(s) flown' in text
    assert outcome_rows(out) == outcome_rows(reference)

"""Progress on stderr for long work: ``run`` and ``mission`` (cells inspected of N, elapsed)."""

from booby_inspection import cli, progress
from booby_inspection.nodes.world_display import progress_line


def _run(tmp_path, *extra):
    return cli.main(['run', '--map', 'maps/tiny_floor.yaml', '--severity', 'simple',
                     '--uavs', '2', '--no-plot', '--out', str(tmp_path)] + list(extra))


def test_run_shows_cells_of_n_when_asked(tmp_path, capsys, monkeypatch, repo_root):
    monkeypatch.chdir(repo_root)
    monkeypatch.setattr(progress, 'DELAY_S', 0.0)
    assert _run(tmp_path, '--progress') == 0
    err = capsys.readouterr().err
    assert 'run booby: 41 of 41 cells inspected' in err and 'elapsed' in err


def test_run_is_quiet_when_not_a_terminal_or_short(tmp_path, capsys, monkeypatch, repo_root):
    monkeypatch.chdir(repo_root)
    monkeypatch.setattr(progress, 'DELAY_S', 0.0)
    assert _run(tmp_path) == 0                      # stderr is not a terminal here
    assert capsys.readouterr().err == ''
    monkeypatch.setattr(progress, 'DELAY_S', 60.0)
    assert _run(tmp_path, '--progress') == 0        # asked, but done within the delay
    assert capsys.readouterr().err == ''


def test_mission_follows_the_world_log(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(progress, 'DELAY_S', 0.0)
    log = tmp_path / 'world.log'
    follower = progress.LogProgress(log, progress.CellProgress('mission'), period=0.0)
    follower.poll()                                 # no log yet: nothing
    log.write_text(f'[INFO] [world]: {progress_line(10, 195, 3.0)}\n[INFO] [wor')
    follower.poll()
    with log.open('a') as f:
        f.write(f'ld]: {progress_line(150, 195, 40.0)}\n')
    follower.poll()
    assert follower.bar.bar.n == 150 and follower.bar.bar.total == 195
    follower.bar.close()
    err = capsys.readouterr().err
    assert 'of 195 cells inspected' in err

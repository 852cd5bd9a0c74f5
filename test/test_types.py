"""mypy, strict, on the typed modules listed in setup.cfg's ``[mypy]`` section."""

import configparser
import os

import pytest

mypy_api = pytest.importorskip('mypy.api', reason='mypy is not installed (pip install -e .[test])')


def typed_modules(repo_root):
    """Return the files setup.cfg's ``[mypy]`` section lists (the strictly typed modules)."""
    config = configparser.ConfigParser()
    config.read(os.path.join(repo_root, 'setup.cfg'))
    return [f.strip() for f in config['mypy']['files'].split(',') if f.strip()]


@pytest.mark.linter
def test_typed_modules_exist(repo_root):
    files = typed_modules(repo_root)
    assert files, 'setup.cfg [mypy] lists no files'
    missing = [f for f in files if not os.path.isfile(os.path.join(repo_root, f))]
    assert not missing, f'setup.cfg [mypy] lists files that do not exist: {missing}'


@pytest.mark.linter
def test_mypy(repo_root, monkeypatch):
    """Every function of the typed modules is annotated, and mypy finds no error in them."""
    monkeypatch.chdir(repo_root)       # setup.cfg's files and cache_dir are relative to it
    stdout, stderr, status = mypy_api.run(['--config-file', 'setup.cfg'])
    assert status == 0, f'mypy (setup.cfg [mypy]) found errors:\n{stdout}{stderr}'

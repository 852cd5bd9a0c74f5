"""mypy, strict, on the typed modules listed in setup.cfg's ``[mypy]`` section."""

import configparser
import os

from booby_inspection.core.config import MissionConfig
from booby_inspection.core.replica import MissionReplica, ReplicaError
from maps_for_tests import line_map
import pytest


# The options that make the check strict (setup.cfg [mypy] must keep every one of them on).
STRICT = ('disallow_untyped_defs', 'disallow_incomplete_defs', 'check_untyped_defs',
          'warn_return_any', 'no_implicit_optional', 'warn_unused_ignores')


def mypy_section(repo_root):
    """Return setup.cfg's ``[mypy]`` section."""
    config = configparser.ConfigParser()
    config.read(os.path.join(repo_root, 'setup.cfg'))
    return config['mypy']


def typed_modules(repo_root):
    """Return the files setup.cfg's ``[mypy]`` section lists (the strictly typed modules)."""
    return [f.strip() for f in mypy_section(repo_root)['files'].split(',') if f.strip()]


@pytest.mark.linter
def test_typed_modules_exist(repo_root):
    files = typed_modules(repo_root)
    assert files, 'setup.cfg [mypy] lists no files'
    missing = [f for f in files if not os.path.isfile(os.path.join(repo_root, f))]
    assert not missing, f'setup.cfg [mypy] lists files that do not exist: {missing}'


@pytest.mark.linter
def test_mypy_configuration_is_strict(repo_root):
    section = mypy_section(repo_root)
    weak = [flag for flag in STRICT if section.get(flag, 'False').strip() != 'True']
    assert not weak, f'setup.cfg [mypy] must set {", ".join(weak)} = True'


@pytest.mark.linter
def test_mypy(repo_root, monkeypatch):
    """Every function of the typed modules is annotated, and mypy finds no error in them."""
    mypy_api = pytest.importorskip('mypy.api',
                                   reason='mypy is not installed (pip install -e .[test])')
    monkeypatch.chdir(repo_root)       # setup.cfg's files and cache_dir are relative to it
    stdout, stderr, status = mypy_api.run(['--config-file', 'setup.cfg'])
    assert status == 0, f'mypy (setup.cfg [mypy]) found errors:\n{stdout}{stderr}'


# -- what mypy found: calls that raised AttributeError on None instead of the documented error

def test_a_replica_without_planner_refuses_to_decide_with_replica_error():
    pipe_map, depot = line_map(2)
    replica = MissionReplica(pipe_map, MissionConfig(uavs=2, seed=2, depot=depot), 2,
                             deciders=[0])       # no zoning, no plan: nobody to decide
    replica.apply({'seq': 0, 'kind': 'turn', 'uav': 0, 't': 0.0, 'arrival': None})
    with pytest.raises(ReplicaError, match='no planner'):
        replica.decide(0)
    with pytest.raises(ReplicaError, match='no planner'):
        replica.status(0)
    with pytest.raises(ReplicaError, match='no planner'):
        replica.mode(0)


def test_a_replica_without_record_refuses_a_result_with_replica_error():
    pipe_map, depot = line_map(2)
    replica = MissionReplica(pipe_map, MissionConfig(uavs=2, seed=2, depot=depot), 2)
    with pytest.raises(ReplicaError, match='no record'):
        replica.result('booby')

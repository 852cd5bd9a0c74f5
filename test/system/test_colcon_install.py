"""
``colcon build`` the package and find every executable the way ``ros2 run`` does.

``ros2 run booby_inspection <exe>`` looks the package up in the ament index
(``<prefix>/share/ament_index/resource_index/packages/booby_inspection`` on
AMENT_PREFIX_PATH) and runs the executable file ``<prefix>/lib/booby_inspection/<exe>``.
The executables are setup.py's CONSOLE_SCRIPTS (parsed here, so adding an entry
there is enough for it to be checked); config/ and maps/ must be installed under
``<prefix>/share/booby_inspection/``.
"""

import ast
import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

PACKAGE = 'booby_inspection'
INTERFACES = 'booby_interfaces'
REPO_ROOT = Path(__file__).resolve().parents[2]
DATA_FOLDERS = ('config', 'maps')
LAYOUTS = ('isolated', 'merged')
# Top-level entries of the source tree that are not part of the package source.
NOT_SOURCE = {'build', 'install', 'log', 'results'}
HELP_TIMEOUT = 30


def console_scripts():
    """Return the executable names listed in setup.py's CONSOLE_SCRIPTS."""
    tree = ast.parse((REPO_ROOT / 'setup.py').read_text(encoding='utf-8'))
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == 'CONSOLE_SCRIPTS' for t in node.targets):
            return [entry.split('=')[0].strip() for entry in ast.literal_eval(node.value)]
    raise AssertionError('setup.py has no CONSOLE_SCRIPTS = [...] list')


def data_files():
    """Return the files of config/ and maps/ (relative paths), as setup.py's glob sees them."""
    found = []
    for folder in DATA_FOLDERS:
        for dirpath, dirnames, filenames in os.walk(REPO_ROOT / folder):
            dirnames[:] = [d for d in dirnames if not d.startswith('.')]
            for name in filenames:
                if not name.startswith('.'):
                    found.append(Path(dirpath, name).relative_to(REPO_ROOT))
    return sorted(found)


def _ignore(directory, names):
    """Leave out of the copy what is not package source (venvs, builds, caches)."""
    skip = {n for n in names if n.startswith('.') or n == '__pycache__' or
            n.endswith('.egg-info') or n.endswith('.pyc')}
    if Path(directory).resolve() == REPO_ROOT:
        skip |= NOT_SOURCE & set(names)
    return skip


def _colcon_command():
    try:
        import colcon_core  # noqa: F401
        return [sys.executable, '-m', 'colcon']
    except ImportError:
        beside = Path(sys.executable).with_name('colcon')
        found = str(beside) if beside.exists() else shutil.which('colcon')
        if not found:
            pytest.skip('colcon is not installed (pip install colcon-core colcon-ros)')
        return [found]


def _install_env(install_base):
    """Return os.environ after sourcing the workspace's local_setup.sh (as a user would)."""
    proc = subprocess.run(
        ['sh', '-c', '. "$1" && env -0', 'sh', str(install_base / 'local_setup.sh')],
        capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, f'sourcing local_setup.sh failed:\n{proc.stdout}{proc.stderr}'
    env = dict(item.split('=', 1) for item in proc.stdout.split('\0') if '=' in item)
    return env


def _interfaces_env():
    """Return the environment for building booby_interfaces, or skip without cmake."""
    if shutil.which('cmake') is None:
        pytest.skip('cmake is not installed (needed to build booby_interfaces)')
    env = dict(os.environ)
    for var in ('AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH'):   # /opt/ros/jazzy sourced, or
        env.setdefault(var, sys.prefix)                      # the venv of the ROS wheels
    env['PATH'] = os.pathsep.join([str(Path(sys.executable).parent), env.get('PATH', '')])
    return env


class Build:
    """
    One colcon build of the package in a temporary workspace.

    With ``interfaces``, booby_interfaces too, the way README says: its folder inside the
    clone given as a base path beside ``src`` (``interfaces/`` has a COLCON_IGNORE, and
    colcon does not look inside a package's folder for more packages).
    """

    def __init__(self, workspace, layout, interfaces=False):
        self.workspace = workspace
        self.layout = layout
        self.install_base = workspace / 'install'
        source = workspace / 'src' / PACKAGE
        shutil.copytree(REPO_ROOT, source, ignore=_ignore)
        extra = [str(source / 'interfaces' / INTERFACES)] if interfaces else []
        command = _colcon_command() + [
            '--log-base', str(workspace / 'log'),
            'build',
            '--base-paths', str(workspace / 'src')] + extra + [
            '--build-base', str(workspace / 'build'),
            '--install-base', str(self.install_base),
            '--executor', 'sequential',
            '--event-handlers', 'console_direct+',
        ] + (['--merge-install'] if layout == 'merged' else []) + (
            ['--cmake-args', '-DBUILD_TESTING=OFF', f'-DPython3_EXECUTABLE={sys.executable}']
            if interfaces else [])
        env = _interfaces_env() if interfaces else dict(os.environ)
        env['COLCON_HOME'] = str(workspace / 'colcon_home')
        env.pop('COLCON_DEFAULTS_FILE', None)
        proc = subprocess.run(command, cwd=workspace, env=env, capture_output=True,
                              text=True, timeout=900)
        self.output = f'$ {" ".join(command)}\n{proc.stdout}\n{proc.stderr}'
        assert proc.returncode == 0, f'colcon build failed:\n{self.output}'
        marker = self.install_base / '.colcon_install_layout'
        assert marker.read_text().strip() == layout, self.output
        self.env = _install_env(self.install_base)

    @property
    def prefix(self):
        """Return the package's install prefix for this layout."""
        isolated = self.install_base / PACKAGE
        return isolated if self.layout == 'isolated' else self.install_base

    def site_packages(self):
        """Return the install's site-packages folder holding the package."""
        found = sorted(self.prefix.glob(f'lib/python3*/site-packages/{PACKAGE}/__init__.py'))
        assert found, f'{PACKAGE} is not installed under {self.prefix}/lib:\n{self.output}'
        return found[0].parent.parent


@pytest.fixture(scope='module')
def builds(tmp_path_factory):
    """Return a function layout -> Build, building each layout once per module."""
    done = {}

    def get(layout, interfaces=False):
        if (layout, interfaces) not in done:
            done[layout, interfaces] = Build(tmp_path_factory.mktemp(f'colcon_{layout}'),
                                             layout, interfaces)
        return done[layout, interfaces]
    return get


def test_setup_lists_console_scripts():
    scripts = console_scripts()
    assert scripts, 'CONSOLE_SCRIPTS is empty'
    assert len(scripts) == len(set(scripts)), f'duplicate executables: {scripts}'


@pytest.mark.slow
@pytest.mark.parametrize('layout', LAYOUTS)
def test_ament_index_and_executables(builds, layout):
    build = builds(layout)
    resource = build.prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / PACKAGE
    assert resource.is_file(), f'ament index marker missing: {resource}\n{build.output}'
    # colcon-ros still adds a missing marker / package.xml itself, with a warning; a
    # plain setup.py install (and future colcon) would not, so the warning is a failure.
    assert "doesn't explicitly install" not in build.output, \
        f'setup.py data_files must install the ament index marker and package.xml:\n' \
        f'{build.output}'
    # The lookup ros2 run does, with the environment the install's setup script gives.
    ament_paths = [p for p in build.env.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    owner = next((Path(p) for p in ament_paths
                  if (Path(p) / resource.relative_to(build.prefix)).is_file()), None)
    assert owner is not None and owner.resolve() == build.prefix.resolve(), \
        f'AMENT_PREFIX_PATH={ament_paths} does not lead to {build.prefix}'
    lib = build.prefix / 'lib' / PACKAGE
    missing = [exe for exe in console_scripts()
               if not ((lib / exe).is_file() and os.access(lib / exe, os.X_OK))]
    present = sorted(p.name for p in lib.iterdir()) if lib.is_dir() else []
    assert not missing, (f'not installed as executables in {lib}: {missing} '
                         f'(found: {present})\n{build.output}')


@pytest.mark.slow
@pytest.mark.parametrize('layout', LAYOUTS)
def test_data_and_sources_installed(builds, layout):
    build = builds(layout)
    share = build.prefix / 'share' / PACKAGE
    expected = data_files() + [Path('package.xml')]
    assert Path('config', 'mission.yaml') in expected
    missing = [str(f) for f in expected if not (share / f).is_file()]
    assert not missing, f'not installed under {share}: {missing}\n{build.output}'
    # Every module of the source package is installed (find_packages skips a
    # folder without __init__.py, and ros2 run would then fail on import).
    site = build.site_packages()
    sources = sorted(p.relative_to(REPO_ROOT) for p in (REPO_ROOT / PACKAGE).rglob('*.py')
                     if '__pycache__' not in p.parts)
    missing = [str(p) for p in sources if not (site / p).is_file()]
    assert not missing, f'package modules not installed under {site}: {missing}'


@pytest.mark.slow
def test_installed_package_is_imported(builds):
    build = builds('isolated')
    proc = subprocess.run(
        [sys.executable, '-c', f'import {PACKAGE}; print({PACKAGE}.__file__)'],
        cwd=build.workspace, env=build.env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    imported = Path(proc.stdout.strip()).resolve()
    assert build.prefix.resolve() in imported.parents, \
        f'{PACKAGE} came from {imported}, not from the install {build.prefix}'


@pytest.mark.slow
@pytest.mark.parametrize('exe', console_scripts())
def test_executable_help(builds, exe):
    build = builds('isolated')
    path = build.prefix / 'lib' / PACKAGE / exe
    assert path.is_file(), f'{path} missing'
    try:
        proc = subprocess.run([str(path), '--help'], cwd=build.workspace, env=build.env,
                              capture_output=True, text=True, timeout=HELP_TIMEOUT)
    except subprocess.TimeoutExpired as exc:
        pytest.fail(f'{exe} --help did not exit within {HELP_TIMEOUT} s '
                    f'(every executable must answer --help):\n{exc.stdout}{exc.stderr}')
    # A broken entry point (a module or function renamed in setup.py) is a failure.
    assert proc.returncode == 0, f'{exe} --help exited {proc.returncode}:\n' \
                                 f'{proc.stdout}{proc.stderr}'


@pytest.mark.slow
def test_booby_interfaces_builds_beside_the_package(builds):
    """The recipe of README: one workspace, both packages; the types import, bags find them."""
    build = builds('isolated', interfaces=True)
    prefix = build.install_base / INTERFACES
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / INTERFACES
    assert marker.is_file(), build.output
    env = dict(build.env)       # the ROS wheels stay on the path, as /opt/ros/jazzy would
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(
        [env.get('AMENT_PREFIX_PATH', ''), sys.prefix]).strip(os.pathsep)
    code = ('import booby_interfaces.msg as m, booby_inspection.recording.bag as b; '
            'print(m.__file__); print(b.interface_folder()); '
            'print(b.message_definition(b.typestore(), "booby_interfaces/msg/Heartbeat"))')
    proc = subprocess.run([sys.executable, '-c', code], cwd=build.workspace, env=env,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr + build.output[-3000:]
    module, folder, definition = proc.stdout.split('\n', 2)
    assert prefix.resolve() in Path(module).resolve().parents, module   # not the venv's
    assert Path(folder).resolve() == (prefix / 'share' / INTERFACES / 'msg').resolve(), folder
    assert 'uint64 n' in definition
    order = build.output.find(f'Finished <<< {INTERFACES}'), build.output.find(
        f'Finished <<< {PACKAGE}')
    assert 0 <= order[0] < order[1], 'booby_interfaces must be built first (exec_depend)'

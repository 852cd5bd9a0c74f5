"""The sprinkler floor generator and the bundled maps it made."""

import os
import time

from booby_inspection.commands.map_cmd import default_range_m
from booby_inspection.core.config import MissionConfig, package_share
from booby_inspection.core.errors import MapError
from booby_inspection.core.map_io import load_map, read_map_depot
from booby_inspection.core.pipe_map import check_reachable
from booby_inspection.core.sprinkler import generate_sprinkler_map
import numpy as np
import pytest

MAPS = os.path.join(package_share(), 'maps')


def test_same_seed_same_map_other_seed_other_map():
    a, depot_a = generate_sprinkler_map(200, 200, seed=7)
    b, depot_b = generate_sprinkler_map(200, 200, seed=7)
    c, _ = generate_sprinkler_map(200, 200, seed=8)
    np.testing.assert_array_equal(a.occupied, b.occupied)
    assert depot_a == depot_b
    assert not np.array_equal(a.occupied, c.occupied)


@pytest.mark.parametrize('seed', range(4))
def test_full_size_floor_is_one_reachable_network(seed):
    pipe_map, depot = generate_sprinkler_map(500, 500, resolution=0.5, seed=seed)
    assert 5000 <= pipe_map.n_cells <= 20000
    assert pipe_map.components()[0] == 1
    assert pipe_map.cell_index(*depot) >= 0          # the riser is a pipe cell
    assert check_reachable(pipe_map, depot, default_range_m()) < 209.0


@pytest.mark.parametrize('size', [(24, 24), (40, 70), (60, 60), (120, 90)])
def test_small_floors_are_connected(size):
    for seed in range(5):
        pipe_map, depot = generate_sprinkler_map(*size, seed=seed)
        assert pipe_map.components()[0] == 1
        assert pipe_map.cell_index(*depot) >= 0


def test_branch_lines_at_sprinkler_spacing():
    """Most parallel horizontal runs (>= 4 pipe cells) are 3-4.5 m apart (rest: walls, mains)."""
    pipe_map, _ = generate_sprinkler_map(500, 500, seed=0)
    occ = pipe_map.occupied
    runs = occ[:, :-3] & occ[:, 1:-2] & occ[:, 2:-1] & occ[:, 3:]
    gaps = []
    for col in range(runs.shape[1]):
        rows = np.flatnonzero(runs[:, col])
        gaps.extend(np.diff(rows)[np.diff(rows) > 2])    # ignore 2-wide mains
    gaps = np.array(gaps)
    share = np.mean((gaps >= 6) & (gaps <= 9))
    assert 6 <= np.median(gaps) <= 9
    assert share > 0.6, f'only {share:.0%} of branch-line gaps are 3-4.5 m'


def test_bad_sizes():
    with pytest.raises(MapError, match='at least 16 x 16'):
        generate_sprinkler_map(10, 100)
    with pytest.raises(MapError, match='resolution'):
        generate_sprinkler_map(50, 50, resolution=0.0)


@pytest.mark.parametrize('name, size, seed, lo, hi', [
    ('sprinkler_floor', (500, 500), 0, 5000, 20000),
    ('small_floor', (60, 60), 1, 150, 600),
    ('tiny_floor', (24, 24), 0, 20, 99),
])
def test_bundled_maps_match_the_generator(name, size, seed, lo, hi):
    pipe_map = load_map(os.path.join(MAPS, name + '.yaml'))
    fresh, _ = generate_sprinkler_map(*size, resolution=0.5, seed=seed)
    np.testing.assert_array_equal(pipe_map.occupied, fresh.occupied)
    assert lo <= pipe_map.n_cells <= hi
    assert pipe_map.resolution == 0.5


def test_default_map_depot_is_the_riser_and_reaches_everything():
    cfg = MissionConfig.load()
    assert tuple(cfg.depot) == (-1, -1)  # the config defers to the map's own depot
    path = os.path.join(package_share(), cfg.map)
    start = time.perf_counter()
    pipe_map = load_map(path)
    elapsed = time.perf_counter() - start
    print(f'loaded {cfg.map} ({pipe_map.n_cells} cells) in {elapsed * 1000:.0f} ms')
    assert elapsed < 3.0
    _, riser = generate_sprinkler_map(500, 500, seed=0)
    depot = read_map_depot(path)
    assert depot == riser
    range_m = (cfg.battery_capacity - cfg.battery_reserve) / cfg.energy_rate * cfg.speed / 2
    assert check_reachable(pipe_map, depot, range_m) <= range_m

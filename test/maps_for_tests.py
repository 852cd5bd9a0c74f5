"""Small random pipe-like maps for property-based tests."""

from booby_inspection.core.pipe_map import PipeMap
import numpy as np


def line_map(seed, height=24, width=24, lines=5):
    """Build a connected map of random horizontal/vertical pipe runs hung off one main."""
    rng = np.random.default_rng(seed)
    grid = np.zeros((height, width), dtype=bool)
    main = int(rng.integers(1, height - 1))
    grid[main, 1:width - 1] = True
    for _ in range(lines):
        col = int(rng.integers(1, width - 1))
        lo, hi = sorted(rng.integers(0, height, size=2))
        grid[min(lo, main):max(hi, main) + 1, col] = True
    for _ in range(lines // 2):  # short stubs (sprinkler heads)
        r, c = rng.integers(0, height), rng.integers(1, width - 1)
        if grid[r, c]:
            grid[r, max(0, c - 2):c + 3] = True
    return PipeMap(grid, resolution=0.5, name=f'lines{seed}'), (main, width // 2)


def battery_for(pipe_map, depot, factor, rate=5.8, reserve_s=20.0, takeoff_s=None):
    """
    Return a capacity (J): ``factor`` round trips to the farthest cell at ``rate`` J/m.

    Plus ``reserve_s`` s of flight: what the battery rule keeps for the airspace
    (``separation_reserve``, 20 s by default; 0 for the paper's model, :data:`PAPER`),
    and a take-off and a landing of ``takeoff_s`` s each (``takeoff_duration``; default
    2 s, 0 with ``reserve_s`` 0: the paper's model has none).
    """
    if takeoff_s is None:
        takeoff_s = 2.0 if reserve_s else 0.0
    far = np.hypot(*(pipe_map.xy - pipe_map.cell_to_xy(*depot)).T).max()
    return factor * 2 * far * rate + (reserve_s + 2 * takeoff_s) * rate + 1e-6


# The paper's flight model: every UAV takes off, swaps and lands at the depot cell itself, at
# once, and flies as if alone (no separation). Tests whose numbers are worked by hand in it,
# or whose batteries are too small to hold for the airspace (1.5 round trips), fly it; the
# deconflicted model has its own tests (test_separation*.py).
PAPER = {'separation': False, 'pad_spacing': 0.0, 'takeoff_duration': 0.0}

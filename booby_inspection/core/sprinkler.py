"""
Seeded generator of fire-sprinkler pipe maps: the reflected ceiling plan of a building floor.

The layout follows a light-hazard tree system (NFPA 13 style). A *riser* (3x3 cells) stands
in a central spine corridor; the *feed main* (2 cells wide) runs along that corridor; one
*cross main* (2 cells wide) per wing runs from it along a perpendicular corridor to the
far exterior wall.
The floor is split into wings, each a corridor with a strip of rooms on either side; rooms
differ in size, and each room is covered by its own *branch lines* at sprinkler spacing
(3-4.5 m), evenly spaced with half a spacing to the walls, carrying *heads* (a plus-shaped
symbol of 5 cells) at head spacing (3-4.5 m). Most rooms have branch lines teed
perpendicular off the cross main; some have them in the other orientation, hung off a
header (arm-over) that crosses the room; some half-wings are one open hall whose branch lines
run straight through the cross main. End wings may lose part of a half (setbacks, L shapes).

Everything drawn is one 8-connected network reachable from the riser. Every length is given
in metres and converted with the resolution, so the same seed gives the same floor plan
at any size; the result is fully determined by (height, width, resolution, seed).
"""

from typing import List, Sequence, Tuple

import numpy as np
from scipy import ndimage

from .arrays import BoolArray
from .errors import MapError
from .pipe_map import PipeMap

BRANCH_SPACING_M = (3.0, 4.5)   # distance between branch lines (m)
HEAD_SPACING_M = (3.0, 4.5)     # distance between heads along a branch line (m)
CORRIDOR_M = 2.0                # corridor width (m)
ROOM_DEPTH_M = (6.0, 10.0)      # corridor to exterior wall (m)
ROOM_LENGTH_M = (5.0, 14.0)     # room length along its corridor (m)
BUILDING_FRACTION = ((0.42, 0.50), (0.52, 0.62))  # footprint / map, (rows, cols)
P_OTHER_ORIENTATION = 0.3       # share of rooms with branch lines parallel to the cross main
P_OPEN_HALL = 0.15              # share of half-wings that are a single open hall
P_SETBACK = 0.5                 # share of end half-wings shortened (building outline)
MIN_SIZE = 16                   # smallest grid edge (cells) that holds a floor


class _Plan:
    """Pipe drawing on a boolean grid, clipped to the grid; rows/cols in cells."""

    def __init__(self, height: int, width: int) -> None:
        self.grid: BoolArray = np.zeros((height, width), dtype=bool)

    def hline(self, row: int, c0: int, c1: int, thick: int = 1) -> None:
        lo, hi = sorted((c0, c1))
        self.grid[max(row, 0):max(row + thick, 0), max(lo, 0):max(hi + 1, 0)] = True

    def vline(self, col: int, r0: int, r1: int, thick: int = 1) -> None:
        lo, hi = sorted((r0, r1))
        self.grid[max(lo, 0):max(hi + 1, 0), max(col, 0):max(col + thick, 0)] = True

    def head(self, row: int, col: int) -> None:
        self.hline(row, col - 1, col + 1)
        self.vline(col, row - 1, row + 1)

    def blob(self, row: int, col: int, half: int) -> None:
        self.grid[max(row - half, 0):row + half + 1, max(col - half, 0):col + half + 1] = True


def _even(start: int, length: int, spacing: int) -> List[int]:
    """Positions (cells) of ``round(length / spacing)`` (at least 1) evenly spaced items."""
    n = max(1, int(round(length / spacing)))
    return [start + int((i + 0.5) * length / n) for i in range(n)]


def _split(rng: np.random.Generator, total: int, lo: int, hi: int) -> List[int]:
    """Cut ``total`` cells into consecutive pieces of lo..hi cells (the last may be longer)."""
    pieces: List[int] = []
    while total > 0:
        size = int(rng.integers(lo, hi + 1))
        if total - size < lo:
            size = total
        pieces.append(size)
        total -= size
    return pieces


class _Floor:
    """One random floor plan; ``draw()`` returns (grid, riser (row, col))."""

    def __init__(self, height: int, width: int, resolution: float,
                 rng: np.random.Generator) -> None:
        self.rng = rng
        self.res = resolution
        self.plan = _Plan(height, width)
        self.height, self.width = height, width

    def cells(self, metres: float) -> int:
        return max(1, int(round(metres / self.res)))

    def span(self, bounds_m: Tuple[float, float]) -> Tuple[int, int]:
        return self.cells(bounds_m[0]), self.cells(bounds_m[1])

    def pick(self, bounds_m: Tuple[float, float]) -> int:
        lo, hi = self.span(bounds_m)
        return int(self.rng.integers(lo, hi + 1))

    def draw(self) -> Tuple[BoolArray, Tuple[int, int]]:
        rng, h, w = self.rng, self.height, self.width
        bh = max(8, int(round(h * rng.uniform(*BUILDING_FRACTION[0]))))
        bw = max(8, int(round(w * rng.uniform(*BUILDING_FRACTION[1]))))
        r0 = (h - bh) // 2 + int(rng.integers(-(h // 40), h // 40 + 1))
        c0 = (w - bw) // 2 + int(rng.integers(-(w // 40), w // 40 + 1))
        corridor = min(self.cells(CORRIDOR_M), max(2, bh // 5))
        spine = r0 + int(round(bh * rng.uniform(0.42, 0.58))) - corridor // 2
        self.main_row = spine + corridor // 2 - 1          # feed main: 2 rows
        halves = ((r0, spine), (spine + corridor, r0 + bh))
        depth_lo, depth_hi = self.span(ROOM_DEPTH_M)
        depth_lo = min(depth_lo, max(3, (bw - corridor) // 2))
        wings = _split(rng, bw, 2 * depth_lo + corridor, 2 * depth_hi + corridor)
        main_cols: List[int] = []
        col = c0
        for k, wing_w in enumerate(wings):
            left = (wing_w - corridor) // 2 + int(rng.integers(-(wing_w // 8), wing_w // 8 + 1))
            left = min(max(left, 2), wing_w - corridor - 2)
            cross = col + left + corridor // 2
            main_cols.append(cross)
            strips = ((col, col + left), (col + left + corridor, col + wing_w))
            end_wing = k in (0, len(wings) - 1) and len(wings) > 1
            for top, (ra, rb) in zip((True, False), halves):
                if end_wing and rng.random() < P_SETBACK:
                    cut = int((rb - ra) * rng.uniform(0.3, 0.7))
                    ra, rb = (ra + cut, rb) if top else (ra, rb - cut)
                self.half_wing(ra, rb, strips, cross, top)
            col += wing_w
        riser_col = int(np.clip(w // 2, min(main_cols), max(main_cols)))
        self.plan.hline(self.main_row, min(main_cols), max(main_cols), thick=2)
        self.plan.blob(self.main_row, riser_col, 1)
        return self.plan.grid, (self.main_row, riser_col)

    def half_wing(self, ra: int, rb: int, strips: Sequence[Tuple[int, int]], cross: int,
                  top: bool) -> None:
        """Rooms of one half of a wing, and the cross main that feeds them."""
        rng = self.rng
        reach = [self.main_row]
        if rng.random() < P_OPEN_HALL:
            spacing = self.pick(BRANCH_SPACING_M)
            heads = self.pick(HEAD_SPACING_M)
            for strip in strips:
                reach += self.room_branches(ra, rb, strip, cross, spacing, heads)
        else:
            lo, hi = self.span(ROOM_LENGTH_M)
            for strip in strips:
                start = ra
                for length in _split(rng, rb - ra, min(lo, rb - ra), hi):
                    spacing = self.pick(BRANCH_SPACING_M)
                    heads = self.pick(HEAD_SPACING_M)
                    room = (start, start + length)
                    if rng.random() < P_OTHER_ORIENTATION and length >= 2 * spacing:
                        reach += self.room_header(*room, strip, cross, spacing, heads)
                    else:
                        reach += self.room_branches(*room, strip, cross, spacing, heads)
                    start += length
        self.plan.vline(cross, min(reach), max(reach), thick=2)

    def room_branches(self, ra: int, rb: int, strip: Tuple[int, int], cross: int, spacing: int,
                      head_spacing: int) -> List[int]:
        """Branch lines perpendicular to the cross main; returns the rows they tee off at."""
        heads = _even(strip[0], strip[1] - strip[0], head_spacing)
        far = heads[0] if strip[0] < cross else heads[-1]
        rows = _even(ra, rb - ra, spacing)
        for row in rows:
            self.plan.hline(row, cross, far)
            for col in heads:
                self.plan.head(row, col)
        return rows

    def room_header(self, ra: int, rb: int, strip: Tuple[int, int], cross: int, spacing: int,
                    head_spacing: int) -> List[int]:
        """Branch lines parallel to the cross main, on a header across the room."""
        header = (ra + rb) // 2
        cols = _even(strip[0], strip[1] - strip[0], spacing)
        heads = _even(ra, rb - ra, head_spacing)
        far = cols[0] if strip[0] < cross else cols[-1]
        self.plan.hline(header, cross, far)
        for col in cols:
            self.plan.vline(col, min(heads[0], header), max(heads[-1], header))
            for row in heads:
                self.plan.head(row, col)
        return [header]


def generate_sprinkler_map(height: int = 500, width: int = 500, resolution: float = 0.5,
                           seed: int = 0) -> Tuple[PipeMap, Tuple[int, int]]:
    """
    Generate a sprinkler floor plan as a pipe map.

    :param height: grid rows (cells), at least 16.
    :param width: grid columns (cells), at least 16.
    :param resolution: cell edge (m); design lengths are in metres.
    :param seed: integer seed of the numpy Generator; same arguments give the same map.

    :returns: (PipeMap, (row, col)): the map (origin 0, 0) and the riser's grid cell (the depot).

    :raises MapError: for a grid smaller than 16 x 16 cells or a non-positive resolution.

    """
    height, width, seed = int(height), int(width), int(seed)
    if height < MIN_SIZE or width < MIN_SIZE:
        raise MapError(f'sprinkler map needs at least {MIN_SIZE} x {MIN_SIZE} cells, '
                       f'got {height} x {width}')
    if not resolution > 0:
        raise MapError(f'resolution must be a positive number of metres, got {resolution!r}')
    grid, riser = _Floor(height, width, float(resolution), np.random.default_rng(seed)).draw()
    labels, _ = ndimage.label(grid, structure=np.ones((3, 3), dtype=int))
    grid = labels == labels[riser]   # by construction one component; guarantee it
    name = f'sprinkler_{height}x{width}_s{seed}'
    return PipeMap(grid, resolution=resolution, name=name), (int(riser[0]), int(riser[1]))

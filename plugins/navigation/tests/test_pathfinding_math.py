import math
import time

import pytest

from executive import Pose
from plugins.navigation.pathfinding_math import TileGrid, astar_path, axis_path, segmented_path

T = 30.48


def path_length(start, path) -> float:
    """Total length of start → path[0] → … → path[-1]."""
    total, previous = 0.0, start
    for p in path:
        total += math.hypot(p[0] - previous[0], p[1] - previous[1])
        previous = p
    return total


def assert_points(path, expected):
    assert len(path) == len(expected), path
    for p, e in zip(path, expected):
        assert p == pytest.approx(e, abs=1e-9), (path, expected)


def segments(start, path):
    points = [start] + list(path)
    return list(zip(points, points[1:]))


def assert_axis_parallel_and_nonzero(start, path):
    for (ax, ay), (bx, by) in segments(start, path):
        assert math.hypot(bx - ax, by - ay) > 1e-6, "zero-length segment"
        assert ax == bx or ay == by, f"diagonal segment {(ax, ay)} -> {(bx, by)}"


# --- axis_path -------------------------------------------------------------------

def test_axis_path_xy_and_yx():
    assert axis_path((10.0, 20.0), (70.0, -40.0), "xy") == [(70.0, 20.0), (70.0, -40.0)]
    assert axis_path((10.0, 20.0), (70.0, -40.0), "yx") == [(10.0, -40.0), (70.0, -40.0)]


def test_axis_path_skips_a_zero_length_axis():
    assert axis_path((10.0, 20.0), (10.0, 80.0), "xy") == [(10.0, 80.0)]
    assert axis_path((10.0, 20.0), (50.0, 20.0), "yx") == [(50.0, 20.0)]
    assert axis_path((10.0, 20.0), (10.0, 20.0)) == []


def test_axis_path_ends_exactly_at_the_target_even_for_a_tiny_offset():
    target = (50.0, 20.0 + 1e-9)
    path = axis_path((10.0, 20.0), target, "xy")
    assert path == [target]


def test_axis_path_rejects_an_unknown_order():
    with pytest.raises(ValueError):
        axis_path((0.0, 0.0), (1.0, 1.0), "zx")


# --- segmented_path --------------------------------------------------------------

def test_segmented_path_whole_tiles_positive():
    start = (T / 2, T / 2)
    path = segmented_path(start, (T / 2 + 3 * T, T / 2 + 2 * T), order="xy")
    xs = [T / 2 + k * T for k in (1, 2, 3)]
    ys = [T / 2 + k * T for k in (1, 2)]
    expected = [(x, T / 2) for x in xs] + [(xs[-1], y) for y in ys]
    assert_points(path, expected)
    assert_axis_parallel_and_nonzero(start, path)


def test_segmented_path_negative_directions():
    # The seed's floor((a - x0)/T) gives -3 for -2.5 tiles and then no stops at all.
    start = (200.0, 150.0)
    target = (200.0 - 2.5 * T, 150.0 - 1.25 * T)
    path = segmented_path(start, target, order="xy")
    expected = [(200.0 - T, 150.0), (200.0 - 2 * T, 150.0), (target[0], 150.0),
                (target[0], 150.0 - T), target]
    assert_points(path, expected)
    assert path[-1] == target  # exactly
    assert_axis_parallel_and_nonzero(start, path)


def test_segmented_path_yx_off_grid_target():
    start = (10.0, 10.0)
    target = (10.0 + 1.4 * T, 10.0 + 0.7 * T)
    path = segmented_path(start, target, order="yx")
    expected = [(10.0, target[1]), (10.0 + T, target[1]), target]
    assert_points(path, expected)
    assert path[-1] == target


def test_segmented_path_length_is_manhattan():
    for start, target in [((0.0, 0.0), (100.0, -37.0)), ((50.0, 60.0), (-20.0, 200.0)),
                          ((3.0, 4.0), (3.0, 4.0 - 5 * T))]:
        for order in ("xy", "yx"):
            path = segmented_path(start, target, order=order)
            manhattan = abs(target[0] - start[0]) + abs(target[1] - start[1])
            assert path_length(start, path) == pytest.approx(manhattan)
            assert_axis_parallel_and_nonzero(start, path)
            for a, b in segments(start, path):
                assert math.hypot(b[0] - a[0], b[1] - a[1]) <= T + 1.0 + 1e-9


def test_segmented_path_merges_a_sliver_remainder_and_float_noise():
    # 2 tiles plus 0.3 cm: the 0.3 cm sliver joins the last tile
    path = segmented_path((0.0, 0.0), (0.0, 2 * T + 0.3))
    assert_points(path, [(0.0, T), (0.0, 2 * T + 0.3)])
    # exactly 3 tiles with floating-point noise: no extra stop next to the target
    target = (0.1 + 0.2 + 3 * T, 0.0)
    path = segmented_path((0.1 + 0.2, 0.0), target)
    assert len(path) == 3 and path[-1] == target


def test_segmented_path_trivial_cases():
    assert segmented_path((5.0, 5.0), (5.0, 5.0)) == []
    assert segmented_path((5.0, 5.0), (5.3, 5.0)) == [(5.3, 5.0)]
    with pytest.raises(ValueError):
        segmented_path((0.0, 0.0), (1.0, 1.0), tile_cm=0.0)


# --- TileGrid ---------------------------------------------------------------------

def test_cell_of_and_center_round_trip():
    grid = TileGrid(8, 6)
    for i in range(8):
        for j in range(6):
            assert grid.cell_of(*grid.center(i, j)) == (i, j)
    assert grid.cell_of(T, 0.0) == (1, 0)           # gridline belongs to the upper cell
    assert grid.cell_of(8 * T, 6 * T) == (7, 5)      # the far wall belongs to the border cell
    assert grid.cell_of(-2.0, 500.0) == (0, 5)       # off-field: nearest border cell
    assert grid.contains(8 * T, 0.0) and not grid.contains(-0.1, 3.0)


def test_block_rect_touching_is_not_overlapping():
    grid = TileGrid(6, 6)
    new = grid.block_rect(T, T, 2 * T, 2 * T)
    assert new == {(1, 1)}
    grid2 = TileGrid(6, 6)
    assert grid2.block_rect(T, T, 2 * T, 2 * T, margin_cm=1.0) == \
        {(i, j) for i in (0, 1, 2) for j in (0, 1, 2)}
    grid3 = TileGrid(6, 6)
    assert grid3.block_rect(2 * T + 1.0, 0.0, 2 * T + 3.0, 3 * T - 1.0) == {(2, 0), (2, 1), (2, 2)}


def test_block_rect_clips_to_the_grid_and_reports_only_new_cells():
    grid = TileGrid(3, 3)
    assert grid.block_rect(-50.0, -50.0, 10.0, 10.0) == {(0, 0)}
    assert grid.block_rect(0.0, 0.0, 40.0, 10.0) == {(1, 0)}
    assert grid.blocked == {(0, 0), (1, 0)}
    assert not grid.is_free(0, 0) and grid.is_free(2, 2)
    assert not grid.is_free(-1, 0) and not grid.is_free(3, 0)  # outside is wall


def test_block_circle_uses_distance_to_the_cell_square():
    grid = TileGrid(6, 6)
    # circle at a gridline crossing: touches the four cells around it
    assert grid.block_circle(2 * T, 2 * T, 1.0) == {(1, 1), (1, 2), (2, 1), (2, 2)}
    grid = TileGrid(6, 6)
    # centre of (2, 2), radius just under half a tile: only that cell
    cx, cy = grid.center(2, 2)
    assert grid.block_circle(cx, cy, T / 2 - 0.01) == {(2, 2)}
    # slightly more than half a tile reaches the 4 side neighbours but not the diagonals,
    # whose nearest corner is T/sqrt(2) away
    grid = TileGrid(6, 6)
    assert grid.block_circle(cx, cy, T / 2 + 0.01) == {(2, 2), (1, 2), (3, 2), (2, 1), (2, 3)}
    grid = TileGrid(6, 6)
    assert len(grid.block_circle(cx, cy, T / 2, margin_cm=T / math.sqrt(2) - T / 2 + 0.01)) == 9


def test_mark_obstacle_ahead_blocks_the_disc_beyond_the_echo():
    grid = TileGrid(6, 6)
    cx, cy = grid.center(1, 1)
    # facing east, echo at 20 cm, disc radius 5: centre 25 cm ahead, in cell (2, 1)
    new = grid.mark_obstacle_ahead(Pose(cx, cy, 90.0), 20.0, radius_cm=5.0)
    assert new == {(2, 1)}
    grid = TileGrid(6, 6)
    # facing south from y = 4.5 T: 12 cm sensor offset + 40 cm echo + 5 cm radius puts the
    # disc's centre at y = 137.16 - 57 = 80.16, inside row 2 (60.96 .. 91.44) with its 5 cm
    cx, cy = grid.center(1, 4)
    assert grid.mark_obstacle_ahead(Pose(cx, cy, 180.0), 40.0, radius_cm=5.0,
                                    sensor_offset_cm=12.0) == {(1, 2)}


def test_mark_obstacle_ahead_across_the_cone():
    grid = TileGrid(10, 10)
    cx, cy = grid.center(1, 5)
    # facing east, echo 60 cm away, cone ±30°: the arc spans ±(65)·sin30 ≈ ±32 cm in y
    narrow = TileGrid(10, 10).mark_obstacle_ahead(Pose(cx, cy, 90.0), 60.0, radius_cm=5.0)
    wide = grid.mark_obstacle_ahead(Pose(cx, cy, 90.0), 60.0, radius_cm=5.0,
                                    cone_half_angle_deg=30.0)
    assert narrow == {(3, 5)}
    assert narrow < wide
    assert {j for _, j in wide} == {4, 5, 6}


def test_copy_is_independent():
    grid = TileGrid(4, 4)
    grid.block_cell(1, 1)
    other = grid.copy()
    other.block_cell(2, 2)
    assert grid.blocked == {(1, 1)} and other.blocked == {(1, 1), (2, 2)}


def test_grid_rejects_bad_sizes():
    for args in [(0, 3), (3, -1), (2.5, 3)]:
        with pytest.raises(ValueError):
            TileGrid(*args)


# --- astar_path ------------------------------------------------------------------

def cells_along(grid, start, path, step_cm=0.5):
    """Every cell the straight segments of the path pass through (sampled)."""
    out = set()
    for (ax, ay), (bx, by) in segments(start, path):
        n = max(1, int(math.hypot(bx - ax, by - ay) / step_cm))
        for k in range(n + 1):
            out.add(grid.cell_of(ax + (bx - ax) * k / n, ay + (by - ay) * k / n))
    return out


@pytest.mark.parametrize("a, b", [((0, 0), (3, 2)), ((5, 4), (1, 0)), ((2, 2), (2, 5)),
                                  ((0, 5), (4, 5))])
def test_open_grid_gives_a_manhattan_path_with_one_turn_at_most(a, b):
    grid = TileGrid(6, 6)
    start, target = grid.center(*a), grid.center(*b)
    path = astar_path(grid, start, target)
    assert path[-1] == target
    manhattan = (abs(a[0] - b[0]) + abs(a[1] - b[1])) * T
    assert path_length(start, path) == pytest.approx(manhattan)
    turns = 0 if a[0] == b[0] or a[1] == b[1] else 1
    assert len(path) == turns + 1
    assert_axis_parallel_and_nonzero(start, path)


def test_same_cell_goes_straight_to_the_target():
    grid = TileGrid(4, 4)
    assert astar_path(grid, (5.0, 5.0), (20.0, 25.0)) == [(20.0, 25.0)]
    assert astar_path(grid, (5.0, 5.0), (5.0, 5.0)) == []


def test_path_around_a_wall():
    # wall at column 2, rows 0..4; the only gap is the top row
    grid = TileGrid(6, 6)
    for j in range(5):
        grid.block_cell(2, j)
    start, target = grid.center(0, 0), grid.center(4, 0)
    path = astar_path(grid, start, target)
    assert path is not None and path[-1] == target
    # up 5, across 4, down 5 tiles: the shortest way round
    assert path_length(start, path) == pytest.approx(14 * T)
    assert not cells_along(grid, start, path) & grid.blocked
    assert len(path) == 3  # fewest turns: up, across, down


def test_off_centre_start_and_target_stay_in_free_cells():
    grid = TileGrid(6, 6)
    grid.block_rect(T + 1, T + 1, 4 * T - 1, 2 * T - 1)  # cells (1..3, 1)
    start = (T * 2.2, T * 0.3)   # cell (2, 0)
    target = (T * 2.9, T * 2.8)  # cell (2, 2)
    path = astar_path(grid, start, target)
    assert path[-1] == target
    assert not cells_along(grid, start, path) & grid.blocked


def test_walled_in_target_returns_none_quickly():
    grid = TileGrid(40, 40)
    for i in range(19, 24):
        for j in range(19, 24):
            if i in (19, 23) or j in (19, 23):
                grid.block_cell(i, j)
    t0 = time.perf_counter()
    assert astar_path(grid, grid.center(0, 0), grid.center(21, 21)) is None
    assert astar_path(grid, grid.center(0, 0), grid.center(21, 21), allow_diagonal=True) is None
    assert time.perf_counter() - t0 < 2.0


def test_blocked_or_off_field_target_returns_none():
    grid = TileGrid(4, 4)
    grid.block_cell(3, 3)
    assert astar_path(grid, grid.center(0, 0), grid.center(3, 3)) is None
    assert astar_path(grid, grid.center(0, 0), (-5.0, 10.0)) is None


def test_blocked_start_cell_is_allowed():
    # the robot stands in a cell a fresh obstacle mark covered
    grid = TileGrid(4, 4)
    grid.block_cell(0, 0)
    path = astar_path(grid, grid.center(0, 0), grid.center(0, 3))
    assert path == [grid.center(0, 3)]


def test_deterministic_and_independent_of_blocking_order():
    cells = [(3, j) for j in range(1, 8)] + [(6, j) for j in range(0, 7)] + [(1, 4), (8, 2)]
    results = []
    for order in (cells, cells[::-1], sorted(cells, key=lambda c: (c[1], -c[0]))):
        grid = TileGrid(10, 8)
        for c in order:
            grid.block_cell(*c)
        results.append(astar_path(grid, grid.center(0, 0), grid.center(9, 7)))
        results.append(astar_path(grid, grid.center(0, 0), grid.center(9, 7)))
    assert results[0] is not None
    assert all(r == results[0] for r in results)


def test_shortest_length_matches_breadth_first_search():
    # independent check: BFS step count on a maze-like grid
    grid = TileGrid(9, 7)
    for c in [(1, j) for j in range(0, 6)] + [(3, j) for j in range(1, 7)] + \
             [(5, j) for j in range(0, 6)] + [(7, j) for j in range(1, 7)]:
        grid.block_cell(*c)
    start_cell, goal_cell = (0, 0), (8, 0)
    dist = {start_cell: 0}
    frontier = [start_cell]
    while frontier:
        nxt = []
        for (i, j) in frontier:
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                c = (i + di, j + dj)
                if grid.is_free(*c) and c not in dist:
                    dist[c] = dist[(i, j)] + 1
                    nxt.append(c)
        frontier = nxt
    start, target = grid.center(*start_cell), grid.center(*goal_cell)
    path = astar_path(grid, start, target)
    assert path_length(start, path) == pytest.approx(dist[goal_cell] * T)
    assert not cells_along(grid, start, path) & grid.blocked


def test_diagonal_moves_on_an_open_grid_and_no_corner_cutting():
    grid = TileGrid(6, 6)
    start, target = grid.center(0, 0), grid.center(3, 3)
    path = astar_path(grid, start, target, allow_diagonal=True)
    assert path == [target]
    assert path_length(start, path) == pytest.approx(3 * math.sqrt(2) * T)
    # block (1, 0) and (0, 1): the diagonal step from (0, 0) would cut both corners
    grid.block_cell(1, 0)
    grid.block_cell(0, 1)
    assert astar_path(grid, start, target, allow_diagonal=True) is None
    # with one of them open the robot goes round the corner
    grid = TileGrid(6, 6)
    grid.block_cell(1, 0)
    path = astar_path(grid, start, grid.center(1, 1), allow_diagonal=True)
    assert path == [grid.center(0, 1), grid.center(1, 1)]

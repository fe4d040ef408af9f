"""No-go zones (blackboard `no_go`): the pure geometry, and the pathfinders planning round them (the parser
is the engine's: tests/test_entries.py)."""
import math

import pytest

from plugins.navigation.pathfinder import AStarPathfinder, AxisPathfinder, SegmentedPathfinder
from plugins.navigation.pathfinding_math import TileGrid, crosses_blocked
from executive import parse_zones
from plugins.navigation.zones import block_zones, distance_to_zone, path_conflict, segment_distance_to_zone, zone_at

T = 30.48
SQUARE = {"polygon": [[100, 100], [140, 100], [140, 140], [100, 140]]}


def test_distances_to_circles_and_polygons():
    circle, square = parse_zones([{"circle": {"center": [0, 0], "radius_cm": 10}}, SQUARE])
    assert distance_to_zone((30.0, 40.0), circle) == pytest.approx(40.0)
    assert distance_to_zone((1.0, 1.0), circle) == 0.0
    assert distance_to_zone((120.0, 120.0), square) == 0.0
    assert distance_to_zone((150.0, 120.0), square) == pytest.approx(10.0)
    assert distance_to_zone((150.0, 150.0), square) == pytest.approx(math.hypot(10, 10))
    # a segment that passes by, through, or ends inside
    assert segment_distance_to_zone((-50.0, 15.0), (50.0, 15.0), circle) == pytest.approx(5.0)
    assert segment_distance_to_zone((-50.0, 0.0), (50.0, 0.0), circle) == 0.0
    assert segment_distance_to_zone((90.0, 50.0), (90.0, 200.0), square) == pytest.approx(10.0)
    assert segment_distance_to_zone((50.0, 50.0), (200.0, 200.0), square) == 0.0   # crosses it corner to corner
    assert segment_distance_to_zone((0.0, 120.0), (120.0, 120.0), square) == 0.0   # ends inside


def test_path_conflict_names_the_leg_and_the_zone():
    zones = parse_zones([{"circle": {"center": [100, 0], "radius_cm": 10}}])
    assert path_conflict((0.0, 0.0), [(0.0, 50.0), (200.0, 50.0)], zones, 12.0) is None
    assert path_conflict((0.0, 0.0), [(0.0, 20.0), (200.0, 20.0)], zones, 12.0) == (1, 0)   # 10 cm off, < 12
    assert path_conflict((0.0, 0.0), [(200.0, 0.0)], zones, 12.0) == (0, 0)
    # a robot already within the clearance may leave, but its first leg must not come closer
    assert path_conflict((100.0, 15.0), [(100.0, 80.0)], zones, 12.0) is None
    assert path_conflict((100.0, 15.0), [(200.0, 15.0)], zones, 12.0) is None     # 5 cm, then away
    assert path_conflict((85.0, 15.0), [(200.0, 15.0)], zones, 12.0) == (0, 0)    # 11.2 cm, then 5 cm
    assert path_conflict((100.0, 5.0), [(100.0, 80.0)], zones, 12.0) is None      # out of the zone itself


def test_targets_in_or_near_a_zone_are_refused_with_the_reason():
    zones = parse_zones([{"circle": {"center": [100, 0], "radius_cm": 10}}])
    assert "inside no-go zone 0 (circle at (100.0, 0.0) cm, radius 10 cm)" in zone_at((105.0, 0.0), zones, 12.0)
    assert "is 5.0 cm from no-go zone 0" in zone_at((115.0, 0.0), zones, 12.0)
    assert zone_at((130.0, 0.0), zones, 12.0) is None


def test_block_zones_blocks_the_cells_within_the_clearance():
    grid = TileGrid(6, 6, T)
    block_zones(grid, parse_zones([{"circle": {"center": [1.5 * T, 1.5 * T], "radius_cm": 5}}]), 8.0)
    assert grid.blocked == {(1, 1)}                   # 13 cm reach stays within its tile
    grid = TileGrid(6, 6, T)
    block_zones(grid, parse_zones([{"polygon": [[T + 5, T + 5], [T + 10, T + 5], [T + 10, T + 10]]}]), 0.0)
    assert grid.blocked == {(1, 1)}                   # a small polygon inside one tile
    grid = TileGrid(6, 6, T)
    block_zones(grid, parse_zones([SQUARE]), 12.0)    # 100..140 cm, grown by 12: 88..152 cm -> tiles 2..4
    # but for the corner tile (2, 2), 12.1 cm from the square's corner (the growth is rounded)
    assert grid.blocked == {(i, j) for i in (2, 3, 4) for j in (2, 3, 4)} - {(2, 2)}


def test_crosses_blocked_ignores_the_start_cell_and_edges():
    grid = TileGrid(6, 6, T)
    grid.block_cell(2, 0)
    assert crosses_blocked(grid, (0.5 * T, 0.5 * T), [(5.5 * T, 0.5 * T)])
    assert not crosses_blocked(grid, (0.5 * T, T), [(5.5 * T, T)])          # along the gridline above it
    assert not crosses_blocked(grid, (2.5 * T, 0.5 * T), [(2.5 * T, 3.5 * T)])   # leaving the start's cell
    assert not crosses_blocked(grid, (0.5 * T, 0.5 * T), [(5.5 * T, 0.5 * T)], ignore=[(2, 0)])


ZONE_ON_ROW = [{"circle": {"center": [3.5 * T, 1.0 * T], "radius_cm": 10}}]


@pytest.mark.parametrize("cls", [AxisPathfinder, SegmentedPathfinder, AStarPathfinder])
def test_pathfinders_plan_round_a_zone_with_clearance(cls):
    pf = cls(field_tiles=[8, 8])
    start, target = (T, T), (6 * T, T)                # the straight row runs through the zone
    pf.set_no_go(ZONE_ON_ROW)
    path = pf.plan(start, target)
    assert path is not None and path[-1] == target
    assert path_conflict(start, path, pf.no_go, 12.0) is None
    if cls is not AStarPathfinder:                    # the axis planners: axis-parallel legs still
        legs = zip([start] + path[:-1], path)
        assert all(abs(a[0] - b[0]) < 1e-9 or abs(a[1] - b[1]) < 1e-9 for a, b in legs)
    # without the zone: the plain axis path
    pf.set_no_go([])
    assert pf.plan(start, target)[-1] == target
    if cls is AxisPathfinder:
        assert pf.plan(start, target) == [target]


def test_the_axis_planner_tries_the_other_order_before_a_grid_search():
    pf = AxisPathfinder(field_tiles=[8, 8], order="xy")
    pf.set_no_go([{"circle": {"center": [4 * T, 1 * T], "radius_cm": 10}}])   # on the x-first corner's row
    assert pf.plan((T, T), (4 * T, 4 * T)) == [(T, 4 * T), (4 * T, 4 * T)]    # y first


def test_a_target_in_a_zone_is_refused_with_the_reason():
    for cls in (AxisPathfinder, SegmentedPathfinder, AStarPathfinder):
        pf = cls(field_tiles=[8, 8])
        pf.set_no_go(ZONE_ON_ROW)
        assert pf.plan((T, T), (3.5 * T, T)) is None
        assert "inside no-go zone 0" in pf.last_reason, cls
        assert pf.plan((T, T), (3.5 * T + 15.0, T)) is None
        assert "closer than the robot's clearance of 12 cm" in pf.last_reason


def test_set_no_go_refuses_a_bad_zone_and_keeps_the_detected_cells():
    pf = SegmentedPathfinder(field_tiles=[8, 8])
    pf.grid.block_cell(5, 5)                           # what an avoider marked
    pf.set_no_go(ZONE_ON_ROW)
    assert (5, 5) in pf.grid.blocked and (3, 0) in pf.grid.blocked
    pf.set_no_go([])
    assert (5, 5) in pf.grid.blocked and (3, 0) not in pf.grid.blocked
    with pytest.raises(ValueError):
        pf.set_no_go([{"circle": {"center": [1, 1]}}])

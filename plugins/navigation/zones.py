"""No-go zones (blackboard `no_go`), as pure functions: distances, paths, the tile grid.

The shared contract (a mission's blackboard, a MAVLink fence upload) and its
parser are the engine's (`executive.parse_zones`, `NO_GO_KEY`, the zone types
`ZoneCircle` and `ZonePolygon`): a list of zones in the field frame, in cm,

    {"circle": {"center": [x, y], "radius_cm": r}}
    {"polygon": [[x, y], [x, y], [x, y], ...]}      (3 vertices or more)

A path keeps `clearance_cm` (half the robot's width plus a margin) from
every zone: no segment comes closer, and a target closer than that is refused.
"""
from __future__ import annotations

import math
from typing import Optional

from executive import Zone, ZoneCircle as Circle, ZonePolygon as Polygon

from .pathfinding_math import Point, TileGrid


def _edges(vertices):
    return zip(vertices, vertices[1:] + vertices[:1])


def point_segment_distance(p: Point, a: Point, b: Point) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    return math.hypot(p[0] - (a[0] + t * dx), p[1] - (a[1] + t * dy))


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Whether the closed segments ab and cd meet."""
    d1, d2, d3, d4 = _cross(c, d, a), _cross(c, d, b), _cross(a, b, c), _cross(a, b, d)
    if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and d1 and d2 and d3 and d4:
        return True
    return min(point_segment_distance(a, c, d), point_segment_distance(b, c, d),
               point_segment_distance(c, a, b), point_segment_distance(d, a, b)) < 1e-9


def segment_segment_distance(a: Point, b: Point, c: Point, d: Point) -> float:
    if segments_cross(a, b, c, d):
        return 0.0
    return min(point_segment_distance(a, c, d), point_segment_distance(b, c, d),
               point_segment_distance(c, a, b), point_segment_distance(d, a, b))


def inside_polygon(p: Point, vertices) -> bool:
    """Even-odd rule; a point on the boundary may go either way (callers use distances too)."""
    inside = False
    for (x0, y0), (x1, y1) in _edges(vertices):
        if (y0 > p[1]) != (y1 > p[1]) and p[0] < x0 + (p[1] - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def distance_to_zone(p: Point, zone: Zone) -> float:
    """From a point to the zone, cm; 0 inside it."""
    if isinstance(zone, Circle):
        return max(0.0, math.hypot(p[0] - zone.center[0], p[1] - zone.center[1]) - zone.radius_cm)
    if inside_polygon(p, zone.vertices):
        return 0.0
    return min(point_segment_distance(p, a, b) for a, b in _edges(zone.vertices))


def segment_distance_to_zone(a: Point, b: Point, zone: Zone) -> float:
    """From the segment ab to the zone, cm; 0 when it enters it."""
    if isinstance(zone, Circle):
        return max(0.0, point_segment_distance(zone.center, a, b) - zone.radius_cm)
    if inside_polygon(a, zone.vertices) or inside_polygon(b, zone.vertices):
        return 0.0
    return min(segment_segment_distance(a, b, c, d) for c, d in _edges(zone.vertices))


def zone_at(point: Point, zones: list[Zone], clearance_cm: float) -> Optional[str]:
    """Why a point cannot be a target (inside a zone, or closer than the clearance), or None."""
    for k, zone in enumerate(zones):
        d = distance_to_zone(point, zone)
        if d <= 0.0:
            return f"is inside no-go zone {k} ({zone.describe()})"
        if d < clearance_cm:
            return (f"is {d:.1f} cm from no-go zone {k} ({zone.describe()}), closer than the "
                    f"robot's clearance of {clearance_cm:g} cm")
    return None


def path_conflict(start: Point, path: list[Point], zones: list[Zone],
                  clearance_cm: float) -> Optional[tuple[int, int]]:
    """The first (segment index, zone index) where the path comes closer than the clearance, or None.

    A robot that is already within the clearance of a zone (or in it) may
    leave: its first leg only must not come closer than it already is.
    """
    previous = start
    for k, p in enumerate(path):
        for z, zone in enumerate(zones):
            limit = clearance_cm if k > 0 else min(clearance_cm, distance_to_zone(start, zone) - 1e-6)
            if segment_distance_to_zone(previous, p, zone) < limit:
                return k, z
        previous = p
    return None


def _near_polygon(grid: TileGrid, i: int, j: int, zone: Polygon, clearance_cm: float) -> bool:
    """Whether cell (i, j)'s square comes closer than clearance_cm to the polygon."""
    t = grid.tile_cm
    x0, y0, x1, y1 = i * t, j * t, (i + 1) * t, (j + 1) * t
    vx, vy = zone.vertices[0]
    if inside_polygon(((x0 + x1) / 2, (y0 + y1) / 2), zone.vertices) or (x0 <= vx <= x1 and y0 <= vy <= y1):
        return True
    square = ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
    return any(segment_distance_to_zone(a, b, zone) < clearance_cm for a, b in _edges(square))


def block_zones(grid: TileGrid, zones: list[Zone], clearance_cm: float) -> set:
    """Block every cell whose square comes closer than clearance_cm to a zone; the cells newly blocked."""
    new: set = set()
    for zone in zones:
        if isinstance(zone, Circle):
            new |= grid.block_circle(zone.center[0], zone.center[1], zone.radius_cm, clearance_cm)
            continue
        for i in range(grid.nx):
            for j in range(grid.ny):
                if _near_polygon(grid, i, j, zone, clearance_cm):
                    new |= grid.block_cell(i, j)
    return new

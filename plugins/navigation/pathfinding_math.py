"""Paths for the Pathfinder (seed design: Pathfinder), as pure functions;
the tile grid A* plans on, and the known obstacles put on it.

A path is a list of (x_cm, y_cm) waypoints to visit in order; it excludes
the start and ends exactly at the target. A path never holds a zero-length
segment, so a start equal to the target gives the empty path.

Corrections to the seed design's segmented pathfinder: it took
T = floor((a − x0)/δ), which for a negative direction counts one tile too
many and then loops 1 ≤ n ≤ T over nothing; it also left both axes'
remainders to a final diagonal hop to (a, b). Here each axis is walked in
whole tiles in its own direction and finished with its own remainder, so
every segment is parallel to an axis.
"""
from __future__ import annotations

import heapq
import math
from typing import Iterable, Optional

from executive import TILE_CM, Pose, advance

Point = tuple[float, float]
Cell = tuple[int, int]

# Points closer than this are the same point (no zero-length segments).
_SAME_CM = 1e-6

ORDERS = ("xy", "yx")


def _check_order(order: str) -> None:
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order!r}")


def swap_order(order: str) -> str:
    """The other axis order: "xy" <-> "yx"."""
    _check_order(order)
    return "yx" if order == "xy" else "xy"


def _without_repeats(start: Point, points: Iterable[Point]) -> list[Point]:
    """Merge runs of coinciding points into their last one; drop points on the start."""
    out: list[Point] = []
    previous = start
    for p in points:
        if math.hypot(p[0] - previous[0], p[1] - previous[1]) > _SAME_CM:
            out.append(p)
        elif out:
            out[-1] = p  # the later point wins, so the path ends exactly at the target
        previous = p
    return out


def _corner(start: Point, target: Point, order: str) -> Point:
    """Where the first axis ends: x done first ("xy") or y done first ("yx")."""
    _check_order(order)
    return (target[0], start[1]) if order == "xy" else (start[0], target[1])


def axis_path(start: Point, target: Point, order: str = "xy") -> list[Point]:
    """Axis by axis: along x then y ("xy") or along y then x ("yx")."""
    corner = _corner(start, target, order)
    return _without_repeats(start, [corner, (float(target[0]), float(target[1]))])


def _axis_stops(a0: float, a1: float, tile_cm: float, min_segment_cm: float) -> list[float]:
    """Coordinates from a0 to a1 (excluded, included) in whole tiles, then the remainder.

    A remainder shorter than min_segment_cm is merged into the last tile.
    """
    distance = abs(a1 - a0)
    direction = 1.0 if a1 >= a0 else -1.0
    shortest = max(min_segment_cm, _SAME_CM)
    whole = math.floor((distance - shortest) / tile_cm) if distance > shortest else 0
    return [a0 + direction * k * tile_cm for k in range(1, whole + 1)] + [float(a1)]


def segmented_path(start: Point, target: Point, tile_cm: float = TILE_CM, order: str = "xy",
                   min_segment_cm: float = 1.0) -> list[Point]:
    """Axis by axis like axis_path, with a waypoint after every tile_cm along each axis.

    Waypoints lie at whole tiles from the start along the axis being
    travelled; the axis ends at the target's coordinate. A last piece
    shorter than min_segment_cm is merged into the tile before it.
    """
    if tile_cm <= 0.0:
        raise ValueError(f"tile_cm must be > 0, got {tile_cm}")
    _check_order(order)
    sx, sy = float(start[0]), float(start[1])
    tx, ty = float(target[0]), float(target[1])
    if order == "xy":
        points = [(x, sy) for x in _axis_stops(sx, tx, tile_cm, min_segment_cm)]
        points += [(tx, y) for y in _axis_stops(sy, ty, tile_cm, min_segment_cm)]
    else:
        points = [(sx, y) for y in _axis_stops(sy, ty, tile_cm, min_segment_cm)]
        points += [(x, ty) for x in _axis_stops(sx, tx, tile_cm, min_segment_cm)]
    return _without_repeats((sx, sy), points)


class TileGrid:
    """Occupancy of the field's tiles: cell (i, j) covers [iT, (i+1)T) × [jT, (j+1)T).

    Cells outside the grid count as blocked (the walls). The block_* methods
    mark cells in place and return the cells they newly blocked; copy()
    gives an independent grid.
    """

    def __init__(self, nx: int, ny: int, tile_cm: float = TILE_CM):
        if int(nx) != nx or int(ny) != ny or nx < 1 or ny < 1:
            raise ValueError(f"grid size must be whole tiles >= 1, got {nx} x {ny}")
        if tile_cm <= 0.0:
            raise ValueError(f"tile_cm must be > 0, got {tile_cm}")
        self.nx, self.ny, self.tile_cm = int(nx), int(ny), float(tile_cm)
        self._blocked: set[Cell] = set()

    def copy(self) -> "TileGrid":
        other = TileGrid(self.nx, self.ny, self.tile_cm)
        other._blocked = set(self._blocked)
        return other

    @property
    def blocked(self) -> frozenset[Cell]:
        return frozenset(self._blocked)

    def in_grid(self, i: int, j: int) -> bool:
        return 0 <= i < self.nx and 0 <= j < self.ny

    def is_free(self, i: int, j: int) -> bool:
        return self.in_grid(i, j) and (i, j) not in self._blocked

    def contains(self, x: float, y: float) -> bool:
        """Whether the point lies on the field (walls included)."""
        return 0.0 <= x <= self.nx * self.tile_cm and 0.0 <= y <= self.ny * self.tile_cm

    def cell_of(self, x: float, y: float) -> Cell:
        """The cell holding the point; points off the field map to the nearest border cell."""
        i = min(max(math.floor(x / self.tile_cm), 0), self.nx - 1)
        j = min(max(math.floor(y / self.tile_cm), 0), self.ny - 1)
        return i, j

    def center(self, i: int, j: int) -> Point:
        return (i + 0.5) * self.tile_cm, (j + 0.5) * self.tile_cm

    def _block(self, cells: Iterable[Cell]) -> set[Cell]:
        new = {c for c in cells if self.in_grid(*c) and c not in self._blocked}
        self._blocked |= new
        return new

    def _cell_range(self, lo: float, hi: float, n: int) -> range:
        """Indices of the cells whose open interior meets the closed interval [lo, hi]."""
        first = max(math.floor(lo / self.tile_cm), 0)
        last = min(math.ceil(hi / self.tile_cm) - 1, n - 1)
        return range(first, last + 1)

    def block_cell(self, i: int, j: int) -> set[Cell]:
        return self._block([(i, j)])

    def block_rect(self, x0: float, y0: float, x1: float, y1: float,
                   margin_cm: float = 0.0) -> set[Cell]:
        """Block every cell whose interior overlaps the rectangle grown by margin_cm.

        A cell that only touches the rectangle's edge is not blocked.
        """
        xa, xb = min(x0, x1) - margin_cm, max(x0, x1) + margin_cm
        ya, yb = min(y0, y1) - margin_cm, max(y0, y1) + margin_cm
        return self._block((i, j) for i in self._cell_range(xa, xb, self.nx)
                           for j in self._cell_range(ya, yb, self.ny))

    def block_circle(self, cx: float, cy: float, r: float, margin_cm: float = 0.0) -> set[Cell]:
        """Block every cell that comes closer than r + margin_cm to (cx, cy)."""
        reach = r + margin_cm
        t = self.tile_cm
        cells = []
        for i in self._cell_range(cx - reach, cx + reach, self.nx):
            for j in self._cell_range(cy - reach, cy + reach, self.ny):
                # nearest point of the cell square to the centre
                nx_ = min(max(cx, i * t), (i + 1) * t)
                ny_ = min(max(cy, j * t), (j + 1) * t)
                if math.hypot(nx_ - cx, ny_ - cy) < reach:
                    cells.append((i, j))
        return self._block(cells)

    def mark_obstacle_ahead(self, pose: Pose, distance_cm: float, radius_cm: float = 10.0,
                            margin_cm: float = 0.0, sensor_offset_cm: float = 0.0,
                            cone_half_angle_deg: float = 0.0) -> set[Cell]:
        """Block an obstacle a forward range sensor sees at distance_cm.

        The obstacle is modelled as a disc of radius_cm whose near edge is
        distance_cm beyond the sensor (sensor_offset_cm ahead of the
        rotation centre). With cone_half_angle_deg > 0 the echo may come
        from anywhere across the sensor's cone, so discs are placed along
        the whole arc, no further apart than radius_cm.
        """
        sx, sy = advance(pose.x_cm, pose.y_cm, pose.theta_deg, sensor_offset_cm)
        reach = distance_cm + radius_cm
        arc = 2.0 * math.radians(cone_half_angle_deg) * reach
        n = math.ceil(arc / radius_cm) + 1 if cone_half_angle_deg > 0.0 else 1
        new: set[Cell] = set()
        for k in range(n):
            off_axis = 0.0 if n == 1 else cone_half_angle_deg * (2.0 * k / (n - 1) - 1.0)
            cx, cy = advance(sx, sy, pose.theta_deg + off_axis, reach)
            new |= self.block_circle(cx, cy, radius_cm, margin_cm)
        return new


_STRAIGHT_MOVES = ((1, 0), (0, 1), (-1, 0), (0, -1))
_DIAGONAL_MOVES = ((1, 1), (-1, 1), (-1, -1), (1, -1))


def _heuristic(a: Cell, b: Cell, allow_diagonal: bool) -> float:
    """Manhattan distance in tiles, or octile when diagonal moves are allowed."""
    dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
    if not allow_diagonal:
        return float(dx + dy)
    return float(max(dx, dy) - min(dx, dy)) + math.sqrt(2.0) * min(dx, dy)


def _astar_cells(grid: TileGrid, start: Cell, goal: Cell, allow_diagonal: bool,
                 turn_cost: float) -> Optional[list[Cell]]:
    """Cells from start to goal (both included) of least cost, or None.

    A state is (cell, index of the move that entered it); each tile moved
    costs its length in tiles and each change of direction turn_cost. The
    start cell may be blocked (the robot is in it). Heap ties break on the
    smaller heuristic, then on push order, so the result is deterministic.
    """
    moves = _STRAIGHT_MOVES + (_DIAGONAL_MOVES if allow_diagonal else ())
    start_state = (start, -1)
    best = {start_state: 0.0}
    parent: dict[tuple[Cell, int], tuple[Cell, int]] = {}
    h0 = _heuristic(start, goal, allow_diagonal)
    heap = [(h0, h0, 0, start_state)]
    pushed = 1
    closed = set()
    while heap:
        _, _, _, state = heapq.heappop(heap)
        if state in closed:
            continue
        closed.add(state)
        cell, entered_by = state
        if cell == goal:
            path = [cell]
            while state in parent:
                state = parent[state]
                path.append(state[0])
            return path[::-1]
        for k, (di, dj) in enumerate(moves):
            nxt = (cell[0] + di, cell[1] + dj)
            if not grid.is_free(*nxt):
                continue
            if di and dj and not (grid.is_free(cell[0] + di, cell[1]) and grid.is_free(cell[0], cell[1] + dj)):
                continue  # no cutting a blocked corner
            cost = best[state] + (math.sqrt(2.0) if di and dj else 1.0)
            if entered_by >= 0 and k != entered_by:
                cost += turn_cost
            new_state = (nxt, k)
            if cost < best.get(new_state, math.inf):
                best[new_state] = cost
                parent[new_state] = state
                h = _heuristic(nxt, goal, allow_diagonal)
                heapq.heappush(heap, (cost + h, h, pushed, new_state))
                pushed += 1
    return None


def _merge_collinear(start: Point, points: list[Point]) -> list[Point]:
    """Drop waypoints that lie straight on, and in the direction of, the segment through them."""
    out: list[Point] = []
    previous = start
    for k, p in enumerate(points):
        if k + 1 < len(points):
            q = points[k + 1]
            ax, ay = p[0] - previous[0], p[1] - previous[1]
            bx, by = q[0] - p[0], q[1] - p[1]
            scale = math.hypot(ax, ay) * math.hypot(bx, by)
            if abs(ax * by - ay * bx) <= 1e-9 * scale and ax * bx + ay * by > 0.0:
                continue
        out.append(p)
        previous = p
    return out


def astar_path(grid: TileGrid, start: Point, target: Point, allow_diagonal: bool = False,
               turn_cost: float = 0.01) -> Optional[list[Point]]:
    """Shortest path on the free tiles from the start's cell to the target's cell.

    4-connected with a Manhattan heuristic by default; with allow_diagonal,
    8-connected (no blocked corner cut) with the octile heuristic. A small
    turn_cost (tiles per change of direction) picks, among equally long
    paths, one with the fewest turns. Waypoints are the centres of the cells
    after the start's, collinear ones merged; the target replaces its own
    cell's centre, so each segment stays within the free cells it joins.
    None when the target is off the field, blocked or unreachable.
    """
    if not grid.contains(*target):
        return None
    start_cell = grid.cell_of(*start)
    goal_cell = grid.cell_of(*target)
    if not grid.is_free(*goal_cell):
        return None
    cells = _astar_cells(grid, start_cell, goal_cell, allow_diagonal, turn_cost)
    if cells is None:
        return None
    start_pt = (float(start[0]), float(start[1]))
    points = [grid.center(*c) for c in cells[1:-1]] + [(float(target[0]), float(target[1]))]
    return _merge_collinear(start_pt, _without_repeats(start_pt, points))


def unreachable_reason(grid: TileGrid, target: Point) -> str:
    """Why astar_path found no path to the target on this grid."""
    if not grid.contains(*target):
        return "the target is off the field"
    cell = grid.cell_of(*target)
    if not grid.is_free(*cell):
        return f"the target's tile {list(cell)} is blocked"
    return f"no free tiles lead to the target's tile {list(cell)} ({len(grid.blocked)} tiles blocked)"


def box_corners_cm(center_cm: Point, size_cm: tuple[float, float], angle_deg: float) -> list[Point]:
    """A box's corners in the field frame; angle_deg turns it clockwise (like headings)."""
    hx, hy = size_cm[0] / 2.0, size_cm[1] / 2.0
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    cx, cy = center_cm
    return [(cx + x * c + y * s, cy - x * s + y * c) for x, y in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))]


def block_obstacles(grid: TileGrid, obstacles: list[dict], margin_cm: float) -> None:
    """Block the cells the obstacles (field-file syntax, centres in tiles; a turned box
    by its bounding box) come into."""
    t = grid.tile_cm
    for ob in obstacles:
        (kind, body), = ob.items()
        cx, cy = body["center"][0] * t, body["center"][1] * t
        if kind == "box":
            xs, ys = zip(*box_corners_cm((cx, cy), body["size_cm"], body["angle_deg"]))
            grid.block_rect(min(xs), min(ys), max(xs), max(ys), margin_cm)
        else:
            grid.block_circle(cx, cy, body["radius_cm"], margin_cm)


def _segment_enters_rect(a: Point, b: Point, x0: float, y0: float, x1: float, y1: float) -> bool:
    """Whether the segment ab passes through the open rectangle (Liang–Barsky clipping)."""
    eps = 1e-6
    x0, y0, x1, y1 = x0 + eps, y0 + eps, x1 - eps, y1 - eps
    dx, dy = b[0] - a[0], b[1] - a[1]
    lo, hi = 0.0, 1.0
    for p, q in ((-dx, a[0] - x0), (dx, x1 - a[0]), (-dy, a[1] - y0), (dy, y1 - a[1])):
        if p == 0.0:
            if q < 0.0:
                return False
            continue
        t = q / p
        if p < 0.0:
            lo = max(lo, t)
        else:
            hi = min(hi, t)
        if lo > hi:
            return False
    return hi - lo > 1e-9 or (dx == 0.0 and dy == 0.0 and x0 < a[0] < x1 and y0 < a[1] < y1)


def crosses_blocked(grid: TileGrid, start: Point, path: list[Point], ignore: Iterable[Cell] = ()) -> bool:
    """Whether the path enters a blocked cell (other than the start's, or those in ignore)."""
    cells = grid.blocked - set(ignore) - {grid.cell_of(*start)}
    t = grid.tile_cm
    previous = start
    for p in path:
        if any(_segment_enters_rect(previous, p, i * t, j * t, (i + 1) * t, (j + 1) * t) for i, j in cells):
            return True
        previous = p
    return False

"""Pathfinder modules: `axis`, `segmented`, `astar` (pathfinding_math.py does the planning).

Every pathfinder answers plan(start_cm, target_cm) with a list of waypoints
in cm (excluding the start, ending at the target), or None with
`last_reason` saying why (executive.Pathfinder). `order` is the axis order
("xy"/"yx") of the axis planners, None for A*; the swap_axes avoider reads
it, go_to asks `with_order` for another.
"""
from __future__ import annotations

import math
from typing import Any, Optional

from executive import TILE_CM, Pathfinder, PortError, Setting, Zone, parse_field_size, parse_zones

from .common import DEFAULT_FIELD_TILES, fmt_point
from .pathfinding_math import (ORDERS, Point, TileGrid, astar_path, axis_path, block_obstacles, crosses_blocked,
                               segmented_path, swap_order, unreachable_reason)
from .zones import block_zones, path_conflict, zone_at

class FieldTiles(Setting):
    """A field size [nx, ny], checked at config load as the blackboard's field_size is (executive.parse_field_size)."""

    def coerce(self, value: Any) -> Any:
        value = super().coerce(value)
        try:
            parse_field_size(value, self.name)
        except ValueError as exc:
            raise PortError(str(exc)) from None
        return value


FIELD_TILES_SETTING = FieldTiles("field_tiles", "list", list(DEFAULT_FIELD_TILES), "tiles",
                                 "field size [nx, ny] (targets off it are refused; the A* grid)")
ORDER_SETTING = Setting("order", "str", "xy", "", "which axis first: xy (x then y) or yx", choices=ORDERS)
CLEARANCE_SETTING = Setting("clearance_cm", "float", 12.0, "cm", "how far paths keep from the no-go zones "
                            "(blackboard no_go): half the robot's width (8 cm) plus a margin; a target "
                            "closer than this to a zone is refused", min=0.0, max=100.0)


class _OnField:
    """What every pathfinder here shares: the field size (from the setting until the mission gives
    it), the no-go zones, and a tile grid with the zones' cells and the obstacles the avoider marked."""

    def __init__(self, **settings):
        super().__init__(**settings)
        self._field_tiles = parse_field_size(self.settings["field_tiles"], "field_tiles")
        self.no_go: list[Zone] = []
        self.grid: TileGrid = self._base_grid()
        self._base_cells = self.grid.blocked

    @property
    def field_tiles(self) -> tuple[int, int]:
        return self._field_tiles

    @property
    def clearance_cm(self) -> float:
        return self.settings["clearance_cm"]

    def _known(self, grid: TileGrid) -> None:
        """Block what the planner knows beforehand (A*: its known obstacles)."""

    def _base_grid(self) -> TileGrid:
        grid = TileGrid(*self.field_tiles, TILE_CM)
        self._known(grid)
        block_zones(grid, self.no_go, self.clearance_cm)
        return grid

    def _rebuild(self) -> None:
        """A new base grid (field size, zones), keeping the cells detected on the way."""
        detected = self.grid.blocked - self._base_cells
        self.grid = self._base_grid()
        self._base_cells = self.grid.blocked
        for cell in detected:
            self.grid.block_cell(*cell)

    def set_field(self, field_tiles: tuple[int, int]) -> None:
        if tuple(field_tiles) != tuple(self.field_tiles):
            self._field_tiles = tuple(field_tiles)
            self._rebuild()

    def set_no_go(self, zones) -> None:
        parsed = parse_zones(zones)
        if parsed != self.no_go:
            self.no_go = parsed
            self._rebuild()

    def reset(self) -> None:
        self.no_go = []
        self.grid = self._base_grid()
        self._base_cells = self.grid.blocked

    def refuse_target(self, target: Point) -> Optional[str]:
        """Why the target cannot be reached for the zones (None: it can)."""
        why = zone_at(target, self.no_go, self.clearance_cm)
        return f"the target {fmt_point(target)} {why}" if why else None

    def clear(self, start: Point, path: list[Point]) -> bool:
        """Whether the path keeps its clearance from the zones and crosses no detected obstacle."""
        return (path_conflict(start, path, self.no_go, self.clearance_cm) is None
                and not crosses_blocked(self.grid, start, path, self._base_cells))

    def grid_path(self, start: Point, target: Point) -> Optional[list[Point]]:
        """A* on the grid (zones and detected obstacles blocked), or None with last_reason."""
        why = self.refuse_target(target)
        if why:
            self.last_reason = why
            return None
        path = astar_path(self.grid, start, target, self.settings.get("allow_diagonal", False),
                          self.settings.get("turn_cost", 0.01))
        if path is None:
            self.last_reason = unreachable_reason(self.grid, target)
        return path


class _AxisOrder(_OnField):
    """The axis planners: an `order` setting, and the same planner with the other order.

    The axis path in the planner's order when it is clear of the no-go zones and
    of the obstacles detected so far; else the other order; else a grid search
    (A* on the tiles), each leg of which the planner then walks its own way."""

    @property
    def order(self) -> str:
        return self.settings["order"]

    def with_order(self, order: str) -> Pathfinder:
        if order == self.order:
            return self
        other = type(self)(**{**self.settings, "order": order})
        other.set_field(self.field_tiles)
        other.no_go, other.grid, other._base_cells = self.no_go, self.grid, self._base_cells
        return other

    def axis_plan(self, start: Point, target: Point, order: str) -> list[Point]:
        raise NotImplementedError

    def plan(self, start: Point, target: Point) -> Optional[list[Point]]:
        why = self.refuse_target(target)
        if why:
            self.last_reason = why
            return None
        for order in (self.order, swap_order(self.order)):
            path = self.axis_plan(start, target, order)
            if self.clear(start, path):
                return path
        path = self.grid_path(start, target)
        if path is None:
            return None
        out: list[Point] = []
        for a, b in zip([start] + path[:-1], path):
            out += self.axis_plan(a, b, "xy")
        return out


class AxisPathfinder(_AxisOrder, Pathfinder):
    NAME = "axis"
    DESCRIPTION = ("axis by axis: along x then y (or y then x), one leg per axis (seed design); round "
                   "no-go zones and detected obstacles by the other order or a grid search")
    SETTINGS = (ORDER_SETTING, FIELD_TILES_SETTING, CLEARANCE_SETTING)

    def axis_plan(self, start: Point, target: Point, order: str) -> list[Point]:
        return axis_path(start, target, order)


class SegmentedPathfinder(_AxisOrder, Pathfinder):
    NAME = "segmented"
    DESCRIPTION = ("axis by axis with a waypoint at every tile along each axis (seed design, corrected); "
                   "round no-go zones and detected obstacles by the other order or a grid search")
    SETTINGS = (ORDER_SETTING, FIELD_TILES_SETTING, CLEARANCE_SETTING,
                Setting("min_segment_cm", "float", 1.0, "cm",
                        "a last piece shorter than this joins the tile before", min=0.0, max=TILE_CM))

    @property
    def tile_step_cm(self) -> float:
        return TILE_CM

    def axis_plan(self, start: Point, target: Point, order: str) -> list[Point]:
        return segmented_path(start, target, TILE_CM, order, self.settings["min_segment_cm"])


class ObstacleList(Setting):
    """Obstacles in the field files' syntax (tiles for centres, cm for sizes), checked at config load:

        - box: {center: [5.5, 2.5], size_cm: [20, 20], angle_deg: 0}
        - cylinder: {center: [2.5, 6.5], radius_cm: 8}
    """

    def coerce(self, value: Any) -> Any:
        items = super().coerce(value)
        return [_obstacle(f"{self.name}[{k}]", item) for k, item in enumerate(items)]


def _number(name: str, value: Any, minimum: Optional[float] = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise PortError(f"'{name}' must be a number, got {value!r}")
    if minimum is not None and value < minimum:
        raise PortError(f"'{name}' must be ≥ {minimum:g}, got {value:g}")
    return float(value)


def _pair(name: str, value: Any, minimum: Optional[float] = None) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise PortError(f"'{name}' must be a pair [a, b], got {value!r}")
    return _number(f"{name}[0]", value[0], minimum), _number(f"{name}[1]", value[1], minimum)


def _obstacle(name: str, item: Any) -> dict:
    if not isinstance(item, dict) or len(item) != 1 or next(iter(item)) not in ("box", "cylinder"):
        raise PortError(f"'{name}' must be 'box: {{center, size_cm, angle_deg}}' or "
                        f"'cylinder: {{center, radius_cm}}', got {item!r}")
    kind, body = next(iter(item.items()))
    if not isinstance(body, dict):
        raise PortError(f"'{name}.{kind}' must be a mapping, got {body!r}")
    known = {"box": ("center", "size_cm", "angle_deg"), "cylinder": ("center", "radius_cm")}[kind]
    for key in body:
        if key not in known:
            raise PortError(f"'{name}.{kind}': unknown key '{key}' (known: {', '.join(known)})")
    if "center" not in body:
        raise PortError(f"'{name}.{kind}' needs 'center: [x, y]' in tiles")
    center = _pair(f"{name}.{kind}.center", body["center"])
    if kind == "box":
        if "size_cm" not in body:
            raise PortError(f"'{name}.box' needs 'size_cm: [along x, along y]'")
        return {"box": {"center": list(center), "size_cm": list(_pair(f"{name}.box.size_cm", body["size_cm"], 0.0)),
                        "angle_deg": _number(f"{name}.box.angle_deg", body.get("angle_deg", 0.0))}}
    if "radius_cm" not in body:
        raise PortError(f"'{name}.cylinder' needs 'radius_cm'")
    return {"cylinder": {"center": list(center), "radius_cm": _number(f"{name}.cylinder.radius_cm",
                                                                       body["radius_cm"], 0.0)}}


KNOWN_OBSTACLES_SETTING = ObstacleList(
    "known_obstacles", "list", [], "", "obstacles known beforehand, as in a field file: "
    "{box: {center, size_cm, angle_deg}} or {cylinder: {center, radius_cm}} (centres in tiles)")


class AStarPathfinder(_OnField, Pathfinder):
    NAME = "astar"
    DESCRIPTION = ("A* on the tile grid round the known obstacles, the no-go zones and the obstacles "
                   "detected on the way (waypoints at tile centres)")
    SETTINGS = (
        FIELD_TILES_SETTING,
        KNOWN_OBSTACLES_SETTING,
        Setting("margin_cm", "float", 0.0, "cm", "grow known obstacles by this before blocking tiles "
                "(paths run through tile centres, a tile from an obstacle's tile)", min=0.0, max=100.0),
        CLEARANCE_SETTING,
        Setting("allow_diagonal", "bool", False, "", "8-connected moves (no blocked corner cut)"),
        Setting("turn_cost", "float", 0.01, "tiles",
                "cost of a change of direction (fewest turns among equals)", min=0.0, max=10.0),
    )

    def __init__(self, **settings):
        # a list from Python may not have been through the setting yet
        self.known_obstacles = KNOWN_OBSTACLES_SETTING.coerce(settings.get("known_obstacles", []))
        super().__init__(**settings)

    def _known(self, grid: TileGrid) -> None:
        block_obstacles(grid, self.known_obstacles, self.settings["margin_cm"])

    def plan(self, start: Point, target: Point) -> Optional[list[Point]]:
        return self.grid_path(start, target)

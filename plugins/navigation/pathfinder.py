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

from executive import TILE_CM, Pathfinder, PortError, Setting

from .common import DEFAULT_FIELD_TILES, parse_field_tiles
from .pathfinding_math import (ORDERS, Point, TileGrid, astar_path, axis_path, block_obstacles,
                               segmented_path, unreachable_reason)

FIELD_TILES_SETTING = Setting("field_tiles", "list", list(DEFAULT_FIELD_TILES), "tiles",
                              "field size [nx, ny] (targets off it are refused; the A* grid)")
ORDER_SETTING = Setting("order", "str", "xy", "", "which axis first: xy (x then y) or yx", choices=ORDERS)


class _OnField:
    """What every pathfinder here shares: the field size, from the setting until the mission gives it."""

    def __init__(self, **settings):
        super().__init__(**settings)
        self._field_tiles = parse_field_tiles(self.settings["field_tiles"])

    @property
    def field_tiles(self) -> tuple[int, int]:
        return self._field_tiles

    def set_field(self, field_tiles: tuple[int, int]) -> None:
        self._field_tiles = tuple(field_tiles)


class _AxisOrder(_OnField):
    """The axis planners: an `order` setting, and the same planner with the other order."""

    @property
    def order(self) -> str:
        return self.settings["order"]

    def with_order(self, order: str) -> Pathfinder:
        if order == self.order:
            return self
        other = type(self)(**{**self.settings, "order": order})
        other.set_field(self.field_tiles)
        return other


class AxisPathfinder(_AxisOrder, Pathfinder):
    NAME = "axis"
    DESCRIPTION = "axis by axis: along x then y (or y then x), one leg per axis (seed design)"
    SETTINGS = (ORDER_SETTING, FIELD_TILES_SETTING)

    def plan(self, start: Point, target: Point) -> Optional[list[Point]]:
        return axis_path(start, target, self.order)


class SegmentedPathfinder(_AxisOrder, Pathfinder):
    NAME = "segmented"
    DESCRIPTION = "axis by axis with a waypoint at every tile along each axis (seed design, corrected)"
    SETTINGS = (ORDER_SETTING, FIELD_TILES_SETTING,
                Setting("min_segment_cm", "float", 1.0, "cm",
                        "a last piece shorter than this joins the tile before", min=0.0, max=TILE_CM))

    @property
    def tile_step_cm(self) -> float:
        return TILE_CM

    def plan(self, start: Point, target: Point) -> Optional[list[Point]]:
        return segmented_path(start, target, TILE_CM, self.order, self.settings["min_segment_cm"])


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
    DESCRIPTION = ("A* on the tile grid round the known obstacles and those detected on the way "
                   "(waypoints at tile centres)")
    SETTINGS = (
        FIELD_TILES_SETTING,
        KNOWN_OBSTACLES_SETTING,
        Setting("margin_cm", "float", 0.0, "cm", "grow known obstacles by this before blocking tiles "
                "(paths run through tile centres, a tile from an obstacle's tile)", min=0.0, max=100.0),
        Setting("allow_diagonal", "bool", False, "", "8-connected moves (no blocked corner cut)"),
        Setting("turn_cost", "float", 0.01, "tiles",
                "cost of a change of direction (fewest turns among equals)", min=0.0, max=10.0),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        # a list from Python may not have been through the setting yet
        self.known_obstacles = KNOWN_OBSTACLES_SETTING.coerce(self.settings["known_obstacles"])
        self.grid: TileGrid = self._base_grid()

    def _base_grid(self) -> TileGrid:
        grid = TileGrid(*self.field_tiles, TILE_CM)
        block_obstacles(grid, self.known_obstacles, self.settings["margin_cm"])
        return grid

    def set_field(self, field_tiles: tuple[int, int]) -> None:
        if tuple(field_tiles) == tuple(self.field_tiles):
            return
        detected = self.grid.blocked
        super().set_field(field_tiles)
        self.grid = self._base_grid()
        for cell in detected:
            self.grid.block_cell(*cell)

    def reset(self) -> None:
        self.grid = self._base_grid()

    def plan(self, start: Point, target: Point) -> Optional[list[Point]]:
        path = astar_path(self.grid, start, target, self.settings["allow_diagonal"], self.settings["turn_cost"])
        if path is None:
            self.last_reason = unreachable_reason(self.grid, target)
        return path

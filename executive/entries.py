"""Blackboard entries with a shape: a key a plugin defines the value of (navigation's `no_go`
zones, say), checked where the value is written in a file, before any run.

A plugin declares one with `registry.add_blackboard_entry(BlackboardEntry(...))`; the
loader then checks a mission's initial value of that key (in every file of its includes)
and an instructions file's, and reports a bad one as `FILE:LINE:COL: message` with the
other problems. A value written at run time (a ground station's upload) is the writer's
to check.

The keys several plugins share are defined here, once, with their parsers (plugins cannot
import each other): `field_size` (FIELD_SIZE_KEY, parse_field_size) and `no_go` (NO_GO_KEY,
parse_zones and the zone types; the zones' geometry is navigation's). Every registry has
them (ENGINE_ENTRIES), so they are checked even when no plugin reading them is loaded.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Tuple, Union


@dataclass(frozen=True)
class BlackboardEntry:
    """A blackboard key whose value a plugin defines: `check(value)` raises ValueError saying what
    is wrong (None, "not given", is never checked)."""

    key: str
    type: str          # in words, for `istallion plugins`
    description: str
    check: Callable[[Any], Any]

    def problem(self, value: Any) -> str | None:
        """What is wrong with `value` for this key, in one sentence, or None."""
        if value is None:
            return None
        try:
            self.check(value)
        except (ValueError, TypeError) as exc:
            return str(exc)
        return None

    def describe(self) -> dict:
        return {"key": self.key, "type": self.type, "description": self.description}


# -- the keys the engine itself defines: shared by several plugins, which cannot import each other --------

FIELD_SIZE_KEY = "field_size"   # the field's size [nx, ny], whole tiles (docs/missions.md)
NO_GO_KEY = "no_go"             # zones the robot keeps out of, field frame, cm (docs/missions.md)
# The largest field side, tiles: what a ground station can describe (the link's FIELD_X / FIELD_Y) and
# the bound of every point port in tiles.
MAX_FIELD_TILES = 64

Point = Tuple[float, float]


def _whole_tiles(name: str, value: Any) -> int:
    if (isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value)
            or value != int(value)):
        raise ValueError(f"{name} must be a whole number of tiles, got {value!r}")
    if not 1 <= value <= MAX_FIELD_TILES:
        raise ValueError(f"{name} must be within 1..{MAX_FIELD_TILES} tiles, got {value:g}")
    return int(value)


def parse_field_size(value: Any, name: str = FIELD_SIZE_KEY) -> tuple[int, int]:
    """A field size [nx, ny] as two whole numbers of tiles, 1..MAX_FIELD_TILES, or ValueError saying why."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"{name} must be [nx, ny], two whole numbers of tiles, got {value!r}")
    return _whole_tiles(f"{name}[0]", value[0]), _whole_tiles(f"{name}[1]", value[1])


@dataclass(frozen=True)
class ZoneCircle:
    center: Point
    radius_cm: float

    def describe(self) -> str:
        return f"circle at ({self.center[0]:.1f}, {self.center[1]:.1f}) cm, radius {self.radius_cm:g} cm"


@dataclass(frozen=True)
class ZonePolygon:
    vertices: tuple[Point, ...]

    def describe(self) -> str:
        return f"polygon of {len(self.vertices)} vertices from ({self.vertices[0][0]:.1f}, {self.vertices[0][1]:.1f}) cm"


Zone = Union[ZoneCircle, ZonePolygon]


def _number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def _point(where: str, value: Any) -> Point:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"{where} must be a point [x, y] in cm, got {value!r}")
    return _number(f"{where}[0]", value[0]), _number(f"{where}[1]", value[1])


def _area(vertices) -> float:
    return 0.5 * sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(vertices, vertices[1:] + vertices[:1]))


def parse_zone(where: str, item: Any) -> Zone:
    """One zone of the contract, or ValueError saying what is wrong (where: e.g. "no_go[2]")."""
    if not isinstance(item, dict) or len(item) != 1 or next(iter(item)) not in ("circle", "polygon"):
        raise ValueError(f"{where} must be {{circle: {{center: [x, y], radius_cm: r}}}} or "
                         f"{{polygon: [[x, y], ...]}} (cm), got {item!r}")
    kind, body = next(iter(item.items()))
    if kind == "circle":
        if not isinstance(body, dict) or set(body) != {"center", "radius_cm"}:
            raise ValueError(f"{where}.circle needs exactly 'center' and 'radius_cm', got {body!r}")
        radius = _number(f"{where}.circle.radius_cm", body["radius_cm"])
        if radius <= 0.0:
            raise ValueError(f"{where}.circle.radius_cm must be > 0, got {radius:g}")
        return ZoneCircle(_point(f"{where}.circle.center", body["center"]), radius)
    if not isinstance(body, (list, tuple)) or len(body) < 3:
        raise ValueError(f"{where}.polygon needs 3 vertices or more, got {body!r}")
    vertices = tuple(_point(f"{where}.polygon[{k}]", v) for k, v in enumerate(body))
    if abs(_area(vertices)) < 1e-9:
        raise ValueError(f"{where}.polygon has no area (its vertices are on one line)")
    return ZonePolygon(vertices)


def parse_zones(value: Any, name: str = NO_GO_KEY) -> list[Zone]:
    """The no-go zones (None: none), or ValueError naming the bad item.

    The contract (a mission's blackboard, an instructions file, a MAVLink fence upload): a list
    of zones in the field frame, in cm, each {"circle": {"center": [x, y], "radius_cm": r}} or
    {"polygon": [[x, y], [x, y], [x, y], ...]} (3 vertices or more, not on one line).
    """
    if value is None:
        return []
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"{name} must be a list of zones, got {value!r}")
    zones, problems = [], []
    for k, item in enumerate(value):
        try:
            zones.append(parse_zone(f"{name}[{k}]", item))
        except ValueError as exc:   # every bad zone at once, in one line
            problems.append(str(exc))
    if problems:
        raise ValueError("; ".join(problems))
    return zones


# The engine's own entries: every registry has them, so they are checked with or without the plugins that
# read them (navigation, launcher, corrector, localization, the MAVLink link).
ENGINE_ENTRIES = (
    BlackboardEntry(FIELD_SIZE_KEY, f"[nx, ny], whole tiles 1..{MAX_FIELD_TILES}",
                    "the field's size in tiles (the simulated field's or the instructions' replaces the "
                    "mission's)", parse_field_size),
    BlackboardEntry(NO_GO_KEY, "list of zones (cm, field frame)",
                    "zones the robot keeps out of: {circle: {center: [x, y], radius_cm: r}} or "
                    "{polygon: [[x, y], [x, y], [x, y], ...]}", parse_zones),
)

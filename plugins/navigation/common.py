"""Pieces the navigation modules and behaviours share: settings with their
defaults, a point port checked against the field, the field's size (its parser is the
engine's `parse_field_size`, bounded by `MAX_FIELD_TILES`, the largest field the
ground-station link can describe).
"""
from __future__ import annotations

from typing import Any, Optional

from executive import MAX_FIELD_TILES, REQUIRED, TILE_CM, Port

DEFAULT_FIELD_TILES = (12, 12)


def field_point(name: str, description: str, default: Any = REQUIRED, points: bool = False) -> Port:
    """A point (or list of points) in tiles: off every field (negative, beyond
    MAX_FIELD_TILES) or outside the mission's `field_size` is rejected when the
    mission loads; the run checks it against the actual field (off_field())."""
    return Port(name, "points" if points else "point", default, "tiles", description,
                min=0.0, max=float(MAX_FIELD_TILES), within="field_size")


FIELD_TILES_PORT = Port("field_tiles", "any", None, "tiles",
                        "field size [nx, ny]; null: the pathfinder's field_tiles setting. "
                        "Give \"${field_size}\" to use the map information")


def off_field(point_cm: tuple[float, float], field_tiles: tuple[int, int],
              tile_cm: float = TILE_CM) -> Optional[str]:
    """Why a point is not on the field (walls included), or None when it is."""
    x, y = point_cm
    w, h = field_tiles[0] * tile_cm, field_tiles[1] * tile_cm
    if 0.0 <= x <= w and 0.0 <= y <= h:
        return None
    return (f"[{x / tile_cm:g}, {y / tile_cm:g}] tiles is outside the "
            f"{field_tiles[0]} x {field_tiles[1]} tile field")


def fmt_point(point_cm: tuple[float, float], tile_cm: float = TILE_CM) -> str:
    """A point for messages: tiles and centimetres."""
    return (f"[{point_cm[0] / tile_cm:.2f}, {point_cm[1] / tile_cm:.2f}] tiles "
            f"({point_cm[0]:.1f}, {point_cm[1]:.1f} cm)")

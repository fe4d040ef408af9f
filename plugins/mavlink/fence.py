"""Fence items (MAV_MISSION_TYPE_FENCE) as no-go zones. Pure, no I/O.

A fence upload holds exclusion zones only (the field's walls already keep the
robot in): MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION (5002), param1 = the
polygon's vertex count, one item per vertex in order; and
MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION (5004), param1 = radius in metres, x/y the
centre.  Positions are in MAV_FRAME_LOCAL_NED (as waypoints: NED x = field y)
or a global frame when the field has a geographic origin.  Inclusion zones
and return points are refused (MAV_MISSION_UNSUPPORTED).

The zones are the shared contract of blackboard `no_go` (field cm):
    {"circle": {"center": [x, y], "radius_cm": r}}  or  {"polygon": [[x, y], ...]}  (>= 3 vertices)
"""
from __future__ import annotations

from .mission import (MAV_MISSION_INVALID_PARAM1, MAV_MISSION_UNSUPPORTED, ItemRejected,
                      waypoint_xy, encode_item)

FENCE_RETURN_POINT = 5000
FENCE_POLYGON_INCLUSION = 5001
FENCE_POLYGON_EXCLUSION = 5002
FENCE_CIRCLE_INCLUSION = 5003
FENCE_CIRCLE_EXCLUSION = 5004
REFUSED = {FENCE_RETURN_POINT: "a fence return point", FENCE_POLYGON_INCLUSION: "an inclusion polygon",
           FENCE_CIRCLE_INCLUSION: "an inclusion circle"}
MAX_POLYGON = 64
MAX_RADIUS_M = 100.0


def decode_fence_item(command: int, frame: int, param1: float, x, y, *, is_int: bool, xy_mode: str = "auto",
                      field_cm=None, origin=None) -> dict:
    """The record of one fence item (a vertex or a circle, field cm), or ItemRejected."""
    if command in REFUSED:
        raise ItemRejected(MAV_MISSION_UNSUPPORTED, f"{REFUSED[command]} (fence command {command}) is not "
                           "supported: only exclusion polygons (5002) and circles (5004)")
    if command not in (FENCE_POLYGON_EXCLUSION, FENCE_CIRCLE_EXCLUSION):
        raise ItemRejected(MAV_MISSION_UNSUPPORTED, f"fence command {command} is not a fence item")
    x_cm, y_cm, where = waypoint_xy(frame, x, y, is_int, xy_mode, field_cm, origin)
    record = {"x_cm": round(x_cm, 4), "y_cm": round(y_cm, 4), **where}
    if command == FENCE_CIRCLE_EXCLUSION:
        if not 0.0 < param1 <= MAX_RADIUS_M:
            raise ItemRejected(MAV_MISSION_INVALID_PARAM1,
                               f"fence circle radius {param1:g} m outside (0, {MAX_RADIUS_M:g}]")
        return {"kind": "fence_circle", "radius_cm": round(param1 * 100.0, 4), **record}
    n = round(param1)
    if n != param1 or not 3 <= n <= MAX_POLYGON:
        raise ItemRejected(MAV_MISSION_INVALID_PARAM1,
                           f"fence polygon vertex count {param1:g} is not a whole number 3..{MAX_POLYGON}")
    return {"kind": "fence_vertex", "vertices": int(n), **record}


def zones(records: list[dict]) -> list[dict]:
    """The no-go zones of a whole fence upload, or ItemRejected (MAV_MISSION_INVALID_PARAM1) when
    a polygon's vertices are not its param1 consecutive items."""
    out, i = [], 0
    while i < len(records):
        r = records[i]
        if r["kind"] == "fence_circle":
            out.append({"circle": {"center": [r["x_cm"], r["y_cm"]], "radius_cm": r["radius_cm"]}})
            i += 1
            continue
        n = r["vertices"]
        group = records[i:i + n]
        if len(group) < n or any(g["kind"] != "fence_vertex" or g["vertices"] != n for g in group):
            raise ItemRejected(MAV_MISSION_INVALID_PARAM1,
                               f"fence item {i} starts a polygon of {n} vertices, but items {i}..{i + n - 1} "
                               "are not its vertices (each with param1 = the same count)")
        out.append({"polygon": [[g["x_cm"], g["y_cm"]] for g in group]})
        i += n
    return out


def encode_fence_item(record: dict, *, as_int: bool) -> dict:
    """MISSION_ITEM(_INT) fields of a fence record (its position as a waypoint's, param1 its own)."""
    f = encode_item({**record, "kind": "waypoint"}, as_int=as_int)
    if record["kind"] == "fence_circle":
        f.update(command=FENCE_CIRCLE_EXCLUSION, param1=record["radius_cm"] / 100.0)
    else:
        f.update(command=FENCE_POLYGON_EXCLUSION, param1=float(record["vertices"]))
    return f

"""Field frame <-> MAVLink local NED, as pure functions (plugins/mavlink/README.md).

Field frame (docs/conventions.md): centimetres, x east, y north, heading in degrees
clockwise from north.  MAVLink MAV_FRAME_LOCAL_NED: metres, x north, y east,
z down, yaw in radians clockwise from north (seen from above).  So

    NED x = field y,   NED y = field x,   NED yaw = field heading.

MISSION_ITEM_INT carries local x/y as metres * 1e4 (the MAVLink definition of
the INT form for local frames).  MAVProxy 1.8 multiplies x/y by 1e7 for every
command with a location, whatever the frame; `decode_local_xy` tells the two
apart by the field (see int_xy_scale).
"""
from __future__ import annotations

import math

from executive import wrap360

LOCAL_INT_SCALE = 1e4      # MISSION_ITEM_INT x/y in a local frame: metres * 1e4
MAVPROXY_INT_SCALE = 1e7   # what MAVProxy 1.8 applies to every located command
# "auto" reads 1e7 only when the point read as 1e4 lies outside the field and read
# as 1e7 at least this far inside every wall (no robot centre is nearer a wall).
# Read as 1e7, any coordinate of a field point (<= 64 tiles, 19.5 m) is within
# 2 cm of a wall, so a true MAVLink point is never re-read unless it lies 50 m or
# more out on both axes; a MAVProxy point nearer a wall than this is refused.
WALL_MARGIN_CM = 5.0


def field_to_ned_m(x_cm: float, y_cm: float) -> tuple[float, float]:
    """(north, east) in metres of a field point (x east, y north, cm)."""
    return y_cm / 100.0, x_cm / 100.0


def ned_m_to_field(north_m: float, east_m: float) -> tuple[float, float]:
    """Field point (x_cm, y_cm) of a local NED (north, east) in metres."""
    return east_m * 100.0, north_m * 100.0


def field_to_mission_int(x_cm: float, y_cm: float) -> tuple[int, int]:
    """MISSION_ITEM_INT (x, y) for MAV_FRAME_LOCAL_NED: NED metres * 1e4."""
    north, east = field_to_ned_m(x_cm, y_cm)
    return int(round(north * LOCAL_INT_SCALE)), int(round(east * LOCAL_INT_SCALE))


def int_xy_scale(x: int, y: int, mode: str = "auto", field_cm: tuple[float, float] | None = None) -> float:
    """The factor a local MISSION_ITEM_INT x/y was multiplied by.

    mode "1e4" (MAVLink), "1e7" (MAVProxy 1.8) or "auto": 1e4, unless the point
    read as 1e4 lies outside the field (width, height in cm) and read as 1e7
    at least WALL_MARGIN_CM inside every wall.  Without a field "auto" is 1e4.
    """
    if mode == "1e4":
        return LOCAL_INT_SCALE
    if mode == "1e7":
        return MAVPROXY_INT_SCALE
    if mode != "auto":
        raise ValueError(f"xy scale mode is 'auto', '1e4' or '1e7', got {mode!r}")
    if field_cm is None:
        return LOCAL_INT_SCALE

    def inside(scale: float, margin: float) -> bool:
        x_cm, y_cm = ned_m_to_field(x / scale, y / scale)
        return margin <= x_cm <= field_cm[0] - margin and margin <= y_cm <= field_cm[1] - margin

    mavproxy = inside(MAVPROXY_INT_SCALE, WALL_MARGIN_CM) and not inside(LOCAL_INT_SCALE, 0.0)
    return MAVPROXY_INT_SCALE if mavproxy else LOCAL_INT_SCALE


def decode_local_xy(x: int, y: int, mode: str = "auto",
                    field_cm: tuple[float, float] | None = None) -> tuple[float, float]:
    """Field point (x_cm, y_cm) of a LOCAL_NED MISSION_ITEM_INT's x/y."""
    scale = int_xy_scale(x, y, mode, field_cm)
    return ned_m_to_field(x / scale, y / scale)


def heading_to_yaw(theta_deg: float) -> float:
    """NED yaw in radians, (-pi, pi], of a field heading in degrees."""
    w = wrap360(theta_deg)
    if w > 180.0:
        w -= 360.0
    return math.radians(w)


def yaw_to_heading(yaw_rad: float) -> float:
    """Field heading in degrees [0, 360) of a NED yaw in radians."""
    return wrap360(math.degrees(yaw_rad))


def field_velocity_to_ned(vx_cm_s: float, vy_cm_s: float) -> tuple[float, float]:
    """(v_north, v_east) in m/s of a field velocity (vx east, vy north, cm/s)."""
    return field_to_ned_m(vx_cm_s, vy_cm_s)

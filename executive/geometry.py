"""Field conventions (docs/conventions.md) as pure functions: poses, headings, tiles.

Heading is in degrees, 0 = +y (north), clockwise positive, kept in [0, 360).
Straight motion of distance d: x += d*sin(theta), y += d*cos(theta).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

TILE_CM = 30.48


def wrap360(deg: float) -> float:
    """Heading in [0, 360)."""
    w = math.fmod(deg, 360.0)
    if w < 0.0:
        w += 360.0
    # fmod of a tiny negative number can round to exactly 360.0
    return 0.0 if w >= 360.0 else w


def wrap180(deg: float) -> float:
    """Angle difference in (-180, 180]."""
    w = wrap360(deg)
    return w - 360.0 if w > 180.0 else w


def bearing_deg(dx: float, dy: float) -> float:
    """Heading that points along (dx, dy) in the field frame."""
    return wrap360(math.degrees(math.atan2(dx, dy)))


def advance(x: float, y: float, theta_deg: float, d: float) -> tuple[float, float]:
    """Point reached after a straight move of d from (x, y) at heading theta."""
    t = math.radians(theta_deg)
    return x + d * math.sin(t), y + d * math.cos(t)


def turn_about(px: float, py: float, cx: float, cy: float, dtheta_deg: float) -> tuple[float, float]:
    """Point (px, py) turned by dtheta (clockwise positive, as headings) about (cx, cy)."""
    return turn_all_about(((px, py),), cx, cy, dtheta_deg)[0]


def turn_all_about(points, cx: float, cy: float, dtheta_deg: float) -> list[tuple[float, float]]:
    """Points turned by dtheta (clockwise positive, as headings) about (cx, cy), the angle's
    cosine and sine taken once."""
    a = math.radians(dtheta_deg)
    cos_a, sin_a = math.cos(a), math.sin(a)
    out = []
    for px, py in points:
        dx, dy = px - cx, py - cy
        # a heading turned clockwise by a: (sin t, cos t) -> (sin(t+a), cos(t+a))
        out.append((cx + dx * cos_a + dy * sin_a, cy - dx * sin_a + dy * cos_a))
    return out


# -- the two colour sensors (robot.Geometry: colour_behind_cm, colour_separation_cm) -------------
# They sit behind_cm behind the axle centre along the heading and separation_cm apart across it,
# the left one at -separation/2 (to the robot's left), the right one at +separation/2.

def _lateral_side(sensor: str) -> float:
    if sensor not in ("left", "right"):
        raise ValueError(f"sensor must be 'left' or 'right', got {sensor!r}")
    return 1.0 if sensor == "right" else -1.0


def colour_sensor_position(x: float, y: float, heading_deg: float, behind_cm: float, separation_cm: float,
                           sensor: str) -> tuple[float, float]:
    """Where a colour sensor is when the axle centre is at (x, y) with this heading."""
    t = math.radians(heading_deg)
    lateral = 0.5 * separation_cm * _lateral_side(sensor)
    return (x - behind_cm * math.sin(t) + lateral * math.cos(t),
            y - behind_cm * math.cos(t) - lateral * math.sin(t))


def centre_across_line(line_cm: float, line_axis: str, heading_deg: float, behind_cm: float,
                       separation_cm: float, sensor: str) -> float:
    """The axle centre's coordinate across a gridline at the moment `sensor` is on it: its x for
    the line x = line_cm (line_axis "x"), its y for y = line_cm ("y")."""
    if line_axis not in ("x", "y"):
        raise ValueError(f"line_axis must be 'x' or 'y', got {line_axis!r}")
    side = _lateral_side(sensor)
    t = math.radians(heading_deg)
    forward = (math.sin(t), math.cos(t))
    right = (math.cos(t), -math.sin(t))
    k = 0 if line_axis == "x" else 1
    # sensor = centre - behind*forward + side*(separation/2)*right, and sensor[k] = line
    offset = -behind_cm * forward[k] + side * 0.5 * separation_cm * right[k]
    return line_cm - offset


@dataclass(frozen=True)
class Pose:
    x_cm: float = 0.0
    y_cm: float = 0.0
    theta_deg: float = 0.0

    def as_dict(self, ndigits: int = 4) -> dict:
        return {"x_cm": round(self.x_cm, ndigits), "y_cm": round(self.y_cm, ndigits),
                "theta_deg": round(self.theta_deg, ndigits)}

    def distance_to(self, other: "Pose") -> float:
        return math.hypot(self.x_cm - other.x_cm, self.y_cm - other.y_cm)

    def heading_error_to(self, other: "Pose") -> float:
        return wrap180(self.theta_deg - other.theta_deg)


def pose_error(true: dict | None, est: dict | None) -> tuple[float, float] | None:
    """(position cm, |heading| deg) between two poses given as dicts, or None if one is missing."""
    if not true or not est:
        return None
    t, e = Pose(**true), Pose(**est)
    return round(t.distance_to(e), 4), round(abs(e.heading_error_to(t)), 4)


def tiles_to_cm(point, tile_cm: float = TILE_CM) -> tuple[float, float]:
    """A point in tile units ([2, 3]) as centimetres."""
    return float(point[0]) * tile_cm, float(point[1]) * tile_cm


def corner_transform(corner: int, size_tiles: tuple[int, int], tile_cm: float = TILE_CM):
    """Map a pose in corner-local coordinates to the field frame.

    Corner-local: the corner's walls are the local x=0 and y=0 lines, with the
    field on the positive side, as if the robot were in corner 0. Corners are
    0 lower-left, 1 lower-right, 2 upper-right, 3 upper-left; each is the
    previous one turned 90 degrees counter-clockwise (heading -90).
    Returns a function Pose -> Pose.
    """
    if corner not in (0, 1, 2, 3):
        raise ValueError(f"corner must be 0..3, got {corner}")
    w = size_tiles[0] * tile_cm
    h = size_tiles[1] * tile_cm

    def to_field(p: Pose) -> Pose:
        x, y = p.x_cm, p.y_cm
        if corner == 0:
            fx, fy = x, y
        elif corner == 1:
            fx, fy = w - y, x
        elif corner == 2:
            fx, fy = w - x, h - y
        else:
            fx, fy = y, h - x
        return Pose(fx, fy, wrap360(p.theta_deg - 90.0 * corner))

    return to_field

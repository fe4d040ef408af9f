"""Two-sensor gridline correction (docs/conventions.md, Formulas).

Two colour sensors sit behind_cm behind the rotation centre (along the
heading) and separation_cm apart across it, symmetric: the left sensor at
lateral offset -c/2 (to the robot's left), the right one at +c/2. The robot
drives straight along a field axis (nominal heading 0, 90, 180 or 270) and
both sensors cross the same gridline, which is perpendicular to that axis.

Heading error: if the robot is turned clockwise of the axis by eps, the left
sensor is c*sin(eps) further along the axis than the right one. The centre
then travels s along its heading between the two hits, covering s*cos(eps)
along the axis, so tan(eps) = s/c: eps = atan(s/c), not asin (asin would be
right for a distance measured along the axis, which odometry does not give).

Sign convention: true heading = nominal axis heading + eps (clockwise
positive). s is the centre travel along the heading between the first and
the second hit, positive when driving forward, negative when reversing.
Left sensor first while driving forward -> eps > 0 (robot turned clockwise,
i.e. to the right of the axis).
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import NamedTuple

from executive import centre_across_line, wrap360

_SENSORS = ("left", "right")


def _check_sensor(name: str, which: str) -> float:
    """+1 for the right sensor, -1 for the left one (lateral side)."""
    if which not in _SENSORS:
        raise ValueError(f"{name} must be 'left' or 'right', got {which!r}")
    return 1.0 if which == "right" else -1.0


def heading_error_deg(s_cm: float, c_cm: float, first: str = "left") -> float:
    """Heading error eps (degrees) so that true heading = nominal axis heading + eps.

    s_cm: signed centre travel between the first and the second sensor hitting
    the line (forward positive). c_cm: lateral sensor separation. first: which
    sensor hit the line first. Within (-90, 90).
    """
    if not (c_cm > 0.0):
        raise ValueError(f"sensor separation must be > 0 cm, got {c_cm}")
    side = _check_sensor("first", first)
    # left first while driving forward means the left sensor leads: turned clockwise
    return -side * math.degrees(math.atan(s_cm / c_cm))


def nearest_axis_heading(theta_deg: float) -> float:
    """The field axis heading (0, 90, 180 or 270) nearest to theta."""
    return wrap360(90.0 * round(wrap360(theta_deg) / 90.0))


def line_axis_for_heading(theta_deg: float) -> str:
    """Which gridlines a robot driving along this heading crosses: "y" (y = const)
    when driving north/south, "x" (x = const) when driving east/west."""
    return "y" if nearest_axis_heading(theta_deg) in (0.0, 180.0) else "x"


def nearest_gridline(coord_cm: float, tile_cm: float, n_tiles: int) -> float:
    """Coordinate of the gridline nearest coord: k*tile for k in 1 .. n_tiles-1.

    Walls (k = 0 and k = n_tiles) are not gridlines; coordinates beyond the
    outer gridlines map to them. The caller decides whether the distance is
    small enough to trust the match.
    """
    if not (tile_cm > 0.0):
        raise ValueError(f"tile size must be > 0 cm, got {tile_cm}")
    if n_tiles < 2:
        raise ValueError(f"a field of {n_tiles} tiles has no gridlines")
    k = min(max(round(coord_cm / tile_cm), 1), n_tiles - 1)
    return k * tile_cm


@dataclass(frozen=True)
class LineFix:
    theta_deg: float   # corrected (true) heading
    coord_cm: float    # corrected centre coordinate across the line
    line_axis: str     # "x" (coord is x) or "y" (coord is y)


def line_fix(theta_est_deg: float, s_cm: float, first: str, line_coord_cm: float,
             behind_cm: float, separation_cm: float) -> LineFix:
    """Heading and across-line coordinate at the second sensor's hit.

    theta_est_deg: the estimated heading (only its nearest axis is used);
    line_coord_cm: the known position of the crossed line (e.g. from
    nearest_gridline of the estimated sensor position).
    """
    nominal = nearest_axis_heading(theta_est_deg)
    theta = wrap360(nominal + heading_error_deg(s_cm, separation_cm, first))
    second = "right" if first == "left" else "left"
    axis = line_axis_for_heading(nominal)
    coord = centre_across_line(line_coord_cm, axis, theta, behind_cm, separation_cm, second)
    return LineFix(theta, coord, axis)


# -- the odometer record and the robot's geometry ------------------------------------

class OdoState(NamedTuple):
    """One cycle of the odometer record (a NamedTuple: one is made every cycle, and a
    tuple is made several times faster than a frozen dataclass)."""
    t: float
    x: float
    y: float
    h: float        # unwrapped heading
    travel: float   # signed centre travel (forward positive)


def interpolate_state(states: list[OdoState], times: list[float], t: float) -> OdoState | None:
    """The recorded state at time t (linear between cycles); None outside the record."""
    if not states or t < times[0] or t > times[-1]:
        return None
    i = bisect.bisect_left(times, t)
    if times[i] == t:
        return states[i]
    a, b = states[i - 1], states[i]
    u = (t - a.t) / (b.t - a.t)
    return OdoState(t, a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), a.h + u * (b.h - a.h),
                    a.travel + u * (b.travel - a.travel))

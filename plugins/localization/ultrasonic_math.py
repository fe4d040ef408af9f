"""Ultrasonic corner localization (docs/conventions.md, Formulas), in the corner-local frame.

Corner-local frame: as if in corner 0, the walls are the lines x = 0 (west)
and y = 0 (south), the field is on the positive side, and the robot stands
on the corner tile's diagonal x = y. Headings follow docs/conventions.md (0 = north,
clockwise positive). By symmetry about the diagonal, the set of headings at
which the sensor sees a wall (reading below a threshold) is one arc centred
on 225 deg (facing the corner), and the open arc is centred on 45 deg.

Procedure (first rotation clockwise, the original design):

- falling edge: start facing the open field, rotate clockwise until the wall
  appears -> alpha; rotate counter-clockwise until the wall appears
  again -> beta. The counter-clockwise sweep from alpha to beta covers the
  open arc, bisected by true 45 deg.
- rising edge: start facing the wall, rotate clockwise until it disappears
  -> alpha; rotate counter-clockwise until it disappears again -> beta. The
  sweep covers the wall arc, bisected by true 225 deg.

With the first rotation counter-clockwise the reverse rotation is clockwise;
the bisectors are the same. The swept arc is measured in the direction the
robot actually turned, never as the shorter arc: it often exceeds 180 deg
(the rising-edge wall arc always does when the wall arc is a single arc).
Validity: the wall-seen headings form one arc (threshold above the distance
to the corner along the diagonal), or, for the falling edge, the rotation
starts in the open arc around 45 deg.
"""
from __future__ import annotations

import math

from executive import wrap180, wrap360

EDGE_BISECTOR_DEG = {"falling": 45.0, "rising": 225.0}
_DIRECTIONS = ("cw", "ccw")
_MIN_ARC_DEG = 1e-9


def swept_arc_midpoint(start_deg: float, end_deg: float, direction: str) -> float:
    """Midpoint of the arc swept turning from start to end in ``direction``.

    ``direction`` "cw" means the heading increased, "ccw" that it decreased.
    The swept length is in (0, 360); start == end is rejected because the
    sweep could have been nothing or a full turn.
    """
    if direction not in _DIRECTIONS:
        raise ValueError(f"direction must be 'cw' or 'ccw', got {direction!r}")
    sign = 1.0 if direction == "cw" else -1.0
    length = wrap360(sign * (end_deg - start_deg))
    if length < _MIN_ARC_DEG or 360.0 - length < _MIN_ARC_DEG:
        raise ValueError(f"edges coincide (alpha={start_deg}, beta={end_deg}): no swept arc")
    return wrap360(start_deg + sign * 0.5 * length)


def heading_correction(alpha_deg: float, beta_deg: float, edge: str,
                       first_direction: str = "cw") -> float:
    """Heading correction dtheta (degrees, in (-180, 180]): theta_true = theta_odo + dtheta.

    alpha_deg, beta_deg: odometer headings at the edge of the first and of the
    reverse rotation. edge: "falling" (wall appears) or "rising" (wall
    disappears). first_direction: "cw" (reverse rotation counter-clockwise)
    or "ccw" (reverse rotation clockwise). dtheta = B - midpoint of the arc
    swept by the reverse rotation from alpha to beta, with B = 45 deg for the
    falling edge and 225 deg for the rising edge.
    """
    if edge not in EDGE_BISECTOR_DEG:
        raise ValueError(f"edge must be 'falling' or 'rising', got {edge!r}")
    if first_direction not in _DIRECTIONS:
        raise ValueError(f"first_direction must be 'cw' or 'ccw', got {first_direction!r}")
    reverse = "ccw" if first_direction == "cw" else "cw"
    midpoint = swept_arc_midpoint(alpha_deg, beta_deg, reverse)
    return wrap180(EDGE_BISECTOR_DEG[edge] - midpoint)


_WALLS = ("west", "south")


def coordinate_from_wall_reading(reading_cm: float, heading_deg: float, wall: str,
                                 sensor_offset_cm: float = 0.0) -> float:
    """Robot centre's distance from a corner wall, from one ultrasonic reading.

    reading_cm: distance measured along the (true) heading from the sensor,
    which sits sensor_offset_cm in front of the rotation centre on the
    heading line. wall "west" (x = 0) gives the centre's x, "south" (y = 0)
    its y. The heading must point toward that wall; the reading is the ray
    length, not the perpendicular distance, so an oblique heading is fine.
    """
    if wall not in _WALLS:
        raise ValueError(f"wall must be 'west' or 'south', got {wall!r}")
    t = math.radians(heading_deg)
    # component of the heading toward the wall (west: -x, south: -y)
    toward = -math.sin(t) if wall == "west" else -math.cos(t)
    if toward <= 1e-9:
        raise ValueError(f"heading {heading_deg} deg does not point at the {wall} wall")
    return (reading_cm + sensor_offset_cm) * toward


def position_from_walls(dist_west_cm: float, dist_south_cm: float,
                        sensor_offset_cm: float = 0.0) -> tuple[float, float]:
    """Corner-local (x, y) of the rotation centre from two readings.

    dist_west_cm is read facing west (true heading 270), dist_south_cm facing
    south (true heading 180), sensor sensor_offset_cm ahead of the centre.
    """
    x = coordinate_from_wall_reading(dist_west_cm, 270.0, "west", sensor_offset_cm)
    y = coordinate_from_wall_reading(dist_south_cm, 180.0, "south", sensor_offset_cm)
    return x, y


def local_heading_to_field(heading_deg: float, corner: int) -> float:
    """A corner-local heading in the field frame (each corner is the previous turned -90 deg)."""
    return wrap360(heading_deg - 90.0 * corner)

"""Light localization at a gridline crossing (SPEC §3).

The robot turns a full circle in place near a gridline crossing, which is
the local origin here: the line x = 0 runs north-south ("vertical"), the
line y = 0 east-west ("horizontal"). A colour sensor sits sensor_distance_cm
from the rotation centre at bearing sensor_bearing_deg on the robot (0 =
straight ahead, clockwise positive, 180 = behind the axle), so for a robot
heading theta the sensor is at centre + d*(sin phi, cos phi), phi = theta +
sensor_bearing. It records the odometer heading at each of the four line
crossings.

Geometry used (true frame):
- the sensor is on the far side of the x = 0 line over an arc of sensor
  bearings of width theta_y = 2*acos(|x|/d) <= 180 (the smaller arc between
  the two crossings of that line), centred on the bearing that points at the
  line: 90 if x < 0, 270 if x > 0. So |x| = d*cos(theta_y/2) and
  x = -d*cos(theta_y/2)*sin(bisector). Likewise for y = 0 with the bisector
  at 0 (y < 0) or 180 (y > 0): y = -d*cos(theta_x/2)*cos(bisector). In the
  third quadrant this is SPEC's x = -d*cos(theta_y/2), y = -d*cos(theta_x/2).
- both bisectors are fixed (90/270, 0/180) whatever the position, so their
  offsets from where the odometer puts them give the heading correction;
  only the axis (mod 180) is known, the odometer picks the branch.

Validity: four crossings need d > |x| and d > |y|; the odometer heading must
be within 45 deg of the truth to tell the x = 0 pair from the y = 0 pair
(the correction is returned in (-90, 90]). When the crossing lies inside
the sensor circle (x^2 + y^2 < d^2) the crossings alternate x, y, x, y
around the circle; outside it (still with d > |x|, |y|) they do not, which
is why the pairing is chosen by fit rather than by order.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from executive.geometry import wrap180, wrap360


@dataclass(frozen=True)
class LightFix:
    """Rotation centre relative to the crossing and heading correction.

    theta_true = theta_odo + dtheta_deg. pair_mismatch_deg is how far the two
    lines' heading corrections disagree (0 for perfect data).
    """
    x_cm: float
    y_cm: float
    dtheta_deg: float
    pair_mismatch_deg: float = 0.0


def _wrap90(deg: float) -> float:
    """Axis difference (mod 180) in (-90, 90]."""
    w = math.fmod(deg, 180.0)
    if w <= -90.0:
        w += 180.0
    elif w > 90.0:
        w -= 180.0
    return w


@dataclass(frozen=True)
class _Pair:
    small_arc_deg: float   # smaller arc between the two crossings, in [0, 180]
    bisector_deg: float    # bisector of that smaller arc (sensor bearing, odometer frame)


def _pair(a: float, b: float) -> _Pair:
    delta = wrap180(b - a)
    return _Pair(abs(delta), wrap360(a + 0.5 * delta))


def _assign(p: _Pair, q: _Pair):
    """(x-line pair, y-line pair, correction from x pair, from y pair).

    The x = 0 pair's bisector axis is at 90 deg, the y = 0 pair's at 0 deg:
    the pair whose axis is nearer 90 is taken for the x = 0 line.
    """
    if abs(_wrap90(90.0 - p.bisector_deg)) <= abs(_wrap90(90.0 - q.bisector_deg)):
        x_pair, y_pair = p, q
    else:
        x_pair, y_pair = q, p
    return x_pair, y_pair, _wrap90(90.0 - x_pair.bisector_deg), _wrap90(0.0 - y_pair.bisector_deg)


def light_fix(crossing_headings_deg, sensor_distance_cm: float,
              sensor_bearing_deg: float = 180.0, max_pair_mismatch_deg: float = 20.0) -> LightFix:
    """Position of the rotation centre relative to the crossing, and heading fix.

    crossing_headings_deg: the four odometer headings at which the sensor
    crossed a line, in any order (either rotation direction, wrapped or not).
    Raises ValueError unless there are exactly four that pair into two lines
    whose heading corrections agree within max_pair_mismatch_deg.
    """
    headings = list(crossing_headings_deg)
    if len(headings) != 4:
        raise ValueError(f"light localization needs exactly 4 line crossings, got {len(headings)}")
    if not all(math.isfinite(h) for h in headings):
        raise ValueError(f"crossing headings must be finite, got {headings}")
    d = sensor_distance_cm
    if not (math.isfinite(d) and d > 0.0):
        raise ValueError(f"sensor distance must be > 0 cm, got {d}")

    bearings = [wrap360(h + sensor_bearing_deg) for h in headings]
    best = None
    # the three ways to split four crossings into two lines
    for i, j in ((0, 1), (0, 2), (0, 3)):
        k, m = (n for n in range(4) if n not in (i, j))
        x_pair, y_pair, fix_x, fix_y = _assign(_pair(bearings[i], bearings[j]),
                                               _pair(bearings[k], bearings[m]))
        mismatch = _wrap90(fix_x - fix_y)
        if best is None or abs(mismatch) < abs(best[4]):
            best = (x_pair, y_pair, fix_x, fix_y, mismatch)
    x_pair, y_pair, fix_x, fix_y, mismatch = best
    if abs(mismatch) > max_pair_mismatch_deg:
        raise ValueError(
            f"line crossings at {headings} cannot be paired into the x=0 and y=0 lines: "
            f"best pairing's heading fixes differ by {abs(mismatch):.1f} deg "
            f"(limit {max_pair_mismatch_deg} deg)")
    dtheta = _wrap90(fix_y + 0.5 * mismatch)  # mean of the two lines' fixes

    # which side of each line the smaller arc lies on gives the sign
    x_side = math.copysign(1.0, math.sin(math.radians(x_pair.bisector_deg + dtheta)))
    y_side = math.copysign(1.0, math.cos(math.radians(y_pair.bisector_deg + dtheta)))
    x = -d * math.cos(math.radians(0.5 * x_pair.small_arc_deg)) * x_side
    y = -d * math.cos(math.radians(0.5 * y_pair.small_arc_deg)) * y_side
    return LightFix(x, y, dtheta, abs(mismatch))

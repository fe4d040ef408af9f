"""Light localization at a gridline crossing (docs/conventions.md, Formulas).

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
  third quadrant this is the documented x = -d*cos(theta_y/2), y = -d*cos(theta_x/2).
- both bisectors are fixed (90/270, 0/180) whatever the position, so their
  offsets from where the odometer puts them give the heading correction;
  only the axis (mod 180) is known, the odometer picks the branch.

Validity: four crossings need d > |x| and d > |y|; the odometer heading must
be within 45 deg of the truth to tell the x = 0 pair from the y = 0 pair
(the correction is returned in (-90, 90]). When the crossing lies inside
the sensor circle (x^2 + y^2 < d^2) the crossings alternate x, y, x, y
around the circle; outside it (still with d > |x|, |y|) they do not, which
is why the pairing is chosen by fit rather than by order.

fix_from_crossings combines both sensors' crossings of one turn into a
CrossingFix: the headings are rescaled by the odometer's rotation scale
(rotation_scale, from lines seen again one revolution later), and every
four consecutive crossings of a sensor give a light_fix.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from executive import LocalizationError, bearing_deg, wrap180, wrap360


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


# -- both sensors, one turn: the crossing fix -------------------------------------

REPEAT_TOLERANCE_DEG = 25.0   # a line seen again "one revolution later" within this


def sensor_placement(behind_cm: float, separation_cm: float) -> dict[str, tuple[float, float]]:
    """Each colour sensor's (distance from the rotation centre, bearing on the robot).

    Bearing as in light_fix: 0 ahead, clockwise positive; the left sensor is
    behind and to the left, so its bearing is between 180 and 270.
    """
    half = 0.5 * separation_cm
    return {"left": (math.hypot(behind_cm, half), bearing_deg(-half, -behind_cm)),
            "right": (math.hypot(behind_cm, half), bearing_deg(half, -behind_cm))}


def rotation_scale(headings_by_side: dict[str, list[float]], tolerance_deg: float = REPEAT_TOLERANCE_DEG) -> float:
    """Odometer degrees per true degree, from lines seen again one revolution later.

    With four crossings per revolution, crossing i and i+4 of one sensor are
    the same line. Returns the mean of (h[i+4] - h[i]) / 360 over every such
    pair within tolerance of 360, or 1.0 when there is none.
    """
    ratios = []
    for hs in headings_by_side.values():
        for i in range(len(hs) - 4):
            span = hs[i + 4] - hs[i]
            if abs(abs(span) - 360.0) <= tolerance_deg:
                ratios.append(abs(span) / 360.0)
    return sum(ratios) / len(ratios) if ratios else 1.0


@dataclass(frozen=True)
class CrossingFix:
    """Where the rotation centre is relative to the crossing, and the heading.

    x_cm, y_cm: centre minus crossing (the frame of the odometer); the true
    heading at odometer heading h (unwrapped, as recorded) is
    h_ref + (h - h_ref) / scale + dtheta_deg.
    """
    x_cm: float
    y_cm: float
    dtheta_deg: float
    scale: float
    h_ref: float
    per_side: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)

    def true_heading(self, odometer_unwrapped_deg: float) -> float:
        return wrap360(self.h_ref + (odometer_unwrapped_deg - self.h_ref) / self.scale + self.dtheta_deg)


def fix_from_crossings(headings_by_side: dict[str, list[float]], placement: dict[str, tuple[float, float]],
                       h_ref: float, max_pair_mismatch_deg: float = 20.0) -> CrossingFix:
    """Combine the crossings of both sensors into one CrossingFix.

    headings_by_side: each sensor's crossing headings (unwrapped odometer, in
    time order). Every run of four consecutive crossings spanning less than a
    revolution gives a light_fix; a sensor's fixes are averaged, then the
    sensors'. Raises LocalizationError when no sensor gives a fix.
    """
    scale = rotation_scale(headings_by_side)
    per_side, problems = {}, []
    counts = {side: len(hs) for side, hs in headings_by_side.items()}
    for side, hs in headings_by_side.items():
        if len(hs) < 4:
            problems.append(f"{side} sensor saw {len(hs)} line crossing{'s' if len(hs) != 1 else ''}")
            continue
        d, bearing = placement[side]
        rescaled = [h_ref + (h - h_ref) / scale for h in hs]
        fixes = []
        for i in range(len(rescaled) - 3):
            window = rescaled[i:i + 4]
            if abs(window[-1] - window[0]) >= 360.0:
                continue
            try:
                fixes.append(light_fix(window, d, bearing, max_pair_mismatch_deg))
            except ValueError as exc:
                problems.append(f"{side} sensor: {exc}")
        if fixes:
            ref = fixes[0].dtheta_deg
            per_side[side] = (sum(f.x_cm for f in fixes) / len(fixes), sum(f.y_cm for f in fixes) / len(fixes),
                              ref + sum(wrap180(f.dtheta_deg - ref) for f in fixes) / len(fixes))
    if not per_side:
        raise LocalizationError("light localization needs four gridline crossings per sensor: "
                                + "; ".join(problems))
    xs, ys, ts = zip(*per_side.values())
    ref = ts[0]
    dtheta = ref + sum(wrap180(t - ref) for t in ts) / len(ts)
    return CrossingFix(sum(xs) / len(xs), sum(ys) / len(ys), dtheta, scale, h_ref,
                       {k: tuple(round(v, 3) for v in val) for k, val in per_side.items()}, counts)

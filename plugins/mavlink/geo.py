"""The field's geographic origin: field frame <-> latitude / longitude. Pure, no I/O.

The field frame (docs/conventions.md) is centimetres, x right, y up, heading
in degrees clockwise from +y.  An origin places it on the Earth: the latitude
and longitude of the field's (0, 0) and the bearing of its +y axis (degrees
clockwise from true north; 0: field y is north, x east; 90: y east, x south).

A point of the field is first turned into true east / north metres from the
origin, then into latitude / longitude on the local tangent plane of the WGS84
ellipsoid (flat-earth formulas with the meridian and prime-vertical radii of
curvature at the origin's latitude).  Over a field (tens of metres) that is
within a millimetre of an exact ENU conversion (plugins/mavlink/tests/test_geo.py checks it
against pymap3d's enu2geodetic figures).  Altitudes are not used (a ground
rover): every point is at the origin's altitude.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

WGS84_A = 6378137.0                    # semi-major axis, m
WGS84_E2 = 6.69437999014e-3            # first eccentricity squared


@dataclass(frozen=True)
class Origin:
    lat_deg: float
    lon_deg: float
    bearing_deg: float = 0.0           # of the field's +y axis, clockwise from true north
    alt_m: float = 0.0                 # above mean sea level (HOME_POSITION, GPS_GLOBAL_ORIGIN)

    def __post_init__(self):
        for name in ("lat_deg", "lon_deg", "bearing_deg", "alt_m"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"origin {name} must be a finite number")
        if not -89.0 <= self.lat_deg <= 89.0:
            raise ValueError(f"origin latitude {self.lat_deg:g} outside -89..89 degrees")
        if not -180.0 <= self.lon_deg <= 180.0:
            raise ValueError(f"origin longitude {self.lon_deg:g} outside -180..180 degrees")

    def radii(self) -> tuple[float, float]:
        """(meridian, prime vertical) radii of curvature at the origin, metres."""
        s = math.sin(math.radians(self.lat_deg))
        w = 1.0 - WGS84_E2 * s * s
        return WGS84_A * (1.0 - WGS84_E2) / w ** 1.5, WGS84_A / math.sqrt(w)


def origin_from(value) -> Origin:
    """An Origin from [lat, lon], [lat, lon, bearing] or [lat, lon, bearing, alt]; ValueError why not."""
    if not isinstance(value, (list, tuple)) or not 2 <= len(value) <= 4:
        raise ValueError("origin is [latitude, longitude] or [latitude, longitude, bearing_deg(, alt_m)]")
    try:
        numbers = [float(v) for v in value]
    except (TypeError, ValueError):
        raise ValueError(f"origin {list(value)!r}: every entry must be a number") from None
    if any(isinstance(v, bool) for v in value):
        raise ValueError(f"origin {list(value)!r}: every entry must be a number")
    return Origin(*numbers)


def field_to_en(origin: Origin, x_cm: float, y_cm: float) -> tuple[float, float]:
    """True (east, north) metres from the origin of a field point."""
    b = math.radians(origin.bearing_deg)
    x, y = x_cm / 100.0, y_cm / 100.0
    return x * math.cos(b) + y * math.sin(b), -x * math.sin(b) + y * math.cos(b)


def en_to_field(origin: Origin, east_m: float, north_m: float) -> tuple[float, float]:
    """Field point (x_cm, y_cm) of true (east, north) metres from the origin."""
    b = math.radians(origin.bearing_deg)
    x = east_m * math.cos(b) - north_m * math.sin(b)
    y = east_m * math.sin(b) + north_m * math.cos(b)
    return x * 100.0, y * 100.0


def field_to_geo(origin: Origin, x_cm: float, y_cm: float) -> tuple[float, float]:
    """(latitude, longitude) in degrees of a field point."""
    east, north = field_to_en(origin, x_cm, y_cm)
    r_m, r_n = origin.radii()
    lat = origin.lat_deg + math.degrees(north / r_m)
    lon = origin.lon_deg + math.degrees(east / (r_n * math.cos(math.radians(origin.lat_deg))))
    return lat, lon


def geo_to_field(origin: Origin, lat_deg: float, lon_deg: float) -> tuple[float, float]:
    """Field point (x_cm, y_cm) of a latitude / longitude in degrees."""
    r_m, r_n = origin.radii()
    dlon = (lon_deg - origin.lon_deg + 180.0) % 360.0 - 180.0       # across the antimeridian too
    north = math.radians(lat_deg - origin.lat_deg) * r_m
    east = math.radians(dlon) * r_n * math.cos(math.radians(origin.lat_deg))
    return en_to_field(origin, east, north)


def true_heading(origin: Origin, theta_deg: float) -> float:
    """Compass heading (degrees clockwise from true north, [0, 360)) of a field heading."""
    return (theta_deg + origin.bearing_deg) % 360.0


def field_velocity_to_ned(origin: Origin, vx_cm_s: float, vy_cm_s: float) -> tuple[float, float]:
    """True (v_north, v_east) in m/s of a field velocity in cm/s."""
    east, north = field_to_en(origin, vx_cm_s, vy_cm_s)
    return north, east

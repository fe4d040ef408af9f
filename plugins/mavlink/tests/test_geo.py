"""geo.py: the field's geographic origin, field frame <-> latitude / longitude."""
import math

import pytest

from plugins.mavlink.geo import (Origin, en_to_field, field_to_en, field_to_geo, field_velocity_to_ned,
                                 geo_to_field, origin_from, true_heading)

# pymap3d 3.2's enu2geodetic(east, north, 0, lat0, lon0, 0), worked out once (pymap3d is not a
# dependency): (lat0, lon0, east_m, north_m) -> (lat, lon)
PYMAP3D = [
    ((47.3977, 8.5456, 3.6576, 2.4384), (47.3977219323, 8.5456484516)),
    ((47.3977, 8.5456, -15.0, 19.5), (47.3978753933, 8.5454012970)),
    ((-33.9, 151.2, 19.5, 19.5), (-33.8998241984, 151.2002108266)),
    ((60.0, -120.0, 100.0, -50.0), (59.9995512043, -119.9982079096)),
]


@pytest.mark.parametrize("given,expected", PYMAP3D)
def test_field_to_geo_matches_an_exact_enu_conversion(given, expected):
    # within a millimetre over a field (tens of metres), a centimetre at 112 m
    lat0, lon0, east, north = given
    origin = Origin(lat0, lon0, 0.0)            # bearing 0: field x east, y north
    lat, lon = field_to_geo(origin, east * 100.0, north * 100.0)
    r_m, r_n = origin.radii()
    err_north = math.radians(lat - expected[0]) * r_m
    err_east = math.radians(lon - expected[1]) * r_n * math.cos(math.radians(lat0))
    limit = 0.001 if math.hypot(east, north) < 30.0 else 0.01
    assert math.hypot(err_north, err_east) < limit          # metres


@pytest.mark.parametrize("bearing", [0.0, 30.0, 90.0, 180.0, 271.5])
def test_geo_to_field_inverts_field_to_geo(bearing):
    origin = Origin(47.3977, 8.5456, bearing)
    for x, y in ((0.0, 0.0), (60.96, 91.44), (365.76, 365.76), (-10.0, 500.0)):
        assert geo_to_field(origin, *field_to_geo(origin, x, y)) == pytest.approx((x, y), abs=1e-6)


def test_the_bearing_turns_the_field_clockwise():
    # bearing 90: field +y points east, field +x points south
    origin = Origin(0.0, 0.0, 90.0)
    assert field_to_en(origin, 0.0, 100.0) == pytest.approx((1.0, 0.0))
    assert field_to_en(origin, 100.0, 0.0) == pytest.approx((0.0, -1.0))
    assert en_to_field(origin, 1.0, 0.0) == pytest.approx((0.0, 100.0))
    # on the equator one metre east is exactly 1 / a radians of longitude
    lat, lon = field_to_geo(origin, 0.0, 100.0)
    assert lat == pytest.approx(0.0, abs=1e-12) and lon == pytest.approx(math.degrees(1.0 / 6378137.0), rel=1e-12)
    assert true_heading(origin, 0.0) == 90.0 and true_heading(origin, 300.0) == 30.0
    assert field_velocity_to_ned(origin, 0.0, 100.0) == pytest.approx((0.0, 1.0))


def test_geo_to_field_across_the_antimeridian():
    origin = Origin(10.0, 179.9999)
    x, y = geo_to_field(origin, 10.0, -179.9999)
    assert x == pytest.approx(2 * 0.0001 * math.radians(1) * origin.radii()[1] * math.cos(math.radians(10)) * 100, rel=1e-9)
    assert y == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("value,message", [
    ([47.0], "origin is"), ("47,8", "origin is"), ([47.0, "east", 0], "must be a number"),
    ([95.0, 8.0], "latitude 95"), ([47.0, 200.0], "longitude 200"), ([47.0, 8.0, float("nan")], "finite"),
    ([True, 8.0], "must be a number"),
])
def test_bad_origins_say_why(value, message):
    with pytest.raises(ValueError, match=message):
        origin_from(value)


def test_origin_from_a_list():
    assert origin_from([47.5, 8.25]) == Origin(47.5, 8.25, 0.0, 0.0)
    assert origin_from([47.5, 8.25, 12, 400]) == Origin(47.5, 8.25, 12.0, 400.0)

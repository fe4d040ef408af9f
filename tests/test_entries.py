"""The shared blackboard keys the engine defines once: `field_size` and `no_go` (executive/entries.py)."""
import math

import pytest

from executive import SourceErrors, ZoneCircle, ZonePolygon, default_registry, load_mission, parse_zones
from executive.registry import Registry

SQUARE = {"polygon": [[100, 100], [140, 100], [140, 140], [100, 140]]}


def test_the_engine_defines_field_size_and_no_go_once():
    from executive import FIELD_SIZE_KEY, MAX_FIELD_TILES, NO_GO_KEY, parse_field_size

    assert (FIELD_SIZE_KEY, NO_GO_KEY, MAX_FIELD_TILES) == ("field_size", "no_go", 64)
    assert parse_field_size([12, 8.0]) == (12, 8) and parse_field_size((1, 64)) == (1, 64)
    assert parse_zones(None) == []
    for bad in ([65, 12], [12, 0], [12.5, 3], [True, 3], [math.nan, 3], [math.inf, 3], "12", [12], [1, 2, 3], ["a", 2]):
        with pytest.raises(ValueError, match="field_size"):
            parse_field_size(bad)


def test_a_bare_registry_checks_the_engine_keys_without_any_plugin(tmp_path):
    reg = Registry()          # no plugin loaded: navigation's zones are the engine's contract
    described = {e["key"]: e["plugin"] for e in reg.describe()["blackboard_entries"]}
    assert described == {"field_size": "executive", "no_go": "executive"}
    reg.behaviours.update(default_registry().behaviours)   # `success`
    m = tmp_path / "m.yaml"
    m.write_text("blackboard:\n  field_size: [100, 5]\n  no_go: 3\nroot: success\n")
    with pytest.raises(SourceErrors) as err:
        load_mission(str(m), reg)
    assert [str(e) for e in err.value.errors] == [
        f"{m}:2:15: field_size[0] must be within 1..64 tiles, got 100",
        f"{m}:3:10: no_go must be a list of zones, got 3"]


def test_navigation_uses_the_engine_parser():
    from plugins.navigation import behaviours, pathfinder, zones

    assert behaviours.parse_zones is pathfinder.parse_zones is parse_zones and zones.Circle is ZoneCircle


def test_zones_parse_from_the_contract():
    zones = parse_zones([{"circle": {"center": [50, 60], "radius_cm": 10}}, SQUARE])
    assert zones == [ZoneCircle((50.0, 60.0), 10.0), ZonePolygon(((100.0, 100.0), (140.0, 100.0), (140.0, 140.0),
                                                          (100.0, 140.0)))]
    assert parse_zones(None) == [] and parse_zones([]) == []


@pytest.mark.parametrize("value, needle", [
    ({"circle": {}}, "no_go must be a list of zones"),
    ([{"box": {}}], "no_go[0] must be {circle"),
    ([SQUARE, {"circle": {"center": [1, 2]}}], "no_go[1].circle needs exactly 'center' and 'radius_cm'"),
    ([{"circle": {"center": [1, 2], "radius_cm": -3}}], "no_go[0].circle.radius_cm must be > 0"),
    ([{"circle": {"center": [1, "a"], "radius_cm": 3}}], "no_go[0].circle.center[1] must be a finite number"),
    ([{"polygon": [[0, 0], [1, 1]]}], "no_go[0].polygon needs 3 vertices or more"),
    ([{"polygon": [[0, 0], [1, 1], [2, 2]]}], "no_go[0].polygon has no area"),
    ([{"polygon": [[0, 0], [1, 0], [float("nan"), 2]]}], "no_go[0].polygon[2][0] must be a finite number"),
])
def test_bad_zones_are_refused_saying_which(value, needle):
    with pytest.raises(ValueError) as err:
        parse_zones(value)
    assert needle in str(err.value)


@pytest.mark.parametrize("size", ["[-3, 12]", "[1e30, 12]", "twelve"])
def test_a_refused_field_size_bounds_no_point(tmp_path, capsys, size):
    """The size is reported once, at the size: not again at every point it would have bounded."""
    from executive.cli import main

    path = tmp_path / "m.yaml"
    path.write_text(f"mission: t\nblackboard:\n  field_size: {size}\nroot:\n  go_to: {{target: [2, 2]}}\n")
    assert main(["validate", "-q", str(path)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{path}:3:15: field_size"), lines


def test_every_bad_zone_is_named_at_once():
    bad = [{"circle": {"center": [1, 1], "radius_cm": -5}}, {"circle": {"center": [2, 2], "radius_cm": 3}},
           {"polygon": [[0, 0], [1, 1]]}]
    with pytest.raises(ValueError) as err:
        parse_zones(bad)
    # the first bad zone used to hide the others
    assert str(err.value).startswith("no_go[0].circle.radius_cm must be > 0, got -5; no_go[2]"), err.value
    assert "no_go[1]" not in str(err.value)

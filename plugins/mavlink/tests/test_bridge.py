"""Blackboard <-> parameters (bridge.py), event text, and the item behaviours without a link."""
import json

import pytest

from executive.cli import main as istallion_main
from plugins.mavlink.bridge import (Binding, bind_blackboard, from_param, instruction_params, param_ids,
                                    to_params)
from plugins.mavlink.statustext import event_text
from plugins.mavlink.params import ParamTable

from .runrig import MISSIONS

COMPETITION = {"start_corner": 2, "field_size": [10, 12], "launch_point": [9.5, 4.58], "target": [9.5, 9.5],
               "balls": 3}


def by_name(specs):
    return {s.name: s for s in specs}


def test_map_information_gets_fixed_ids_ranges_and_the_run_values():
    specs, bindings, skipped = bind_blackboard(COMPETITION)
    s = by_name(specs)
    assert [b.key for b in bindings] == list(COMPETITION)
    assert s["START_CORNER"].default == 2 and (s["START_CORNER"].minimum, s["START_CORNER"].maximum) == (0, 3)
    assert (s["FIELD_X"].default, s["FIELD_Y"].default, s["FIELD_X"].kind) == (10, 12, "int")
    assert s["LAUNCH_Y"].kind == "float" and abs(s["LAUNCH_Y"].default - 4.58) < 1e-6
    assert s["BALLS"].default == 3 and s["LINK_LOSS"].default == 0
    assert skipped == []
    ParamTable(specs)                                       # a valid table: ids unique, <= 16 chars


def test_undeclared_map_information_is_still_a_parameter_but_on_no_key():
    specs, bindings, _ = bind_blackboard({"pause_s": 2.0}, link_loss="hold")
    names = [s.name for s in specs]
    assert names[:8] == ["START_CORNER", "FIELD_X", "FIELD_Y", "LAUNCH_X", "LAUNCH_Y", "TARGET_X", "TARGET_Y",
                         "BALLS"]
    assert [b.key for b in bindings] == ["pause_s"]         # only the mission's own keys land anywhere
    assert by_name(specs)["LINK_LOSS"].default == 1


def test_other_keys_get_their_own_names_and_unusable_ones_are_reported():
    values = {"pause_s": 2.5, "laps": 3, "careful": True, "waypoint_a": [1, 2], "name": "x",
              "a_very_long_key_name": 1, "mission_items": [], "item_seq": 0}
    specs, bindings, skipped = bind_blackboard(values)
    s = by_name(specs)
    assert s["PAUSE_S"].kind == "float" and s["LAPS"].kind == "int"
    assert (s["CAREFUL"].minimum, s["CAREFUL"].maximum, s["CAREFUL"].default) == (0, 1, 1)
    assert s["WAYPOINT_A_X"].default == 1.0 and s["WAYPOINT_A_Y"].default == 2.0
    assert {k for k, _ in skipped} == {"name", "a_very_long_key_name"}
    assert {b.key for b in bindings} == {"pause_s", "laps", "careful", "waypoint_a"}


def test_a_value_out_of_range_is_skipped_not_clamped():
    specs, bindings, skipped = bind_blackboard({"start_corner": 5, "balls": 3})
    assert [k for k, _ in skipped] == ["start_corner"]
    assert by_name(specs)["START_CORNER"].default == 0
    assert [b.key for b in bindings] == ["balls"]


def test_parameter_to_blackboard_and_back():
    field = Binding("field_size", ("FIELD_X", "FIELD_Y"), "int")
    assert from_param(field, [12, 12], "FIELD_Y", 10.0) == [12, 10]
    assert to_params(field, [12, 10]) == {"FIELD_X": 12.0, "FIELD_Y": 10.0}
    launch = Binding("launch_point", ("LAUNCH_X", "LAUNCH_Y"), "float")
    v32 = 4.579999923706055                              # float32(4.58), as the wire carries it
    assert from_param(launch, [9.5, 5.0], "LAUNCH_Y", v32) == [9.5, 4.58]
    assert from_param(Binding("careful", ("CAREFUL",), "bool"), True, "CAREFUL", 0.0) is False
    assert from_param(Binding("laps", ("LAPS",), "int"), 1, "LAPS", 4.0) == 4


def test_instruction_parameters_map_like_the_vehicle():
    got = instruction_params({"start_corner": 1, "field_size": [10, 8], "launch_point": [5, 5.5],
                              "pause_s": 1.5, "BALLS": 2, "careful": False})
    assert got == [("start_corner", "START_CORNER", 1.0), ("field_size", "FIELD_X", 10.0),
                   ("field_size", "FIELD_Y", 8.0), ("launch_point", "LAUNCH_X", 5.0),
                   ("launch_point", "LAUNCH_Y", 5.5), ("pause_s", "PAUSE_S", 1.5), ("BALLS", "BALLS", 2.0),
                   ("careful", "CAREFUL", 0.0)]
    assert param_ids("waypoint_a", True) == ("WAYPOINT_A_X", "WAYPOINT_A_Y")
    with pytest.raises(ValueError):
        instruction_params({"colour": "red"})


def test_event_text_is_short_and_readable():
    assert event_text("log", {"message": "localized in corner 2", "level": "info", "node": "log"}) == \
        "localized in corner 2"
    assert event_text("fired", {"ball": 1, "balls_left": 2, "pose": [289.581, 139.39, 0.48]}) == \
        "fired ball=1 balls_left=2 pose=(289.6,139.4,0.5)"
    assert event_text("link_start", {}) == "link_start"


def test_items_run_in_order_without_a_link(tmp_path):
    """The items of an instructions file on a robot with no link: the same behaviours."""
    out = tmp_path / "out"
    code = istallion_main(["sim", str(MISSIONS / "waypoints.yaml"), "--instructions",
                           str(MISSIONS / "instructions" / "waypoints.yaml"), "--out", str(out), "--no-link"])
    assert code == 0
    with open(out / "trace.jsonl", encoding="utf-8") as fh:
        events = [e for e in map(json.loads, fh) if e.get("type") == "event"]
    assert [e["seq"] for e in events if e["kind"] == "item_reached"] == [0, 1, 2, 3]
    assert [e["item"] for e in events if e["kind"] == "mission_item"][2] == "fire 2"
    assert not [e for e in events if e["kind"].startswith("link_")]


def test_instructions_travel_over_a_loopback_link_by_default(tmp_path):
    """The embedded default: `sim --instructions` with a robot that has no link sends
    them through a real vehicle-side link from an in-process ground station."""
    out = tmp_path / "out"
    code = istallion_main(["sim", str(MISSIONS / "competition.yaml"), "--instructions",
                           str(MISSIONS / "instructions" / "default.yaml"), "--out", str(out)])
    assert code == 0
    with open(out / "trace.jsonl", encoding="utf-8") as fh:
        lines = list(map(json.loads, fh))
    kinds = [e["kind"] for e in lines if e.get("type") == "event"]
    assert "link_open" in kinds and "link_start" in kinds
    stats = next(e for e in lines if e.get("kind") == "link_stats")
    assert stats["messages_in"] > 10 and stats["uploads_failed"] == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] and summary["hits"] >= 1

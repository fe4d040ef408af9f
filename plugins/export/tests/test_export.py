"""`istallion export TRACE --mcap OUT.mcap`: what the file holds, read back with the `mcap` reader.

The fixture fixtures/field_run.jsonl is a version-2 trace made by hand with the `field`
event the simulator is to write (notes: the monitor contract) and the long form of the start
line's nodes ([name, class, parent, {type, params}])."""
import json
import math

import pytest

from executive import default_registry

from .helpers import FIELD_RUN, Recording, export, ns, records, same_angle, trace_changes, write_lines, yaw_deg

SQRT_HALF = math.sqrt(0.5)


@pytest.fixture(scope="module")
def rec(tmp_path_factory):
    out = tmp_path_factory.mktemp("export") / "run.mcap"
    assert export(FIELD_RUN, out) == 0
    return Recording(out)


def test_export_is_a_plugin_command():
    assert "export" in default_registry().commands


def test_topics_schemas_and_encodings(rec):
    expected = {
        "/field": "foxglove.SceneUpdate",
        "/robot": "foxglove.SceneUpdate",
        "/shots": "foxglove.SceneUpdate",
        "/pose/true": "foxglove.PoseInFrame",
        "/pose/est": "foxglove.PoseInFrame",
        "/events": "foxglove.Log",
        "/feedback": "foxglove.Log",
        "/behavior_tree/log": "nav2_msgs/msg/BehaviorTreeLog",
    }
    assert {topic: s.name for topic, s in rec.schemas.items()} == expected
    for topic, schema in rec.schemas.items():
        assert schema.encoding == "jsonschema" and rec.channels[topic].message_encoding == "json"
        assert json.loads(schema.data)["title"] == schema.name


def test_one_robot_and_pose_message_per_tick_at_the_tick_time(rec):
    ticks = [r for r in records(FIELD_RUN) if r["type"] == "tick"]
    assert len(ticks) == 8
    for topic in ("/robot", "/pose/true", "/pose/est"):
        assert [t for t, _ in rec.messages[topic]] == [ns(r["t"]) for r in ticks], topic
    assert len(rec.messages["/field"]) == 1 and rec.messages["/field"][0][0] == 0


@pytest.mark.parametrize("tick_t, topic, x, y, yaw", [
    (0.08, "/pose/true", 1.0, 0.5, 0.0),      # heading 90 (east) is +x
    (0.08, "/pose/est", 1.0, 0.5, 90.0),      # heading 0 (north) is +y
    (0.12, "/pose/true", 1.51, 0.81, -90.0),  # heading 180 (south)
    (0.12, "/pose/est", 1.5, 0.8, 180.0),     # heading 270 (west)
    (0.04, "/pose/est", 0.2, 0.3, 45.0),
])
def test_a_pose_equals_the_trace_in_metres_and_foxglove_yaw(rec, tick_t, topic, x, y, yaw):
    msg = rec.at(topic, ns(tick_t))
    assert msg["frame_id"] == "field"
    assert msg["timestamp"] == {"sec": 0, "nsec": ns(tick_t)}
    p, q = msg["pose"]["position"], msg["pose"]["orientation"]
    assert (p["x"], p["y"], p["z"]) == pytest.approx((x, y, 0.0), abs=1e-9)
    assert same_angle(yaw_deg(q), yaw)


def test_heading_zero_is_a_quarter_turn_about_z(rec):
    q = rec.at("/pose/est", ns(0.08))["pose"]["orientation"]
    assert (q["x"], q["y"], q["z"], q["w"]) == pytest.approx((0, 0, SQRT_HALF, SQRT_HALF))


def test_the_robot_entities_sit_on_the_poses(rec):
    update = rec.at("/robot", ns(0.12))
    ents = {e["id"]: e for e in update["entities"]}
    assert set(ents) == {"robot/true", "robot/est"}
    for eid, pose in (("robot/true", [151.0, 81.0, 180.0]), ("robot/est", [150.0, 80.0, 270.0])):
        e = ents[eid]
        assert e["frame_id"] == "field" and e["timestamp"] == {"sec": 0, "nsec": ns(0.12)}
        for prim in e["cubes"] + e["arrows"]:
            pos = prim["pose"]["position"]
            assert (pos["x"], pos["y"]) == pytest.approx((pose[0] / 100, pose[1] / 100))
            assert same_angle(yaw_deg(prim["pose"]["orientation"]), 90.0 - pose[2])


def test_the_bt_log_holds_the_trace_status_changes_with_nav2_names(rec):
    msgs = rec.messages["/behavior_tree/log"]
    got = [(t, c["node_name"], c["uid"], c["previous_status"], c["current_status"])
           for t, m in msgs for c in m["event_log"]]
    assert got == [
        (0, "go", 0, "IDLE", "RUNNING"), (0, "mission", 2, "IDLE", "RUNNING"),
        (ns(0.16), "go", 0, "RUNNING", "SUCCESS"), (ns(0.16), "fire", 1, "IDLE", "RUNNING"),
        (ns(0.24), "fire", 1, "RUNNING", "FAILURE"), (ns(0.24), "mission", 2, "RUNNING", "FAILURE"),
        (ns(0.28), "go", 0, "SUCCESS", "IDLE"), (ns(0.28), "fire", 1, "FAILURE", "IDLE"),
        (ns(0.28), "mission", 2, "FAILURE", "IDLE"),
    ]
    assert [(c[0], c[1], c[3], c[4]) for c in got] == [(ns(t), n, a, b) for t, n, a, b in trace_changes(FIELD_RUN)]
    for t, m in msgs:   # one message per tick with changes, stamped like Nav2's (builtin_interfaces/Time)
        assert m["timestamp"] == {"sec": t // 10**9, "nanosec": t % 10**9}
        assert all(c["timestamp"] == m["timestamp"] for c in m["event_log"])
    assert len(msgs) == 4


def test_the_field_is_drawn_to_scale_from_the_field_event(rec):
    update = rec.messages["/field"][0][1]
    ents = {e["id"]: e for e in update["entities"]}
    assert set(ents) == {"floor", "walls", "gridlines", "start corner", "obstacle 1", "obstacle 2",
                         "target 1", "launch point"}
    side = 3.6576
    floor = ents["floor"]["cubes"][0]
    assert (floor["size"]["x"], floor["size"]["y"]) == pytest.approx((side, side))
    assert (floor["pose"]["position"]["x"], floor["pose"]["position"]["y"]) == pytest.approx((side / 2, side / 2))
    lines = ents["gridlines"]["lines"][0]
    assert lines["type"] == 2 and lines["thickness"] == pytest.approx(0.01)   # LINE_LIST, 1 cm
    pairs = list(zip(lines["points"][0::2], lines["points"][1::2]))
    assert len(pairs) == 2 * 11                                               # 11 lines each way
    at_tiles = pytest.approx([k * 0.3048 for k in range(1, 12)])
    assert sorted(a["x"] for a, b in pairs if a["x"] == b["x"]) == at_tiles
    assert sorted(a["y"] for a, b in pairs if a["y"] == b["y"]) == at_tiles
    walls = ents["walls"]["cubes"]
    assert len(walls) == 4
    assert min(w["pose"]["position"]["x"] for w in walls) < 0 < side < max(w["pose"]["position"]["x"] for w in walls)
    box = ents["obstacle 1"]["cubes"][0]
    assert (box["pose"]["position"]["x"], box["pose"]["position"]["y"]) == pytest.approx((1.6764, 0.762))
    assert (box["size"]["x"], box["size"]["y"]) == pytest.approx((0.2, 0.1))
    assert same_angle(yaw_deg(box["pose"]["orientation"]), -30.0)            # clockwise 30 degrees
    cyl = ents["obstacle 2"]["cylinders"][0]
    assert (cyl["size"]["x"], cyl["size"]["y"]) == pytest.approx((0.16, 0.16))
    target = ents["target 1"]["cylinders"][0]
    assert (target["pose"]["position"]["x"], target["size"]["x"]) == pytest.approx((2.8956, 0.30))
    corner = ents["start corner"]["cubes"][0]
    assert (corner["pose"]["position"]["x"], corner["pose"]["position"]["y"]) == pytest.approx((0.1524, 0.1524))
    lp = ents["launch point"]["spheres"][0]["pose"]["position"]
    assert (lp["x"], lp["y"]) == pytest.approx((2.8956, 1.396))


def test_shots_accumulate_where_the_balls_landed(rec):
    shots = rec.messages["/shots"]
    assert [t for t, _ in shots] == [ns(0.18), ns(0.23)]
    last = {e["id"]: e for e in shots[-1][1]["entities"]}["shots"]
    landed = [c for s in last["spheres"] for c in (s["pose"]["position"]["x"], s["pose"]["position"]["y"])]
    assert landed == pytest.approx([2.869977, 2.902057, 3.3, 2.5])
    assert last["spheres"][0]["color"]["g"] > last["spheres"][0]["color"]["r"]   # a hit is green
    assert last["spheres"][1]["color"]["r"] > last["spheres"][1]["color"]["g"]   # a miss is red


def test_every_event_and_the_end_are_log_messages(rec):
    logs = rec.messages["/events"]
    events = [r for r in records(FIELD_RUN) if r["type"] == "event"]
    assert len(logs) == len(events) + 1
    assert [t for t, _ in logs] == [ns(e["t"]) for e in events] + [ns(0.28)]
    by_kind = {m["message"].split(":")[0]: m for _, m in logs}
    assert by_kind["log"]["level"] == 3 and "one ball left" in by_kind["log"]["message"]   # WARNING
    assert by_kind["collision"]["level"] == 3
    assert by_kind["end"]["level"] == 4 and "magazine empty" in by_kind["end"]["message"]  # FAILURE: ERROR
    assert by_kind["log"]["name"] == "fire"


def test_the_nodes_feedback_messages_are_log_messages_a_failing_node_an_error(rec):
    got = [(t, m["name"], m["message"], m["level"]) for t, m in rec.messages["/feedback"]]
    assert got == [(0, "go", "starting", 2), (ns(0.16), "fire", "cocking", 2),
                   (ns(0.24), "fire", "magazine empty", 4)]


def test_the_run_is_described_in_metadata(rec):
    meta = rec.metadata["istallion"]
    assert meta["mission"] == "fixture" and meta["seed"] == "7" and meta["status"] == "FAILURE"
    assert meta["ticks"] == "8" and meta["trace_version"] == "2" and meta["simulated"] == "true"


def _check(value, schema, where):
    """The parts of JSON Schema the Foxglove schemas use: type, properties, required, items, oneOf."""
    if "oneOf" in schema:
        assert value in [alt["const"] for alt in schema["oneOf"]], where
        return
    kind = schema["type"]
    checks = {"object": dict, "array": list, "string": str, "boolean": bool, "integer": int, "number": (int, float)}
    assert isinstance(value, checks[kind]) and not (kind in ("integer", "number") and isinstance(value, bool)), where
    if kind == "object":
        assert set(schema.get("required", [])) <= set(value), f"{where}: missing {set(schema['required']) - set(value)}"
        assert set(value) <= set(schema["properties"]), f"{where}: unknown {set(value) - set(schema['properties'])}"
        for key, v in value.items():
            _check(v, schema["properties"][key], f"{where}.{key}")
    elif kind == "array":
        for i, v in enumerate(value):
            _check(v, schema["items"], f"{where}[{i}]")


def test_every_message_matches_its_schema(rec):
    for topic, msgs in rec.messages.items():
        schema = json.loads(rec.schemas[topic].data)
        for i, (_, m) in enumerate(msgs):
            _check(m, schema, f"{topic}#{i}")


def test_without_a_field_event_only_the_robot_is_drawn(tmp_path):
    """A real robot's trace: no `field` event, no true pose."""
    recs = [r for r in records(FIELD_RUN) if r.get("kind") != "field"]
    for r in recs:
        r.pop("true", None)
    out = tmp_path / "robot.mcap"
    assert export(write_lines(tmp_path / "robot.jsonl", recs), out) == 0
    got = Recording(out)
    assert "/field" not in got.messages and "/pose/true" not in got.messages
    assert len(got.messages["/pose/est"]) == 8
    assert all({e["id"] for e in m["entities"]} == {"robot/est"} for _, m in got.messages["/robot"])


def test_a_version_1_trace_with_short_node_entries_exports(tmp_path):
    recs = records(FIELD_RUN)
    recs[0]["version"] = 1
    recs[0]["nodes"] = [n[:3] for n in recs[0]["nodes"]]
    for r in recs:
        r.pop("feedback", None)
    out = tmp_path / "v1.mcap"
    assert export(write_lines(tmp_path / "v1.jsonl", recs), out) == 0
    assert len(Recording(out).messages["/behavior_tree/log"]) == 4

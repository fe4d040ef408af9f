"""The trace folded into states (plugins/monitor/model.py), checked against an
independent fold of real traces and against hand-made records."""
import json

import pytest

from plugins.monitor.model import TraceError, TraceModel, load_trace

from .conftest import fold, records


def test_every_tick_of_the_competition_folds_as_the_trace_says(competition_trace):
    model = load_trace(str(competition_trace))
    n = model.tick_count
    assert n == records(competition_trace)[-1]["ticks"] > 1000
    names = [node.name for node in model.nodes]
    for tick in sorted({0, 1, 2, 49, 50, 51, 777, n // 2, n - 1, n}):
        want = fold(competition_trace, tick)
        got = model.state(tick)
        assert got["tick"] == tick
        assert {names[d["id"]]: d["status"] for d in got["nodes"]} == want["status"], tick
        assert got["bb"] == want["bb"], tick
        pose = got["true"]
        if tick:
            assert [pose["x_cm"], pose["y_cm"], pose["theta_deg"]] == want["true"]
            est = got["est"]
            assert [est["x_cm"], est["y_cm"], est["theta_deg"]] == want["est"]
            assert got["t"] == want["t"]


def test_a_hand_computed_fold():
    lines = [
        {"type": "start", "version": 1, "mission": "m", "robot": "r", "seed": 3, "period_s": 0.02,
         "tick_every": 1, "simulated": True, "nodes": [["a", "Success", "root"], ["b", "Wait", "root"],
                                                       ["root", "Sequence", None]]},
        {"type": "event", "t": 0.0, "kind": "blackboard", "values": {"k": 1}},
        {"type": "tick", "tick": 1, "t": 0.0, "nodes": {"a": "SUCCESS", "b": "RUNNING", "root": "RUNNING"},
         "bb": {"k": 1, "gone": 5}, "est": [1, 2, 3]},
        {"type": "event", "t": 0.01, "kind": "log", "message": "hi"},
        {"type": "tick", "tick": 2, "t": 0.02, "bb": {"gone": None, "k": 2}, "est": [4, 5, 6]},
        {"type": "tick", "tick": 3, "t": 0.04, "nodes": {"b": "FAILURE", "root": "FAILURE"}, "est": [7, 8, 9]},
        {"type": "end", "t": 0.04, "status": "FAILURE", "reason": "b failed", "ticks": 3, "stats": {}},
    ]
    model = TraceModel("m.jsonl", snapshot_every=2)
    for i, rec in enumerate(lines, 1):
        model.feed(json.dumps(rec), i)
    s0, s2, s3 = model.state(0), model.state(2), model.state(3)
    assert [d["status"] for d in s0["nodes"]] == ["INVALID"] * 3 and s0["est"] is None and s0["bb"] == {}
    assert [d["status"] for d in s2["nodes"]] == ["SUCCESS", "RUNNING", "RUNNING"]
    assert s2["bb"] == {"k": 2} and s2["changed"] == ["gone", "k"]
    assert s2["est"] == {"x_cm": 4, "y_cm": 5, "theta_deg": 6} and s2["true"] is None
    assert [d["status"] for d in s3["nodes"]] == ["SUCCESS", "FAILURE", "FAILURE"]
    assert s3["ended"] is True and model.end["reason"] == "b failed"
    # an event belongs to the first tick line after it: the log event to tick 2
    assert [(e["kind"], e["tick"]) for e in model.events] == [("blackboard", 1), ("log", 2)]
    assert model.state(99)["tick"] == 3  # past the end: the last tick


def test_snapshots_make_any_tick_cheap(competition_trace):
    model = load_trace(str(competition_trace), snapshot_every=50)
    assert len(model.snapshots) == model.tick_count // 50 + 1
    # folding a tick applies at most K-1 tick lines after its snapshot
    assert model.ticks_applied_for(model.tick_count) < 50
    assert model.state(1234) == load_trace(str(competition_trace), snapshot_every=1).state(1234)


def test_nodes_with_parameters_and_feedback_of_newer_traces():
    model = TraceModel("v2.jsonl")
    model.feed(json.dumps({"type": "start", "version": 2, "mission": "m", "nodes": [
        ["go", "GoTo", "root", {"type": "go_to", "params": {"target": "${launch_point}"}}],
        ["root", "Sequence", None]]}), 1)
    model.feed(json.dumps({"type": "tick", "tick": 1, "t": 0.0, "nodes": {"go": "RUNNING"},
                           "feedback": {"go": "leg 1 of 3"}}), 2)
    model.feed(json.dumps({"type": "tick", "tick": 2, "t": 0.04, "nodes": {"go": "FAILURE"},
                           "feedback": {"go": "blocked at (3, 4)"}}), 3)
    go = model.nodes[0]
    assert (go.name, go.cls, go.parent, go.type, go.params) == ("go", "GoTo", "root", "go_to",
                                                                {"target": "${launch_point}"})
    assert model.nodes[1].type == "Sequence" and model.nodes[1].params == {}
    assert model.state(1)["nodes"][0]["feedback"] == "leg 1 of 3"
    assert model.state(2)["nodes"][0]["feedback"] == "blocked at (3, 4)"


def test_not_a_trace_is_one_clear_line(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"type":"tick","tick":1}\n')
    with pytest.raises(TraceError, match=r"bad.jsonl:1: not an iStallion trace: the first line is not a start"):
        load_trace(str(bad))
    bad.write_text("hello\n")
    with pytest.raises(TraceError, match=r"bad.jsonl:1: not an iStallion trace: not JSON"):
        load_trace(str(bad))
    bad.write_text(json.dumps({"type": "start", "version": 99, "nodes": []}) + "\n")
    with pytest.raises(TraceError, match=r"bad.jsonl:1: trace format version 99 is newer than this monitor"):
        load_trace(str(bad))
    with pytest.raises(TraceError, match=r"nowhere.jsonl: no such file"):
        load_trace(str(tmp_path / "nowhere.jsonl"))


def test_a_broken_line_is_skipped_with_its_place(tmp_path, failing_trace):
    lines = failing_trace.read_text().splitlines()
    lines.insert(5, '{"type":"tick", broken')
    path = tmp_path / "t.jsonl"
    path.write_text("\n".join(lines) + "\n")
    model = load_trace(str(path))
    assert model.warnings == [f"{path}:6: not JSON (Expecting property name enclosed in double quotes); "
                              "line skipped"]
    assert model.tick_count == load_trace(str(failing_trace)).tick_count

"""What the sim driver tells the engine about the world: a fixed start pose, and the
layout as plain data (for pictures the engine draws without importing the plugin)."""
from __future__ import annotations

import json
import math

import pytest

from executive import Pose
from executive.cli import main
from plugins.sim.driver import SimDriver
from plugins.sim.tests.helpers import FIELDS

T = 30.48


def started(**settings) -> SimDriver:
    d = SimDriver(**settings)
    d.start()
    return d


def test_a_fixed_start_field_gives_its_start_pose():
    d = started(field=str(FIELDS / "open.yaml"))
    assert d.start_pose() == Pose(6.5 * T, 6.5 * T, 0.0)
    assert d.true_pose().x_cm == pytest.approx(6.5 * T, abs=1e-6)


def test_no_start_pose_when_the_field_or_the_layout_leaves_it_random():
    assert started(field=str(FIELDS / "default.yaml")).start_pose() is None
    assert started(field=str(FIELDS / "open.yaml"), randomize=True).start_pose() is None
    assert SimDriver().start_pose() is None          # before start(): nothing known


def test_a_placement_error_is_not_known_to_the_robot(tmp_path):
    # start: {pose, error_cm}: the robot is put near the pose; it believes the pose itself
    f = tmp_path / "f.yaml"
    f.write_text("field:\n  start: {pose: [3, 4, 90], error_cm: 3}\n")
    d = started(field=str(f), seed=5)
    assert d.start_pose() == Pose(3 * T, 4 * T, 90.0)
    truth = d.true_pose()
    assert math.hypot(truth.x_cm - 3 * T, truth.y_cm - 4 * T) > 0.01


def test_sim_on_a_fixed_start_field_reports_a_small_final_error(tmp_path, capsys):
    out = tmp_path / "sq"
    missions = FIELDS.parent
    code = main(["sim", str(missions / "square.yaml"), "--field", str(FIELDS / "open.yaml"), "--out", str(out)])
    assert code == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["error"]["position_cm"] < 5.0 and s["error"]["heading_deg"] < 3.0
    trace = [json.loads(line) for line in (out / "trace.jsonl").read_text().splitlines()]
    starts = [e for e in trace if e.get("kind") == "start_pose"]
    assert len(starts) == 1 and starts[0]["x_cm"] == pytest.approx(6.5 * T)


def test_layout_is_plain_data_in_cm():
    d = started(field=str(FIELDS / "clear.yaml"))   # a box and a cylinder (default.yaml has one more)
    lay = d.layout()
    assert json.loads(json.dumps(lay)) == lay                     # plain JSON data
    assert lay["size_cm"] == [pytest.approx(12 * T)] * 2 and lay["tile_cm"] == pytest.approx(T)
    box, cyl = lay["obstacles"]
    assert set(box) == {"polygon"} and len(box["polygon"]) == 4
    xs, ys = zip(*box["polygon"])
    assert min(xs) == pytest.approx(5.5 * T - 10) and max(ys) == pytest.approx(2.5 * T + 10)
    assert cyl == {"circle": [pytest.approx(2.5 * T), pytest.approx(6.5 * T), 8.0]}
    assert lay["targets"] == [[pytest.approx(9.5 * T), pytest.approx(9.5 * T), 15.0]]
    assert lay["start_corner"] == 0
    # a random layout's obstacles, as drawn
    r = started(field=str(FIELDS / "default.yaml"), randomize=True, seed=3).layout()
    assert len(r["obstacles"]) == 2 and r["obstacles"] != lay["obstacles"]
    assert SimDriver().layout() == {}                 # before start(): no world yet


def test_the_trace_keeps_its_world_block():
    # the layout travels beside the stats, not in them: the trace's end line is unchanged
    d = started(field=str(FIELDS / "clear.yaml"))
    assert d.stats()["world"] == {"start_corner": 0, "obstacles": 2, "target": [9.5, 9.5], "launch_point": None}

"""What a viewer needs to draw the sensors and the plan is in the trace: the
robot's geometry, the raw ultrasonic reading when it changes, the planned path."""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def sim(tmp_path, mission, *args):
    run = subprocess.run([sys.executable, "-m", "executive.cli", "sim", os.path.join(ROOT, "missions", mission),
                          "--out", str(tmp_path), *args], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert run.returncode in (0, 1), run.stderr
    return [json.loads(l) for l in (tmp_path / "trace.jsonl").read_text().splitlines()]


def test_geometry_in_the_start_line_and_ultrasonic_readings_when_they_change(tmp_path):
    lines = sim(tmp_path, "localize.yaml", "--seed", "3")
    start = lines[0]
    assert start["geometry"] == {"wheel_diameter_cm": 5.6, "wheelbase_cm": 15.0, "ultrasonic_offset_cm": 8.0,
                                 "colour_behind_cm": 5.0, "colour_separation_cm": 12.0, "max_motor_dps": 1050.0}
    ticks = [l for l in lines if l["type"] == "tick"]
    readings = [t["us"] for t in ticks if "us" in t]
    assert "us" in ticks[0]
    assert 255 in readings or 255.0 in readings          # the cone sees no wall part of the turn
    assert any(r < 60 for r in readings)                 # and a wall near the corner the rest
    # written only when it changed: two consecutive written values always differ
    last = None
    for t in ticks:
        if "us" in t:
            assert t["us"] != last
            last = t["us"]


def test_each_trip_writes_its_plan(tmp_path):
    lines = sim(tmp_path, "competition.yaml", "--seed", "1")
    plans = [l for l in lines if l.get("kind") == "plan"]
    assert len(plans) >= 2                               # to the launch point, back to the start
    reached = [l["point"] for l in lines if l.get("kind") == "goal_reached"]
    for goal in reached:                                 # each goal reached was the end of a plan
        assert any(p["points"] and p["points"][-1] == goal for p in plans), goal

"""missions/umbmark.yaml end to end: every run starts from the known start pose, and the
summary reports E_max,syst with the corrector on (the estimate) and off (the odometer alone)."""
import json
import math
import os

import pytest

from executive.cli import main

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
MISSION = os.path.join(REPO, "missions", "umbmark.yaml")
EMPTY = os.path.join(REPO, "missions", "fields", "empty.yaml")
SYSTEMATIC = ["--set", "driver.left_diameter_factor=1.005", "--set", "driver.right_diameter_factor=0.995",
              "--set", "driver.wheelbase_factor=1.02"]
START_CM = (6 * 30.48, 3 * 30.48)


def sim(out, *extra):
    code = main(["sim", MISSION, "--field", EMPTY, "--out", str(out), *SYSTEMATIC, *extra])
    with open(os.path.join(str(out), "summary.json"), encoding="utf-8") as fh:
        summary = json.load(fh)
    events = []
    with open(os.path.join(str(out), "trace.jsonl"), encoding="utf-8") as fh:
        for line in fh:
            e = json.loads(line)
            if e.get("type") == "event":
                events.append(e)
    return code, summary, events


@pytest.fixture(scope="module")
def umbmark(tmp_path_factory):
    return sim(tmp_path_factory.mktemp("umbmark"))


def test_the_summary_reports_both_figures_and_the_improvement(umbmark):
    code, summary, _ = umbmark
    assert code == 0 and summary["success"], summary["reason"]
    u = summary["results"]["umbmark"]
    assert u["runs"] == {"cw": 5, "ccw": 5}
    on, off = u["corrector_on"]["emax_syst_cm"], u["corrector_off"]["emax_syst_cm"]
    assert off > 20.0            # the systematic errors show without the corrections
    assert on < 4.0
    assert u["improvement"] == pytest.approx(off / on, rel=1e-3)
    assert u["improvement"] >= 10.0
    assert summary["collisions"] == 0


def test_every_run_starts_from_the_known_start_pose(umbmark):
    _, _, events = umbmark
    starts = [e for e in events if e.get("kind") == "umbmark_start"]
    assert len(starts) == 10
    for e in starts:
        x, y, theta = e["true"]
        # back at the start tile centre, heading north: drift from one run does not reach the next
        assert math.hypot(x - START_CM[0], y - START_CM[1]) < 2.0, e
        assert abs((theta + 180.0) % 360.0 - 180.0) < 1.5, e
        # and the robot knows it: the estimate agrees with the truth
        ex, ey, etheta = e["est"]
        assert math.hypot(ex - x, ey - y) < 1.5, e


def test_the_odometer_alone_is_what_the_corrector_switched_off_gives(run_mission, tmp_path):
    # one counter-clockwise run from a known start, as benchmarks/umbmark.py runs it
    field = tmp_path / "start.yaml"
    field.write_text("field:\n  size_tiles: [12, 12]\n  start_corner: 0\n"
                     "  start: {pose: [6, 3, 0], error_cm: 0}\n  obstacles: []\n  targets: []\n")
    mission = tmp_path / "one_run.yaml"
    mission.write_text(f"mission: one_run\ninclude: {MISSION}\nroot:\n  sequence:\n    children:\n"
                       "      - set_pose: {x: 6, y: 3, theta: 0}\n      - subtree: run_ccw\n")
    systematic = {"left_diameter_factor": 1.005, "right_diameter_factor": 0.995, "wheelbase_factor": 1.02}
    on = run_mission(str(mission), field=str(field), overrides={"driver": systematic})
    off = run_mission(str(mission), field=str(field), overrides={"driver": systematic,
                                                                  "odometry_corrector": {"enabled": False}})
    run_on, = on.results["umbmark"]["errors_cm"]
    run_off, = off.results["umbmark"]["errors_cm"]
    assert on.results["umbmark"]["corrector"] == "on" and off.results["umbmark"]["corrector"] == "off"
    # the same square on the tachometers: the corrections undone are the corrector switched off
    assert run_on["off"] == pytest.approx(run_off["off"], abs=0.01)
    assert run_off["on"] == pytest.approx(run_off["off"], abs=0.01)
    assert math.hypot(*run_on["off"]) > 20.0 and math.hypot(*run_on["on"]) < 4.0

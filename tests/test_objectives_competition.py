"""The shipped competition is judged by its objectives: the default run meets them all; the run
with systematic wheel errors and the corrector off used to report SUCCESS (exit 0) while the robot
was lost, and now fails, naming what was missed; a time limit too short sends the robot home."""
import json
import os

import pytest

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMPETITION = os.path.join(ROOT, "missions", "competition.yaml")
SYSTEMATIC = ["--set", "driver.left_diameter_factor=0.995", "--set", "driver.wheelbase_factor=1.01",
              "--set", "odometry_corrector.enabled=false"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for name, extra in (("default", []), ("systematic", SYSTEMATIC), ("short", ["--time-limit", "60"])):
        folder = tmp_path_factory.mktemp(name)
        code = main(["sim", COMPETITION, "--out", str(folder), *extra])
        out[name] = (code, json.loads((folder / "summary.json").read_text()),
                     [json.loads(l) for l in (folder / "trace.jsonl").read_text().splitlines()])
    return out


def met(summary):
    return {o["name"]: o["met"] for o in summary["objectives"]}


def test_the_default_competition_meets_every_objective(runs):
    code, s, lines = runs["default"]
    assert code == 0 and s["success"] is True and s["reason"] == "mission complete"
    assert met(s) == {"hits": True, "back_home": True, "collisions": True, "pose_error": True, "time": True}
    hits = s["objectives"][0]
    assert hits["name"] == "hits" and hits["required"] == s["shots"] == hits["value"] == s["hits"] > 0
    assert s["time_limit"] == {"limit_s": 300.0, "hit": False, "at_s": None}
    assert lines[-1]["objectives"] == s["objectives"]


def test_the_systematic_error_run_fails_naming_the_unmet_objectives(runs):
    code, s, _ = runs["systematic"]
    assert code == 1 and s["status"] == "SUCCESS" and s["success"] is False
    missed = [name for name, ok in met(s).items() if ok is False]
    assert {"back_home", "pose_error"} <= set(missed)
    assert s["reason"].startswith("mission complete, but objectives not met: ")
    assert all(f"{name}: " in s["reason"] for name in missed)
    assert s["tree_reason"] == "mission complete"


def test_a_short_time_limit_stops_the_mission_and_returns_home(runs):
    code, s, lines = runs["short"]
    assert code == 1 and s["success"] is False
    assert s["time_limit"]["hit"] is True and s["time_limit"]["at_s"] == pytest.approx(60.0, abs=0.05)
    assert s["time_limit"]["fallback"] == "back to start (time is up)"
    assert met(s)["time"] is False and met(s)["back_home"] is True
    assert "time limit of 60 s ran out" in s["reason"] and "on_timeout 'back to start (time is up)' succeeded" \
        in s["reason"]
    event = next(l for l in lines if l.get("kind") == "time_limit")
    # the branch running at the limit was stopped: its node is no longer RUNNING after that tick
    running = event["running"]
    later = [l for l in lines if l["type"] == "tick" and l["t"] >= event["t"] and running in l.get("nodes", {})]
    assert later and later[0]["nodes"][running] == "INVALID"

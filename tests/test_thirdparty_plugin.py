"""A third-party distribution adds a behaviour and a driver through the entry
point group, and a mission uses them, without touching the project."""
import json
import os
import subprocess
import sys
import textwrap

import pytest

PKG = '''
"""istallion-hello: a third-party plugin distribution."""
import math
from executive import Behaviour, Driver, Port, Pose, SensorFrame, Status


class Greet(Behaviour):
    TYPE = "greet"
    DESCRIPTION = "log a greeting N times, one per tick"
    PORTS = (Port("times", "int", 2, description="how many greetings", min=1),
             Port("who", "str", "world", description="whom to greet"))

    def initialise(self):
        self.done = 0

    def update(self):
        self.done += 1
        self.robot.event("greeting", text="hello " + self.param("who"))
        return Status.SUCCESS if self.done >= self.param("times") else Status.RUNNING


class ToyDriver(Driver):
    NAME = "toy"
    SIMULATED = True
    PORTS = (Port("seed", "int", 0, description="unused"),)

    def bind(self, robot):
        super().bind(robot)
        self.t = 0.0

    def read(self):
        return SensorFrame(self.t, {"left": 0, "right": 0, "m1": 0, "m2": 0}, 255.0, {})

    def command(self, speeds):
        pass

    def advance(self, dt):
        self.t += dt

    def stop_all(self):
        pass

    def true_pose(self):
        return Pose(1.0, 2.0, 3.0)


def register(registry):
    registry.add_behaviour(Greet)
    registry.add_module(ToyDriver)
'''


@pytest.fixture
def thirdparty(tmp_path):
    site = tmp_path / "site"
    (site / "istallion_hello").mkdir(parents=True)
    (site / "istallion_hello" / "__init__.py").write_text(PKG)
    dist = site / "istallion_hello-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: istallion-hello\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[istallion.plugins]\nhello = istallion_hello:register\n")
    env = dict(os.environ, PYTHONPATH=str(site))
    return tmp_path, env


def istallion(args, env, cwd):
    return subprocess.run([sys.executable, "-m", "executive.cli", *args], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=60)


def test_thirdparty_behaviour_is_listed_and_runs(thirdparty):
    tmp, env = thirdparty
    out = istallion(["plugins", "--json"], env, tmp)
    assert out.returncode == 0, out.stderr
    info = json.loads(out.stdout)
    greet = next(b for b in info["behaviours"] if b["type"] == "greet")
    assert greet["plugin"] == "hello"
    assert [p["name"] for p in greet["ports"]] == ["times", "who"]
    assert any(m["role"] == "driver" and m["name"] == "toy" for m in info["modules"])

    (tmp / "robot.yaml").write_text("robot: toy\nmodules:\n  driver: {use: toy}\n")
    (tmp / "hello.yaml").write_text(textwrap.dedent("""\
        mission: hello
        root:
          sequence:
            children:
              - greet: {times: 3, who: plugins}
              - success
        """))
    assert istallion(["validate", "hello.yaml", "robot.yaml"], env, tmp).returncode == 0
    run = istallion(["sim", "hello.yaml", "--robot", "robot.yaml", "--out", "out"], env, tmp)
    assert run.returncode == 0, run.stderr
    summary = json.loads((tmp / "out" / "summary.json").read_text())
    assert summary["status"] == "SUCCESS" and summary["pose_true"] == {"x_cm": 1.0, "y_cm": 2.0, "theta_deg": 3.0}
    events = [json.loads(l) for l in (tmp / "out" / "trace.jsonl").read_text().splitlines()]
    assert [e["text"] for e in events if e.get("kind") == "greeting"] == ["hello plugins"] * 3


def test_thirdparty_parameters_are_checked(thirdparty):
    tmp, env = thirdparty
    (tmp / "bad.yaml").write_text("root:\n  greet: {times: 0, whom: x}\n")
    out = istallion(["validate", "bad.yaml"], env, tmp)
    assert out.returncode == 2
    assert "bad.yaml:2:18: greet: 'times' must be ≥ 1, got 0" in out.stderr
    assert "bad.yaml:2:21: greet: unknown parameter 'whom' (did you mean 'who'?)" in out.stderr


def test_without_the_distribution_the_type_is_unknown(tmp_path):
    (tmp_path / "hello.yaml").write_text("root:\n  greet: {}\n")
    out = istallion(["validate", "hello.yaml"], dict(os.environ), tmp_path)
    assert out.returncode == 2 and "unknown node type 'greet'" in out.stderr

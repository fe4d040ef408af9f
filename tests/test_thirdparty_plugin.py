"""A third-party distribution adds a behaviour, a driver and a module written
against the role classes through the entry point group, and a mission uses
them, without touching the project. A module that leaves out part of its
role's contract is refused when it registers."""
import json
import os
import subprocess
import sys
import textwrap

import pytest

PKG = '''
"""istallion-hello: a third-party plugin distribution."""
import math
from executive import (Behaviour, Output, Port, Pose, SensorFrame, Setting, SimulatedDriver, Status,
                       UltrasonicFilter)


class LatestEcho(UltrasonicFilter):
    """No filtering: the last raw reading, halved when `halve` is set (to see it used)."""

    NAME = "latest"
    SERVICE = True
    SETTINGS = (Setting("halve", "bool", False, description="report half the reading"),)

    def bind(self, robot):
        super().bind(robot)
        self._value, self._count = None, 0

    def update(self, frame, now):
        raw = frame.ultrasonic_cm
        self._value = raw / 2 if self.settings["halve"] else raw
        self._count += 1

    @property
    def distance_cm(self):
        return self._value

    @property
    def count(self):
        return self._count

    @property
    def window(self):
        return 1


class ReadEcho(Behaviour):
    TYPE = "read_echo"
    DESCRIPTION = "write the filtered ultrasonic distance to the blackboard"
    REQUIRES = ("ultrasonic_filter",)
    PORTS = (Output("distance", "float", "echo_cm", description="where the distance goes"),)

    def update(self):
        echo = self.robot.module("ultrasonic_filter")
        if echo.distance_cm is None:
            return Status.RUNNING
        self.write("distance", echo.distance_cm)
        return Status.SUCCESS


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


class ToyDriver(SimulatedDriver):
    NAME = "toy"
    SETTINGS = (Setting("seed", "int", 0, description="unused"),)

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
    registry.add_behaviour(ReadEcho)
    registry.add_module(ToyDriver)
    registry.add_module(LatestEcho)
'''

BROKEN = '''
"""istallion-broken: an ultrasonic filter that forgot part of its contract."""
from executive import Module, UltrasonicFilter


class NoWindow(UltrasonicFilter):
    NAME = "nowindow"

    @property
    def distance_cm(self):
        return None

    @property
    def count(self):
        return 0


class NotAFilter(Module):
    ROLE = "ultrasonic_filter"
    NAME = "plain"


def register(registry):
    registry.add_module(NoWindow)


def register_plain(registry):
    registry.add_module(NotAFilter)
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


@pytest.fixture
def broken(thirdparty):
    tmp, env = thirdparty
    site = tmp / "site"
    (site / "istallion_broken").mkdir()
    (site / "istallion_broken" / "__init__.py").write_text(BROKEN)
    dist = site / "istallion_broken-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: istallion-broken\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[istallion.plugins]\nbroken = istallion_broken:register\n"
                                            "plain = istallion_broken:register_plain\n")
    return tmp, env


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


def test_thirdparty_module_written_against_its_role_class_works(thirdparty):
    tmp, env = thirdparty
    (tmp / "robot.yaml").write_text("robot: toy\nmodules:\n  driver: {use: toy}\n"
                                    "  ultrasonic_filter: {use: latest, halve: true}\n")
    (tmp / "echo.yaml").write_text(textwrap.dedent("""\
        mission: echo
        root:
          sequence:
            children:
              - read_echo: {distance: measured}
              - check: {key: measured, op: "==", value: 127.5}
        """))
    run = istallion(["sim", "echo.yaml", "--robot", "robot.yaml", "--out", "out"], env, tmp)
    assert run.returncode == 0, run.stderr + run.stdout
    ticks = [json.loads(l) for l in (tmp / "out" / "trace.jsonl").read_text().splitlines()]
    # the output went to the key the mission named, with the module's (halved) value
    assert any(t.get("bb", {}).get("measured") == 127.5 for t in ticks)
    info = json.loads(istallion(["plugins", "--json"], env, tmp).stdout)
    echo = next(b for b in info["behaviours"] if b["type"] == "read_echo")
    assert echo["outputs"] == ["distance"] and echo["ports"][0]["direction"] == "out"


def test_module_missing_part_of_its_role_is_refused_naming_it(broken):
    tmp, env = broken
    out = istallion(["plugins", "--json"], env, tmp)
    assert out.returncode == 0
    assert ("plugin 'broken' failed to load: RegistryError: broken: NoWindow (ultrasonic_filter "
            "'nowindow') does not implement UltrasonicFilter.window") in out.stderr
    assert ("plugin 'plain' failed to load: RegistryError: plain: NotAFilter (ultrasonic_filter 'plain') "
            "must subclass executive.roles.UltrasonicFilter") in out.stderr
    info = json.loads(out.stdout)
    assert not any(m["name"] in ("nowindow", "plain") for m in info["modules"])
    # the good plugin beside them still loads
    assert any(m["name"] == "latest" for m in info["modules"])

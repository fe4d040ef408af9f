"""A simulated robot run with its MAVLink link on a free loopback port, in a thread,
and a pymavlink ground station (wall clock) in the test's thread.

The simulation runs free (SimClock); the link holds the robot until
MISSION_START, pacing the held cycles to the wall clock, then the mission runs
as fast as the computer goes.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

from executive import Driver, SensorFrame
from executive.config import load_robot_config
from executive.mission import load_mission
from executive.registry import default_registry
from executive.runtime import Runner

from plugins.mavlink.gcs_client import GroundStation

from .helpers import free_port

ROOT = Path(__file__).resolve().parents[3]
MISSIONS = ROOT / "missions"
SIM_LINK = MISSIONS / "robots" / "sim-link.yaml"
ISTALLION = Path(sys.executable).parent / "istallion"


class BenchDriver(Driver):
    """A real robot on the bench, as far as the link can tell: a hardware driver (no
    simulator behind it, so the run is on the wall clock); its motors do not move."""

    NAME = "bench"

    def read(self) -> SensorFrame:
        return SensorFrame(0.0, {"left": 0, "right": 0, "m1": 0, "m2": 0}, 100.0, {"left": 50.0, "right": 50.0})

    def command(self, speeds) -> None:
        pass

    def stop_all(self) -> None:
        pass


class SimRun:
    """driver: a driver class instead of the config's (BenchDriver: a real run)."""

    def __init__(self, tmp_path, mission: str = "waypoints.yaml", robot: Path = SIM_LINK,
                 link: dict | None = None, realtime: bool = False, max_time_s: float | None = None,
                 seed: int = 1, driver: type | None = None):
        self.port = free_port()
        self.trace_path = str(Path(tmp_path) / "trace.jsonl")
        registry = default_registry()
        path = mission if os.path.isabs(str(mission)) else str(MISSIONS / mission)
        self.mission = load_mission(path, registry)
        config = load_robot_config(str(robot), registry)
        overrides = {"link": {"url": f"udpin:127.0.0.1:{self.port}", **(link or {})},
                     "driver": {"seed": seed}}
        if driver is not None:
            config = config.with_module("driver", driver)
            del overrides["driver"]
        self.runner = Runner(self.mission, config, trace_path=self.trace_path, overrides=overrides,
                             seed=seed, realtime=realtime, max_time_s=max_time_s)
        self.result = None
        self.error = None
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        try:
            self.result = self.runner.run()
        except BaseException as exc:      # surfaced by wait()
            self.error = exc

    def gcs(self, **kw) -> GroundStation:
        kw.setdefault("heartbeat_hz", 5.0)
        return GroundStation(f"udpout:127.0.0.1:{self.port}", **kw)

    def wait(self, timeout: float = 30.0):
        self.thread.join(timeout)
        if self.thread.is_alive():
            self.runner.request_stop("test timed out")
            self.thread.join(5)
            raise AssertionError(f"the run did not end within {timeout:g} s")
        if self.error is not None:
            raise self.error
        return self.result

    @property
    def link(self):
        robot = self.runner.robot
        return robot.module("link") if robot is not None else None

    def lines(self) -> list[dict]:
        with open(self.trace_path, encoding="utf-8") as fh:
            return [json.loads(line) for line in fh if line.strip()]

    def events(self, kind: str | None = None) -> list[dict]:
        return [e for e in self.lines() if e.get("type") == "event" and (kind is None or e["kind"] == kind)]


def drive(gcs: GroundStation, until, timeout: float = 20.0):
    """Poll the ground station (wall clock) until until(msg) is true for a message; returns it."""
    return gcs.until(lambda m: m if until(m) else None, timeout)


def wait_for(condition, timeout: float = 20.0, gcs: GroundStation | None = None):
    """Until condition() is true (polling gcs meanwhile, so its heartbeat goes on)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if gcs is not None:
            gcs.poll()
        if condition():
            return
        time.sleep(0.01)
    raise AssertionError("condition not met in time")


def istallion(*args, **kw) -> subprocess.Popen:
    """`istallion ARGS` in a child process, from the repository root (stderr into stdout
    unless kw says otherwise)."""
    kw.setdefault("stderr", subprocess.STDOUT)
    return subprocess.Popen([str(ISTALLION), *args], cwd=str(ROOT), stdout=subprocess.PIPE, text=True, **kw)


def summary(out_dir) -> dict:
    with open(Path(out_dir) / "summary.json", encoding="utf-8") as fh:
        return json.load(fh)

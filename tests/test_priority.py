"""A wall-clock control loop runs at SCHED_FIFO where the OS allows it (control.realtime_priority),
says what it got in summary.json, gives it back at the end, and never passes it to processes it starts."""
import json
import os
import subprocess
import sys

import pytest

from executive.cli import main
from executive.priority import raise_priority, restore

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
MINIMAL = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")

pytestmark = pytest.mark.skipif(not hasattr(os, "sched_setscheduler"), reason="POSIX scheduling")


def _fifo_allowed() -> bool:
    got, old = raise_priority(1)
    restore(old)
    return got.startswith("SCHED_FIFO")


def test_the_loop_is_raised_and_put_back_and_children_stay_normal():
    if not _fifo_allowed():
        pytest.skip("SCHED_FIFO not permitted here")
    before = os.sched_getscheduler(0)
    got, old = raise_priority(10)
    try:
        assert got == "SCHED_FIFO 10" and os.sched_getscheduler(0) & ~os.SCHED_RESET_ON_FORK == os.SCHED_FIFO
        child = subprocess.run([sys.executable, "-c", "import os; print(os.sched_getscheduler(0))"],
                               capture_output=True, text=True, check=True)
        assert int(child.stdout) == os.SCHED_OTHER  # the monitor, a browser: never real-time
    finally:
        restore(old)
    assert os.sched_getscheduler(0) == before


def test_not_permitted_is_said_not_fatal(monkeypatch):
    def refuse(*args):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    got, old = raise_priority(10)
    assert old is None and got.startswith("normal (SCHED_FIFO 10 not permitted: Operation not permitted")
    assert raise_priority(0) == ("normal (control.realtime_priority is 0)", None)


def test_a_paced_run_says_its_scheduling_and_a_fast_one_has_none(tmp_path):
    robot = tmp_path / "r.yaml"
    robot.write_text(f"include: {MINIMAL}\ncontrol: {{max_time_s: 0.5}}\n")
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nroot: {wait: {seconds: 0.2}}\n")
    assert main(["sim", str(mission), "--robot", str(robot), "--realtime", "--out", str(tmp_path / "rt")]) == 0
    paced = json.loads((tmp_path / "rt" / "summary.json").read_text())
    assert paced["scheduling"] == ("SCHED_FIFO 10" if _fifo_allowed() else paced["scheduling"])
    assert paced["scheduling"].startswith(("SCHED_FIFO", "normal ("))
    assert os.sched_getscheduler(0) == os.SCHED_OTHER  # given back
    assert main(["sim", str(mission), "--robot", str(robot), "--out", str(tmp_path / "fast")]) == 0
    assert "scheduling" not in json.loads((tmp_path / "fast" / "summary.json").read_text())

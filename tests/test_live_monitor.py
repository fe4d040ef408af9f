"""`istallion sim/run --monitor [HOST:]PORT`: the web monitor served live, in a
process of its own, on the trace the run writes; stopped at the end when nobody
is at a terminal; a bad value is one line and exit 2 before the run starts."""
import json
import os
import re
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

import pytest

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROBOT = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
# about 2 s of simulated time: long enough to watch at --realtime
MISSION = "root:\n  sequence:\n    children:\n      - drive: {distance_cm: 30}\n      - rotate: {angle_deg: 45}\n"

pytest.importorskip("aiohttp")


def monitors_of(trace) -> list[int]:
    """The pids of `istallion monitor` processes serving `trace` (read from /proc)."""
    pids = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as fh:
                words = fh.read().split(b"\0")
        except OSError:
            continue
        if b"monitor" in words and str(trace).encode() in words:
            pids.append(int(pid))
    return pids


def state(url):
    """/api/state, or None while the monitor waits for the run's first lines (503)."""
    try:
        with urllib.request.urlopen(url + "api/state", timeout=5) as resp:
            return json.loads(resp.read())
    except urllib.error.HTTPError as exc:
        assert exc.code == 503, exc
        return None


def test_a_live_run_is_served_while_it_runs_and_the_monitor_stops_after(tmp_path):
    mission = tmp_path / "m.yaml"
    mission.write_text(MISSION)
    out = tmp_path / "out"
    out.mkdir()
    (out / "trace.jsonl").write_text('{"type":"start","old":true}\n')  # an older run's trace: replaced
    proc = subprocess.Popen([sys.executable, "-m", "executive.cli", "sim", str(mission), "--robot", ROBOT,
                             "--realtime", "--monitor", "127.0.0.1:0", "--out", str(out)], cwd=ROOT,
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        assert m, (line, proc.stderr.read() if proc.poll() is not None else "")
        url = m.group(0)
        ticks = []
        while proc.poll() is None and len(set(ticks)) < 5:
            s = state(url)
            if s is not None:
                assert "old" not in json.dumps(s)
                ticks.append(s["tick"])
            time.sleep(0.02)
        assert proc.poll() is None, "the run ended before the monitor showed it"
        moving = sorted(set(ticks))
        assert len(moving) >= 3 and ticks == sorted(ticks), ticks[:50]
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    assert "Traceback" not in stderr
    assert "succeeded" in stdout or "SUCCESS" in stdout
    assert monitors_of(out / "trace.jsonl") == []
    with pytest.raises(OSError):  # nobody serves there any more
        socket.create_connection(("127.0.0.1", int(m.group(1))), timeout=2).close()


@pytest.mark.parametrize("value, message", [
    ("foo", "--monitor foo: give [HOST:]PORT"),
    ("70000", "--monitor 70000: the port must be 0 to 65535"),
    ("127.0.0.1:x", "--monitor 127.0.0.1:x: give [HOST:]PORT"),
    ("taken", "the address is in use"),
])
def test_a_bad_monitor_value_is_one_line_and_exit_2_before_the_run(tmp_path, capsys, value, message):
    mission = tmp_path / "m.yaml"
    mission.write_text(MISSION)
    out = tmp_path / "out"
    out.mkdir()
    old = out / "trace.jsonl"
    old.write_text("an older run\n")
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        if value == "taken":
            value = f"127.0.0.1:{taken.getsockname()[1]}"
        rc = main(["sim", str(mission), "--robot", ROBOT, "--monitor", value, "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert old.read_text() == "an older run\n"  # nothing ran, nothing recorded was lost
    assert not (out / "summary.json").exists()


def test_without_the_monitor_plugin_it_says_so(tmp_path, capsys, monkeypatch):
    import copy

    import executive.cli as cli

    real = cli.default_registry()
    bare = copy.copy(real)
    bare.commands = {k: v for k, v in real.commands.items() if k != "monitor"}
    monkeypatch.setattr(cli, "default_registry", lambda: bare)
    mission = tmp_path / "m.yaml"
    mission.write_text(MISSION)
    rc = main(["sim", str(mission), "--robot", ROBOT, "--monitor", "0", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "is not installed" in err
    assert "--monitor 0: the monitor plugin" in err
    assert not (tmp_path / "out" / "trace.jsonl").exists()


def test_a_bad_monitor_address_makes_no_output_folder(tmp_path, capsys):
    mission = tmp_path / "m.yaml"
    mission.write_text(MISSION)
    out = tmp_path / "new"
    assert main(["sim", str(mission), "--robot", ROBOT, "--monitor", "abc:def", "--out", str(out)]) == 2
    assert "--monitor abc:def: give [HOST:]PORT" in capsys.readouterr().err
    assert not out.exists()   # it used to be left behind, empty

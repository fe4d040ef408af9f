"""`istallion monitor` as a user runs it: it prints the URL and serves; bad
input is one line and exit 2."""
import os
import re
import signal
import socket
import subprocess
import sys
import urllib.request

import pytest

from executive.cli import main

from .conftest import ROOT, get_json


def run_monitor(*args):
    """The command started as a user starts it; (process, URL it printed)."""
    proc = subprocess.Popen([sys.executable, "-m", "executive.cli", "monitor", *map(str, args)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    m = re.search(r"http://\S+", line)
    if not m:
        proc.kill()
        raise AssertionError(f"no URL printed: {line!r} {proc.stderr.read()}")
    return proc, m.group(0)


def test_the_command_serves_a_trace_and_stops_cleanly(failing_trace):
    proc, url = run_monitor(failing_trace, "--port", "0")
    try:
        assert url.startswith("http://127.0.0.1:")
        code, state = get_json(url + "api/state")
        assert code == 200 and state["ended"] is True
        with urllib.request.urlopen(url, timeout=10) as resp:
            assert b"<title>" in resp.read()
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert "Traceback" not in err


def test_a_run_folder_is_its_trace(failing_trace):
    proc, url = run_monitor(failing_trace.parent, "--port", "0")
    try:
        assert get_json(url + "api/info")[1]["mode"] == "trace"
    finally:
        proc.terminate()
        proc.communicate(timeout=10)
    assert proc.returncode == 0


@pytest.mark.parametrize("args, message", [
    (["nowhere.jsonl"], "istallion monitor: nowhere.jsonl: no such file or folder"),
    (["missions/square.yaml"], "istallion monitor: missions/square.yaml:1: not an iStallion trace: not JSON"),
    (["missions"], "istallion monitor: missions: neither a sweep folder (no sweep.json) nor a run folder "
                   "(no trace.jsonl)"),
    (["x.jsonl", "--port", "70000"], "istallion monitor: --port must be 0 to 65535, got 70000"),
])
def test_bad_input_is_one_line_and_exit_2(args, message, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    assert main(["monitor", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(message), err


def test_a_port_in_use_is_one_line(failing_trace, capsys):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert main(["monitor", str(failing_trace), "--port", str(port)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"istallion monitor: cannot serve on 127.0.0.1:{port}: the address is in use"], err


def test_the_command_is_registered_by_the_plugin():
    out = subprocess.run([sys.executable, "-m", "executive.cli", "--help"], cwd=ROOT, capture_output=True,
                         text=True, timeout=60, env={**os.environ, "COLUMNS": "200"})
    assert re.search(r"monitor\s+watch a run in the browser", out.stdout), out.stdout

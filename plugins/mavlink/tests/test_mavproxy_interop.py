"""The real MAVProxy 1.8 against the vehicle (wall clock), driven through its command line.

Checks the MAVProxy quirks README.md lists: FTP tried first for parameters (we NAK it,
MAVProxy falls back), `wp load` scales local x/y by 1e7 (the vehicle detects
it), several download requests and no final ACK, upper-cased names.
"""
import queue
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from executive.geometry import TILE_CM
from plugins.mavlink.keys import load_signing_key
from plugins.mavlink.mission import fire, waypoint
from plugins.mavlink.vehicle import Vehicle

from .helpers import free_port

MAVPROXY = Path(sys.executable).parent / "mavproxy.py"

# QGC WPL 110: seq current frame command p1 p2 p3 p4 x y z autocontinue; x/y = NED metres
WAYPOINTS = """QGC WPL 110
0 0 1 16 0 0 0 0 0.6096 0.3048 0 1
1 0 2 31010 2 0 0 0 0 0 0 1
2 0 1 16 0 0 0 0 1.2192 1.0668 0 1
"""


class MAVProxy:
    def __init__(self, port, cwd):
        self.proc = subprocess.Popen([sys.executable, str(MAVPROXY), f"--master=udpout:127.0.0.1:{port}",
                                      "--no-state"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, cwd=cwd)
        self.lines = queue.Queue()
        self.log = []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.put(line.rstrip())

    def send(self, command):
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def close(self):
        try:
            self.proc.stdin.close()          # EOF on its input ends MAVProxy
            self.proc.wait(timeout=5)
        except Exception:
            pass
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=3)
        self.reader.join(timeout=3)          # reads to EOF once MAVProxy is gone
        self.proc.stdout.close()


def until(vehicle, mp, events, text, timeout=15.0):
    """Service the vehicle on the wall clock until MAVProxy prints a line containing text."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        vehicle.service(time.monotonic())
        events.extend(vehicle.drain_events())
        try:
            line = mp.lines.get(timeout=0.01)
        except queue.Empty:
            continue
        mp.log.append(line)
        if text in line:
            return line
    raise AssertionError(f"MAVProxy never said {text!r}; it said:\n" + "\n".join(mp.log))


needs_mavproxy = pytest.mark.skipif(not MAVPROXY.exists(), reason="MAVProxy is not installed here")


@needs_mavproxy
def test_mavproxy_params_mission_and_commands(tmp_path):
    (tmp_path / "m.txt").write_text(WAYPOINTS)
    port = free_port()
    vehicle = Vehicle(f"udpin:127.0.0.1:{port}")
    mp = MAVProxy(port, tmp_path)
    events = []
    try:
        until(vehicle, mp, events, f"Received {len(vehicle.params)} parameters")
        assert vehicle.stats()["ftp_naks"] >= 1                 # FTP was tried and refused at once
        mp.send("param set start_corner 2")                      # lower case: MAVProxy upper-cases
        mp.send("wp load m.txt")
        until(vehicle, mp, events, "Got MISSION_ACK: TYPE_MISSION: ACCEPTED")
        assert vehicle.params.get("START_CORNER") == 2
        assert vehicle.mission_items() == [waypoint(TILE_CM, 2 * TILE_CM), fire(2),
                                           waypoint(3.5 * TILE_CM, 4 * TILE_CM)]
        mp.send("wp list")
        # MAVProxy divides MAVLink's metres*1e4 by 1e7 again: it shows metres / 1000
        line = until(vehicle, mp, events, "16 1 0.0012192")
        assert "0.0010668" in line
        mp.send("long MISSION_START 0 0")
        until(vehicle, mp, events, "MISSION_START: ACCEPTED")
        mp.send("disarm force")
        until(vehicle, mp, events, "COMPONENT_ARM_DISARM: ACCEPTED")
        kinds = [e["kind"] for e in events]
        assert kinds[:1] == ["param"] and "mission" in kinds
        assert kinds[-2:] == ["start", "estop"]
        assert vehicle.stats()["handler_errors"] == 0
        assert not [line for line in mp.log if "fence breach" in line]
    finally:
        mp.close()
        vehicle.close()


@needs_mavproxy
def test_mavproxy_signing_passphrase_matches_load_signing_key(tmp_path):
    port = free_port()
    vehicle = Vehicle(f"udpin:127.0.0.1:{port}",
                      signing_key=load_signing_key("KEY", environ={"KEY": "istallion-passphrase"}))
    mp = MAVProxy(port, tmp_path)
    events = []
    try:
        mp.send("signing key istallion-passphrase")
        until(vehicle, mp, events, f"Received {len(vehicle.params)} parameters")
        mp.send("long MISSION_START 0 0")
        until(vehicle, mp, events, "MISSION_START: ACCEPTED")
        assert {"kind": "start", "first": 0, "last": 0} in events
        s = vehicle.stats()
        assert s["signed_ok"] > 5 and s["signing_bad_signature"] == 0
    finally:
        mp.close()
        vehicle.close()

"""MAVProxy, a real and unmodified ground station, drives `istallion sim ... --link` through its
command line: it connects, fetches and sets parameters, uploads a QGC WPL 110 file with
`wp load`, starts the mission, and the simulated robot completes it."""
import json
import math
import queue
import time

import pytest

from executive.geometry import TILE_CM
from plugins.mavlink.geo import field_to_geo, origin_from

from .helpers import free_port
from .runrig import MISSIONS, istallion, summary
from .test_mavproxy_interop import MAVPROXY, MAVProxy

pytestmark = pytest.mark.skipif(not MAVPROXY.exists(), reason=f"MAVProxy is not installed ({MAVPROXY} "
                                "missing; `make setup` installs it)")


def until(mp, text, timeout=20.0, proc=None):
    """Read MAVProxy's output until a line contains text."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            line = mp.lines.get(timeout=0.05)
        except queue.Empty:
            if proc is not None and proc.poll() is not None:
                break
            continue
        mp.log.append(line)
        if text in line:
            return line
    raise AssertionError(f"MAVProxy never said {text!r}; it said:\n" + "\n".join(mp.log[-40:]))


def run_with_mavproxy(tmp_path, mission, commands, *sim_args):
    """`istallion sim MISSION --link [SIM_ARGS]`; MAVProxy runs `commands` ((line, wait-for text) pairs)."""
    port = free_port()
    out = tmp_path / "out"
    sim = istallion("sim", mission, "--link", f"udpin:127.0.0.1:{port}", "--out", str(out), *sim_args)
    mp = MAVProxy(port, tmp_path)
    try:
        until(mp, "Received 9 parameters")             # FTP refused at once, then PARAM_REQUEST_LIST
        for line, wait in commands:
            mp.send(line)
            if wait:
                until(mp, wait)
        sim_out, _ = sim.communicate(timeout=60)
    finally:
        mp.close()
        if sim.poll() is None:
            sim.kill()
            sim.communicate()
    assert sim.returncode == 0, sim_out + "\n".join(mp.log[-30:])
    return summary(out), mp.log


def test_mavproxy_uploads_waypoints_and_the_robot_completes_them(tmp_path):
    wp = MISSIONS / "instructions" / "waypoints.waypoints"
    s, log = run_with_mavproxy(tmp_path, "missions/waypoints.yaml", [
        ("param set balls 2", "BALLS"),
        ("param show BALLS", "BALLS            2"),
        (f"wp load {wp}", "Got MISSION_ACK: TYPE_MISSION: ACCEPTED"),
        ("long MISSION_START 0 0", "MISSION_START: ACCEPTED"),
    ])
    assert s["success"], s["reason"]
    assert s["shots"] == 2                           # the fire item: both balls of the magazine of 2
    assert s["localization"]["corner"] == 0


def test_mavproxy_sets_the_competition_parameters_and_starts_it(tmp_path):
    s, log = run_with_mavproxy(tmp_path, "missions/competition.yaml", [
        ("param set LAUNCH_Y 4.6", "LAUNCH_Y"),
        ("param set BALLS 1", "BALLS"),
        ("param set START_CORNER 9", None),              # out of range: refused, the old value kept
        ("param fetch", "Received 9 parameters"),
        ("param show START_CORNER", "START_CORNER     0"),
        ("long MISSION_START 0 0", "MISSION_START: ACCEPTED"),
    ])
    assert s["success"], s["reason"]
    assert s["shots"] == 1 and s["hits"] == 1


def test_mavproxy_wp_load_in_a_global_frame_with_the_origin_set(tmp_path):
    """A QGC WPL file in latitude / longitude (frame 3, GLOBAL_RELATIVE_ALT), as a map planner writes
    it, against the robot with a geographic origin; `mode AUTO` starts it (a mode change)."""
    origin = origin_from([47.397742, 8.545594, 0.0, 488.0])        # missions/robots/sim-link-geo.yaml
    points = [(2, 3), (3.5, 4)]
    lines = ["QGC WPL 110"]
    for seq, (x, y) in enumerate(points):
        lat, lon = field_to_geo(origin, x * TILE_CM, y * TILE_CM)
        lines.append(f"{seq}\t0\t3\t16\t0\t0\t0\t0\t{lat:.8f}\t{lon:.8f}\t0\t1")
    wp = tmp_path / "geo.waypoints"
    wp.write_text("\n".join(lines) + "\n")
    s, log = run_with_mavproxy(tmp_path, "missions/waypoints.yaml", [
        (f"wp load {wp}", "Got MISSION_ACK: TYPE_MISSION: ACCEPTED"),
        ("mode AUTO", "DO_SET_MODE: ACCEPTED"),
    ], "--robot", "missions/robots/sim-link-geo.yaml", "--set", "link.param_types=real32")
    assert s["success"], s["reason"]
    trace = [json.loads(line) for line in (tmp_path / "out" / "trace.jsonl").read_text().splitlines()]
    reached = [e for e in trace if e.get("kind") == "goal_reached"]
    for (x, y), e in zip(points, reached):
        assert math.hypot(e["pose"][0] - x * TILE_CM, e["pose"][1] - y * TILE_CM) < 5.0, e

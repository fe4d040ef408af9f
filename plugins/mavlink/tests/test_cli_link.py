"""The command line: instructions through the link in-process (`istallion sim ... --instructions`
with a link in the robot config), and `istallion gcs` against `istallion sim --link`."""
import io
import json
import subprocess
import time

import pytest

from executive.cli import main as istallion_main
from plugins.mavlink.gcs_cli import main as gcs_main, read_instructions

from .helpers import free_port
from .runrig import MISSIONS, SIM_LINK, SimRun, istallion, summary, wait_for


def sim(tmp_path, *args):
    out = tmp_path / "out"
    code = istallion_main(["sim", *map(str, args), "--out", str(out), "--set", "link.url=udpin:127.0.0.1:0"])
    return code, out


def trace_events(out, kind):
    with open(out / "trace.jsonl", encoding="utf-8") as fh:
        return [e for e in map(json.loads, fh) if e.get("type") == "event" and e["kind"] == kind]


def test_waypoints_through_the_in_process_ground_station(tmp_path, capsys):
    code, out = sim(tmp_path, MISSIONS / "waypoints.yaml", "--robot", SIM_LINK,
                    "--instructions", MISSIONS / "instructions" / "waypoints.yaml")
    assert "istallion: link:" not in capsys.readouterr().err      # no operator to tell
    s = summary(out)
    assert code == 0 and s["success"], s["reason"]
    assert [e["count"] for e in trace_events(out, "link_mission")] == [4]
    assert [e["seq"] for e in trace_events(out, "item_reached")] == [0, 1, 2, 3]
    assert trace_events(out, "link_start")
    assert s["shots"] == 2


def test_competition_parameters_only_over_the_link(tmp_path):
    ins = tmp_path / "ins.yaml"
    ins.write_text("parameters:\n  launch_point: [9.5, 4.6]\n  balls: 2\n")
    code, out = sim(tmp_path, MISSIONS / "competition.yaml", "--robot", SIM_LINK, "--instructions", ins)
    s = summary(out)
    assert code == 0 and s["success"], s["reason"]
    params = {e["param"]: e for e in trace_events(out, "link_param")}
    assert params["LAUNCH_Y"]["blackboard"] == [9.5, 4.6] and params["BALLS"]["blackboard"] == 2
    assert s["shots"] == 2                           # the magazine count came over the link


def test_a_parameter_out_of_range_fails_the_run_with_one_line(tmp_path, capsys):
    ins = tmp_path / "bad.yaml"
    ins.write_text("parameters:\n  balls: 25\n")        # the mission takes it; the link's BALLS is 0-20
    code, out = sim(tmp_path, MISSIONS / "competition.yaml", "--robot", SIM_LINK, "--instructions", ins)
    s = summary(out)
    assert code == 1 and not s["success"]
    assert "vehicle kept BALLS = 5 (asked for 25)" in s["reason"]
    assert "Traceback" not in capsys.readouterr().err


def test_istallion_gcs_runs_the_competition_against_istallion_sim_link(tmp_path):
    port = free_port()
    out = tmp_path / "out"
    proc = istallion("sim", "missions/competition.yaml", "--link", f"udpin:127.0.0.1:{port}",
                     "--out", str(out))
    ins = tmp_path / "ins.yaml"
    ins.write_text("parameters:\n  start_corner: 0\n  launch_point: [9.5, 4.6]\n  target: [9.5, 9.5]\n"
                   "  balls: 2\n")
    text = io.StringIO()
    try:
        code = gcs_main(["run", str(ins), "--url", f"udpout:127.0.0.1:{port}", "--timeout", "20"], out=text)
        sim_out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    log = text.getvalue()
    assert code == 0, log
    assert proc.returncode == 0, sim_out
    assert "mission done" in log and "LAUNCH_Y=4.6" in log
    s = summary(out)
    assert s["success"] and s["shots"] == 2
    assert s["localization"]["corner"] == 0
    # what gcs watched last is the run's end: its time, status and final pose
    last = [line for line in log.splitlines() if line.startswith("[")][-1]
    est = s["pose_est"]
    assert last.startswith(f"[{s['sim_time_s']:6.1f} s] done"), log
    assert f"x {est['x_cm']:6.1f} y {est['y_cm']:6.1f} cm" in last
    assert f"istallion: link: listening on udpin:127.0.0.1:{port}" in sim_out


def test_gcs_says_so_when_no_vehicle_answers(capsys):
    port = free_port()
    assert gcs_main(["start", "--url", f"udpout:127.0.0.1:{port}", "--timeout", "0.3"]) == 1
    assert "no HEARTBEAT from system 1" in capsys.readouterr().err


@pytest.mark.parametrize("text, message", [
    ("parameters: [1, 2]\n", "'parameters' is a mapping"),
    ("items:\n  - walk: [1, 2]\n", "2:5: an item is 'waypoint: [x, y]' or 'fire: N'"),
    ("items:\n  - waypoint: 3\n", "2:15: 'waypoint' must be a point"),
    ("colour: red\n", "1:1: unknown top-level key 'colour'"),
])
def test_bad_instructions_files_are_one_line_errors(tmp_path, capsys, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert gcs_main(["send", str(path), "--timeout", "0.2"]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_read_instructions_gives_parameters_and_records():
    params, items = read_instructions(str(MISSIONS / "instructions" / "waypoints.yaml"))
    assert params == {"start_corner": 0, "target": [9.5, 9.5], "balls": 3}
    assert [it["kind"] for it in items] == ["waypoint", "waypoint", "fire", "waypoint"]
    assert items[0]["x_cm"] == pytest.approx(3 * 30.48) and items[0]["y_cm"] == pytest.approx(4 * 30.48)
    assert items[2]["count"] == 2


# ---- what `istallion sim --link` says, and a port already taken -------------------------

def test_the_link_says_what_it_does_on_stderr(tmp_path, capsys):
    run = SimRun(tmp_path)                          # missions/waypoints.yaml, held until the start
    gcs = run.gcs()
    try:
        gcs.connect()
        gcs.set_param("BALLS", 3)
        gcs.upload_mission([{"waypoint": [2, 2]}])
        gcs.start()
        gcs.estop()
    finally:
        gcs.close()
    run.wait()
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("istallion: link: ")]
    said = "\n".join(lines)
    assert f"listening on udpin:127.0.0.1:{run.port}" in lines[0]
    assert "ground station connected: system 255 from 127.0.0.1:" in said
    assert "parameter BALLS = 3 (balls)" in said
    assert "mission received: 1 item" in said
    assert "started (MISSION_START)" in said
    assert "emergency stop" in said
    order = [next(i for i, line in enumerate(lines) if word in line)
             for word in ("listening", "connected", "BALLS", "mission received", "started")]
    assert order == sorted(order)


def test_a_second_sim_on_a_taken_port_fails_at_start(tmp_path):
    first = SimRun(tmp_path)                        # listens on its port, waiting for a ground station
    try:
        wait_for(lambda: first.link is not None and first.link.vehicle is not None)
        second = istallion("sim", "missions/competition.yaml", "--link", f"udpin:127.0.0.1:{first.port}",
                           "--out", str(tmp_path / "second"), stderr=subprocess.PIPE)
        try:
            stdout, stderr = second.communicate(timeout=30)
        finally:
            if second.poll() is None:
                second.kill()
                second.communicate()
    finally:
        first.runner.request_stop("test over")
        first.wait()
    assert second.returncode == 2, stdout + stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith(f"istallion: link: udpin:127.0.0.1:{first.port}: port {first.port} is in use")


@pytest.mark.parametrize("url", ["foo:bar", "udpin:127.0.0.1:99999"])
def test_a_bad_link_url_is_one_line_and_exit_2(tmp_path, capsys, url):
    code = istallion_main(["sim", str(MISSIONS / "competition.yaml"), "--link", url, "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith(f"istallion: link: {url}: ")


# ---- istallion gcs: --url checked, a refusal says why ------------------------------------

@pytest.mark.parametrize("url, why", [
    ("foo:bar", "write udpout:HOST:PORT"),
    ("127.0.0.1:14550", "did you mean udpout:127.0.0.1:14550"),
    ("udpout:127.0.0.1", "HOST:PORT"),
    ("udpout:127.0.0.1:abc", "the port is a number"),
    ("udpout:127.0.0.1:99999", "the port is a number from 1 to 65535"),
    ("udpout:127.0.0.1:0", "the port is a number from 1 to 65535"),
    ("tcp::14550", "no host"),
])
def test_gcs_url_is_checked(capsys, url, why):
    t0 = time.monotonic()
    assert gcs_main(["start", "--url", url, "--timeout", "5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"istallion gcs: --url {url}: ") and why in err[0]
    assert time.monotonic() - t0 < 2                # at once, not after the HEARTBEAT timeout


def test_gcs_fire_before_the_start_says_why(tmp_path, capsys):
    run = SimRun(tmp_path)                          # held: waiting for MISSION_START
    try:
        code = gcs_main(["fire", "--url", f"udpout:127.0.0.1:{run.port}", "--timeout", "10"])
    finally:
        run.runner.request_stop("test over")
        run.wait()
    assert code == 1
    err = [line for line in capsys.readouterr().err.splitlines() if line.startswith("istallion gcs:")]
    assert err == ["istallion gcs: fire refused: the mission has not started (MAV_RESULT_DENIED)"]


def test_a_bad_url_in_a_robot_config_says_where(tmp_path, capsys):
    robot = tmp_path / "robot.yaml"
    robot.write_text(f"robot: bad-url\ninclude: {SIM_LINK}\nmodules:\n  link:\n    use: mavlink\n"
                     f"    url: \"127.0.0.1:14550\"\n")
    assert istallion_main(["validate", str(robot)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"{robot}:6:10: link 'mavlink': 'url' '127.0.0.1:14550': no scheme: did you mean "
                   "udpout:127.0.0.1:14550 (or udpin:127.0.0.1:14550 to listen)?"]


@pytest.mark.parametrize("argv, words", [
    (["--timeout", "nan", "params"], "argument --timeout: seconds, a number above 0, got 'nan'"),  # waited forever
    (["--timeout", "-1", "params"], "argument --timeout: seconds, a number above 0, got '-1'"),
    (["params", "--timeout", "0"], "argument --timeout: seconds, a number above 0, got '0'"),
    (["--system", "300", "params"], "argument --system: a MAVLink system id, a whole number 1 to 255, got '300'"),
    (["fire", "-3"], "argument count: balls to fire, a whole number 1 to 255, got '-3'"),
])
def test_bad_numbers_are_usage_errors_before_anything_is_sent(capsys, argv, words):
    assert gcs_main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err, err


def test_gcs_get_and_set_of_a_name_the_robot_lacks_say_so(tmp_path, capsys):
    run = SimRun(tmp_path)                          # held: waiting for MISSION_START
    url = f"udpout:127.0.0.1:{run.port}"
    try:
        codes = [gcs_main(["set", "BALS", "1", "--url", url, "--timeout", "10"]),
                 gcs_main(["get", "balls", "--url", url, "--timeout", "10"])]
    finally:
        run.runner.request_stop("test over")
        run.wait()
    assert codes == [2, 0]
    captured = capsys.readouterr()
    err = [line for line in captured.err.splitlines() if line.startswith("istallion gcs:")]
    # it used to be "set: no answer from the vehicle in 3 s", exit 1
    assert err == ["istallion gcs: set: the robot has no parameter BALS (did you mean 'BALLS'?) "
                   "('istallion gcs params' lists them)"]
    assert captured.out.startswith("BALLS ")


def test_gcs_mission_of_a_robot_without_items_says_so(tmp_path, capsys):
    run = SimRun(tmp_path)                          # held, no mission uploaded
    try:
        code = gcs_main(["mission", "--url", f"udpout:127.0.0.1:{run.port}", "--timeout", "10"])
    finally:
        run.runner.request_stop("test over")
        run.wait()
    assert code == 0 and capsys.readouterr().out == "no mission items\n"   # it printed nothing

"""The command line: instructions through the link in-process (`istallion sim ... --instructions`
with a link in the robot config), and `istallion gcs` against `istallion sim --link`."""
import io
import json

import pytest

from executive.cli import main as istallion_main
from plugins.mavlink.gcs_cli import main as gcs_main, read_instructions

from .helpers import free_port
from .runrig import MISSIONS, SIM_LINK, istallion, summary


def sim(tmp_path, *args):
    out = tmp_path / "out"
    code = istallion_main(["sim", *map(str, args), "--out", str(out), "--set", "link.url=udpin:127.0.0.1:0"])
    return code, out


def trace_events(out, kind):
    with open(out / "trace.jsonl", encoding="utf-8") as fh:
        return [e for e in map(json.loads, fh) if e.get("type") == "event" and e["kind"] == kind]


def test_waypoints_through_the_in_process_ground_station(tmp_path):
    code, out = sim(tmp_path, MISSIONS / "waypoints.yaml", "--robot", SIM_LINK,
                    "--instructions", MISSIONS / "instructions" / "waypoints.yaml")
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
    ins.write_text("parameters:\n  start_corner: 7\n")
    code, out = sim(tmp_path, MISSIONS / "competition.yaml", "--robot", SIM_LINK, "--instructions", ins)
    s = summary(out)
    assert code == 1 and not s["success"]
    assert "vehicle kept START_CORNER = 0 (asked for 7)" in s["reason"]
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

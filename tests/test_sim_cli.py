"""`istallion sim` end to end: the three outputs, determinism, pacing, exit codes."""
import json
import os
import time

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
ROBOT = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")


def sim(out, *extra):
    return main(["sim", SQUARE, "--robot", ROBOT, "--out", str(out), *extra])


def strip_wall(path):
    s = json.loads(path.read_text())
    s.pop("wall_time_s")
    return s


def test_outputs_and_determinism(tmp_path):
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    assert sim(a, "--seed", "1") == 0 and sim(b, "--seed", "1") == 0 and sim(c, "--seed", "2") == 0
    for d in (a, b):
        assert {p.name for p in d.iterdir()} == {"summary.json", "trace.jsonl", "trajectory.png"}
    assert strip_wall(a / "summary.json") == strip_wall(b / "summary.json")
    assert (a / "trace.jsonl").read_bytes() == (b / "trace.jsonl").read_bytes()
    assert (a / "trace.jsonl").read_bytes() != (c / "trace.jsonl").read_bytes()
    s = strip_wall(a / "summary.json")
    for key in ("mission", "seed", "status", "success", "sim_time_s", "pose_true", "pose_est", "shots",
                "hits", "collisions"):
        assert key in s
    assert s["status"] == "SUCCESS" and s["success"] is True and s["seed"] == 1


def test_realtime_paces_the_clock(tmp_path):
    m = tmp_path / "wait.yaml"
    m.write_text("root:\n  wait: {seconds: 1.0}\n")
    t0 = time.perf_counter()
    assert main(["sim", str(m), "--robot", ROBOT, "--out", str(tmp_path / "o"), "--realtime"]) == 0
    assert time.perf_counter() - t0 >= 1.0
    # unpaced, 30 simulated seconds take a fraction of that (a loaded machine included)
    m.write_text("root:\n  wait: {seconds: 30.0}\n")
    t0 = time.perf_counter()
    assert main(["sim", str(m), "--robot", ROBOT, "--out", str(tmp_path / "p")]) == 0
    assert time.perf_counter() - t0 < 10.0


def test_failed_mission_exits_1_and_keeps_outputs(tmp_path, capsys):
    m = tmp_path / "fail.yaml"
    m.write_text("root:\n  sequence: {children: [{wait: {seconds: 0.5}}, {failure: {name: nope}}]}\n")
    assert main(["sim", str(m), "--robot", ROBOT, "--out", str(tmp_path / "o")]) == 1
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["status"] == "FAILURE" and s["reason"] == "'nope' failed"
    assert (tmp_path / "o" / "trace.jsonl").read_text().rstrip().endswith("}")


def test_bad_field_is_bad_input(tmp_path, capsys):
    f = tmp_path / "field.yaml"
    f.write_text("field:\n  size_tiles: [12, 0]\n")
    assert sim(tmp_path / "o", "--field", str(f)) == 2
    err = capsys.readouterr().err
    assert "field.yaml:2:" in err and "Traceback" not in err


def test_negative_seed_is_bad_input_and_keeps_an_earlier_trace(tmp_path, capsys):
    out = tmp_path / "o"
    assert sim(out, "--seed", "1") == 0
    before = (out / "trace.jsonl").read_bytes()
    capsys.readouterr()
    for extra in (["--seed", "-1"], ["--set", "driver.seed=-1"]):
        assert sim(out, *extra) == 2
        err = capsys.readouterr().err
        assert "'seed' must be ≥ 0, got -1" in err and "ValueError" not in err
        assert (out / "trace.jsonl").read_bytes() == before


def test_max_time_must_be_a_positive_number_of_seconds(tmp_path, capsys):
    for bad in ("nan", "inf", "-1", "0"):
        assert sim(tmp_path / "o", "--max-time", bad) == 2, bad
        err = capsys.readouterr().err
        assert err.strip() == f"istallion: --max-time {bad}: give the hard stop in seconds, more than 0", err
    assert not (tmp_path / "o" / "trace.jsonl").exists()
    assert sim(tmp_path / "o", "--max-time", "1") == 1
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["reason"] == "time limit of 1 s reached"


def test_a_stopped_runs_final_poses_are_in_its_trace(tmp_path):
    # --max-time stops the run a cycle or two after its last tick line: the summary's poses were in no line
    out = tmp_path / "o"
    assert sim(out, "--max-time", "5.01") == 1
    summary = json.loads((out / "summary.json").read_text())
    end = json.loads((out / "trace.jsonl").read_text().splitlines()[-1])
    assert end["type"] == "end"
    assert end["pose_est"] == summary["pose_est"] and end["pose_true"] == summary["pose_true"]
    last_tick = next(json.loads(line) for line in reversed((out / "trace.jsonl").read_text().splitlines())
                     if '"type":"tick"' in line.replace(" ", ""))
    assert end["t"] > last_tick["t"]

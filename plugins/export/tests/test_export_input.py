"""`istallion export` on real traces, and on bad input: one clear line that says where, exit 2,
no traceback, and no output file left behind."""
import json
import os
import pathlib
import stat
import subprocess
import sys

import pytest

from executive.cli import main as istallion_main

from .helpers import FIELD_RUN, Recording, export, ns, records, same_angle, trace_changes, yaw_deg

ROOT = pathlib.Path(__file__).resolve().parents[3]
ISTALLION = pathlib.Path(sys.executable).with_name("istallion")


@pytest.fixture(scope="module")
def square(tmp_path_factory):
    """A real trace: the square mission in the simulator (a few seconds)."""
    out = tmp_path_factory.mktemp("square")
    assert istallion_main(["sim", str(ROOT / "missions" / "square.yaml"), "--seed", "1", "--out", str(out)]) == 0
    mcap = out / "square.mcap"
    assert istallion_main(["export", str(out / "trace.jsonl"), "--mcap", str(mcap)]) == 0
    return out / "trace.jsonl", Recording(mcap)


def test_a_real_trace_exports_every_tick_and_every_status_change(square):
    trace, rec = square
    ticks = [r for r in records(trace) if r["type"] == "tick"]
    end = records(trace)[-1]
    assert len(ticks) == end["ticks"] > 100
    for topic in ("/robot", "/pose/true", "/pose/est"):
        assert len(rec.messages[topic]) == len(ticks)
    got = [(t, c["node_name"], c["previous_status"], c["current_status"])
           for t, m in rec.messages["/behavior_tree/log"] for c in m["event_log"]]
    assert got == [(ns(t), n, a, b) for t, n, a, b in trace_changes(trace)]
    assert len(got) > 20
    tick = ticks[len(ticks) // 2]
    for key, topic in (("true", "/pose/true"), ("est", "/pose/est")):
        pose = rec.at(topic, ns(tick["t"]))["pose"]
        x, y, theta = tick[key]
        assert (pose["position"]["x"], pose["position"]["y"]) == pytest.approx((x / 100, y / 100), abs=1e-9)
        assert same_angle(yaw_deg(pose["orientation"]), 90.0 - theta)


def test_the_installed_command_writes_the_file(tmp_path):
    out = tmp_path / "run.mcap"
    done = subprocess.run([str(ISTALLION), "export", str(FIELD_RUN), "--mcap", str(out)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert out.stat().st_size > 0 and str(out) in done.stdout


def _bad(capsys, tmp_path, trace, out=None):
    out = out or tmp_path / "out.mcap"
    code = export(trace, out)
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    out = pathlib.Path(out)
    if not out.is_dir():
        assert not out.exists(), "no output file after an error"
        if out.parent.is_dir():
            assert not [p for p in out.parent.iterdir() if p.name.startswith(out.name)], "no part file either"
    return err.strip()


def test_a_missing_trace(capsys, tmp_path):
    err = _bad(capsys, tmp_path, tmp_path / "nope.jsonl")
    assert "nope.jsonl" in err and "no such file" in err


def test_a_directory_as_the_trace(capsys, tmp_path):
    assert "is a directory" in _bad(capsys, tmp_path, tmp_path)


def test_a_file_that_is_not_a_trace(capsys, tmp_path):
    err = _bad(capsys, tmp_path, ROOT / "missions" / "square.yaml")
    assert "square.yaml:1:1" in err and "not an iStallion trace" in err


def test_json_that_is_not_a_trace(capsys, tmp_path):
    trace = tmp_path / "other.jsonl"
    trace.write_text('{"hello": "world"}\n', encoding="utf-8")
    assert "other.jsonl:1:1" in _bad(capsys, tmp_path, trace)


def test_an_empty_file(capsys, tmp_path):
    trace = tmp_path / "empty.jsonl"
    trace.write_text("", encoding="utf-8")
    err = _bad(capsys, tmp_path, trace)
    assert "empty.jsonl" in err and "empty" in err.replace("empty.jsonl", "")


def test_blank_lines_only_or_before_the_start(capsys, tmp_path):
    trace = tmp_path / "blank.jsonl"
    trace.write_text("\n  \n", encoding="utf-8")
    assert "empty" in _bad(capsys, tmp_path, trace)
    trace.write_text('\n{"type": "tick", "tick": 1, "t": 0.0}\n', encoding="utf-8")
    assert "blank.jsonl:2:1: not an iStallion trace" in _bad(capsys, tmp_path, trace)


def test_a_binary_file(capsys, tmp_path):
    trace = tmp_path / "blob.jsonl"
    start = FIELD_RUN.read_bytes().splitlines()[0]
    trace.write_bytes(start + b"\n\xff\xfe\x00garbage\n")
    assert "blob.jsonl:2" in _bad(capsys, tmp_path, trace)


def test_a_truncated_last_line(capsys, tmp_path):
    text = FIELD_RUN.read_text(encoding="utf-8")
    trace = tmp_path / "cut.jsonl"
    trace.write_text(text[: len(text) - 40], encoding="utf-8")   # the end line, cut in the middle
    n = len(text.splitlines())
    err = _bad(capsys, tmp_path, trace)
    assert f"cut.jsonl:{n}:" in err and "cut short" in err and "head -n -1" in err


def test_a_broken_line_in_the_middle(capsys, tmp_path):
    lines = FIELD_RUN.read_text(encoding="utf-8").splitlines()
    lines[4] = lines[4][:30] + "}"
    trace = tmp_path / "broken.jsonl"
    trace.write_text("\n".join(lines) + "\n", encoding="utf-8")
    assert "broken.jsonl:5:" in _bad(capsys, tmp_path, trace)


@pytest.mark.parametrize("field, value, says", [
    ("t", "soon", "'t'"), ("est", [1, 2], "'est'"), ("tick", None, "'tick'"), ("nodes", [1], "'nodes'"),
    ("t", -1.0, "'t'"), ("nodes", {"go": "DONE"}, "'go'"), ("feedback", "hi", "'feedback'"),
])
def test_a_tick_line_with_a_bad_field(capsys, tmp_path, field, value, says):
    recs = records(FIELD_RUN)
    recs[4][field] = value
    trace = tmp_path / "bad.jsonl"
    trace.write_text("".join(json.dumps(r) + "\n" for r in recs), encoding="utf-8")
    err = _bad(capsys, tmp_path, trace)
    assert "bad.jsonl:5:1" in err and says in err


def test_a_bad_field_event(capsys, tmp_path):
    recs = records(FIELD_RUN)
    recs[1]["obstacles"][0]["center"] = "middle"
    trace = tmp_path / "field.jsonl"
    trace.write_text("".join(json.dumps(r) + "\n" for r in recs), encoding="utf-8")
    err = _bad(capsys, tmp_path, trace)
    assert "field.jsonl:2:1" in err and "center" in err


def test_an_output_in_a_missing_folder(capsys, tmp_path):
    err = _bad(capsys, tmp_path, FIELD_RUN, tmp_path / "no" / "such" / "run.mcap")
    assert "run.mcap" in err and "cannot write" in err


def test_an_output_that_is_a_directory(capsys, tmp_path):
    err = _bad(capsys, tmp_path, FIELD_RUN, tmp_path)
    assert "cannot write" in err


def test_the_trace_itself_as_the_output(capsys, tmp_path):
    trace = tmp_path / "trace.jsonl"
    trace.write_bytes(FIELD_RUN.read_bytes())
    assert export(trace, trace) == 2
    assert "is the trace itself" in capsys.readouterr().err
    assert trace.read_bytes() == FIELD_RUN.read_bytes()


def test_an_output_that_is_not_a_regular_file_is_left_alone(capsys, tmp_path):
    """A FIFO (as a device such as /dev/full or /dev/null) must not be replaced by the file."""
    fifo = tmp_path / "pipe.mcap"
    os.mkfifo(fifo)
    assert export(FIELD_RUN, fifo) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "not a regular file" in err, err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert not (tmp_path / "pipe.mcap.part").exists()


def test_usage_errors_exit_2_and_help_exits_0(capsys):
    assert istallion_main(["export"]) == 2
    assert istallion_main(["export", str(FIELD_RUN)]) == 2          # --mcap is required
    assert "usage: istallion export" in capsys.readouterr().err
    assert istallion_main(["export", "--help"]) == 0
    assert "--mcap" in capsys.readouterr().out

"""`istallion show MISSION --trace TRACE --tick N`: the tree in the terminal with the statuses at tick N."""
import json
import os

import pytest

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
# post-order in the trace (fail, wait, selector, wait #2, seq), pre-order on screen: a naive index map shows
# the root's status on the first line's node
NESTED = ("mission: nested\nroot:\n  sequence:\n    name: seq\n    children:\n"
          "      - selector: {children: [failure, {wait: {seconds: 0.1}}]}\n"
          "      - wait: {seconds: 0.3}\n")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("show_trace")
    nested = d / "nested.yaml"
    nested.write_text(NESTED)
    assert main(["sim", SQUARE, "--out", str(d / "square")]) == 0
    assert main(["sim", str(nested), "--out", str(d / "nested")]) == 0
    return {"square": str(d / "square" / "trace.jsonl"), "nested": str(d / "nested" / "trace.jsonl"),
            "nested_yaml": str(nested)}


def ticks_at(trace, t_max):
    with open(trace) as fh:
        return max(r["tick"] for r in map(json.loads, fh) if r["type"] == "tick" and r["t"] <= t_max)


def test_statuses_at_a_tick_are_mapped_to_the_right_nodes(runs, capsys):
    tick = ticks_at(runs["nested"], 0.2)  # the selector's wait done, the second wait running
    assert main(["show", runs["nested_yaml"], "--trace", runs["nested"], "--tick", str(tick)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(f"nested: tick {tick} of ")
    assert out[1:] == [
        "{-} seq [sequence]  [RUNNING]",
        "    [o] selector  [SUCCESS]",
        "        --> failure  [INVALID]",  # the selector reset it when it ran the wait again
        "        --> wait {seconds: 0.1}  [SUCCESS] — 0.02 s left",  # its last message, kept
        f"    --> wait #2 [wait] {{seconds: 0.3}}  [RUNNING] — {out[-1].split('— ')[1]}",
    ]
    assert out[-1].endswith(" s left") and out[-1].split("— ")[1] != "0.02 s left"
    assert main(["show", runs["nested_yaml"], "--trace", runs["nested"], "--tick", "1"]) == 0
    assert capsys.readouterr().out.splitlines()[1:] == [
        "{-} seq [sequence]  [RUNNING]",
        "    [o] selector  [RUNNING]",
        "        --> failure  [FAILURE]",
        "        --> wait {seconds: 0.1}  [RUNNING] — 0.10 s left",
        "    --> wait #2 [wait] {seconds: 0.3}  [INVALID]",
    ]


def test_the_default_tick_is_the_last_and_feedback_is_the_latest(runs, capsys):
    assert main(["show", SQUARE, "--trace", runs["square"]]) == 0
    out = capsys.readouterr().out.splitlines()
    with open(runs["square"]) as fh:
        last = json.loads(fh.readlines()[-1])["ticks"]
    assert out[0].startswith(f"square: tick {last} of {last}")
    assert out[1] == "{-} Square [sequence]  [SUCCESS]"
    assert "    -^- Four sides [repeat] {count: 4}  [SUCCESS] — success [status: 4 success from 4]" in out
    assert len(out) == 1 + 7


def test_tick_one_shows_never_ticked_nodes_as_invalid(runs, capsys):
    assert main(["show", SQUARE, "--trace", runs["square"], "--tick", "1"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert "                --> drive {distance_cm: ${side_cm}}  [RUNNING] — 1842° of wheel left" in out
    assert "    --> stop  [INVALID]" in out


def test_colour_on_a_terminal_only(runs, capsys, monkeypatch):
    from executive.treeview import status_mark
    assert status_mark("FAILURE", colour=False) == "[FAILURE]"
    coloured = status_mark("FAILURE", colour=True)
    assert coloured.startswith("\033[") and "FAILURE" in coloured and coloured.endswith("\033[0m")
    main(["show", SQUARE, "--trace", runs["square"]])
    assert "\033[" not in capsys.readouterr().out  # captured: not a terminal


@pytest.mark.parametrize("extra, words", [
    (["--tick", "100000"], "tick 100000 is out of range: the trace has ticks 0 to "),
    (["--tick", "-1"], "tick -1 is out of range: the trace has ticks 0 to "),
])
def test_a_tick_out_of_range_is_one_line(runs, capsys, extra, words):
    assert main(["show", SQUARE, "--trace", runs["square"], *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and err[0].startswith(f"istallion: {runs['square']}: ")


def test_a_trace_of_another_mission_is_one_line(runs, capsys):
    assert main(["show", SQUARE, "--trace", runs["nested"]]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0] == (f"istallion: {runs['nested']}: a trace of mission 'nested' (5 nodes), not of "
                      f"{SQUARE} (7 nodes): node 0 is 'failure' in the trace, 'drive' in the mission")


def test_bad_trace_files_are_one_line(tmp_path, capsys):
    missing = str(tmp_path / "none.jsonl")
    assert main(["show", SQUARE, "--trace", missing]) == 2
    assert capsys.readouterr().err.strip() == f"istallion: {missing}: no such file"
    junk = tmp_path / "junk.jsonl"
    junk.write_text('{"type": "tick"}\n')
    assert main(["show", SQUARE, "--trace", str(junk)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"istallion: {junk}:1: not an iStallion trace: the first line is not a start line")
    yaml_file = tmp_path / "m.yaml"
    yaml_file.write_text("root: success\n")
    assert main(["show", SQUARE, "--trace", str(yaml_file)]) == 2
    assert capsys.readouterr().err.strip().startswith(f"istallion: {yaml_file}:1: not an iStallion trace: not JSON (")
    assert main(["show", SQUARE, "--trace", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"istallion: {tmp_path}: a folder; give its trace, e.g. {tmp_path / 'trace.jsonl'}")
    newer = tmp_path / "newer.jsonl"
    newer.write_text('{"type": "start", "version": 99, "nodes": []}\n')
    assert main(["show", SQUARE, "--trace", str(newer)]) == 2
    assert "trace format version 99 is newer than this istallion reads (5)" in capsys.readouterr().err


def test_tick_without_trace_and_trace_with_another_format_are_refused(runs, capsys):
    assert main(["show", SQUARE, "--tick", "3"]) == 2
    assert capsys.readouterr().err.strip() == "istallion: --tick needs --trace TRACE"
    assert main(["show", SQUARE, "--trace", runs["square"], "--format", "dot"]) == 2
    assert capsys.readouterr().err.strip() == "istallion: --trace draws the tree as text: drop --format dot"


def test_a_damaged_trace_is_warned_about_line_by_line_never_an_internal_error(runs, capsys, tmp_path):
    lines = open(runs["square"], "rb").read().splitlines(keepends=True)
    cases = {"byte": b"\xff\xfe not utf-8\n",
             "nodes": b'{"type": "tick", "tick": 3, "t": 0.1, "nodes": [1]}\n',
             "time": b'{"type": "tick", "tick": 3, "t": "x"}\n'}
    for name, bad in cases.items():
        damaged = tmp_path / f"{name}.jsonl"
        damaged.write_bytes(b"".join(lines[:3]) + bad + b"".join(lines[3:6]))
        assert main(["show", SQUARE, "--trace", str(damaged)]) == 0, name
        err = capsys.readouterr().err
        assert f"{damaged}:4: " in err and "line skipped" in err and "internal error" not in err, err
    first = tmp_path / "first.jsonl"
    first.write_bytes(b"\xff\n" + b"".join(lines[1:]))
    assert main(["show", SQUARE, "--trace", str(first)]) == 2
    assert capsys.readouterr().err.startswith(f"istallion: {first}:1: not an iStallion trace: not JSON (")
    listed = tmp_path / "list.jsonl"
    listed.write_text("[1, 2]\n")
    assert main(["show", SQUARE, "--trace", str(listed)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"istallion: {listed}:1: not an iStallion trace: the first line is not a start line")


def test_a_run_with_substitutions_is_shown_with_the_same_rules(tmp_path, capsys):
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nsubtrees:\n  pause: {sequence: {children: [{wait: {seconds: 0.1}}, "
                       "{wait: {seconds: 0.1}}]}}\nroot:\n  sequence:\n    children:\n      - subtree: pause\n"
                       "      - wait: {name: last, seconds: 0.1}\n")
    rules = tmp_path / "rules.yaml"
    rules.write_text("substitutions:\n  - name: pause\n    with: {test: {result: SUCCESS, after_s: 0.1}}\n")
    out = tmp_path / "o"
    assert main(["sim", str(mission), "--substitute", str(rules), "--out", str(out)]) == 0
    trace = str(out / "trace.jsonl")
    capsys.readouterr()
    assert main(["show", str(mission), "--trace", trace]) == 2
    assert capsys.readouterr().err.rstrip().endswith(
        f"(the run replaced nodes with --substitute {rules}: give it to show too)")
    assert main(["show", str(mission), "--trace", trace, "--substitute", str(rules)]) == 0
    shown = capsys.readouterr().out.splitlines()
    assert shown[1:] == ["{-} sequence  [SUCCESS]",
                         "    --> pause [test] {after_s: 0.1}  [SUCCESS] — test node: SUCCESS",
                         f"    --> last [wait] {{seconds: 0.1}}  [SUCCESS] — {shown[-1].split('— ')[1]}"]

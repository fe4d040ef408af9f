"""Node coverage: the counts a run keeps per node (ticks, results, first/last time), in
summary.json, the trace's end line and sweep.json; `istallion coverage`; the test kit's
assertions and `--istallion-coverage`."""
import json
import os

import py_trees
import pytest

from executive.cli import main
from executive.coverage import CoverageReport, CoverageVisitor, merge, summarize

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
MINIMAL = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")

pytest_plugins = ["pytester"]


def _tree():
    fails = py_trees.behaviours.Failure(name="fails")
    succeeds = py_trees.behaviours.Success(name="succeeds")
    never = py_trees.behaviours.Running(name="never")
    return py_trees.composites.Selector("pick", memory=False, children=[fails, succeeds, never])


def test_the_visitor_counts_what_each_tick_reached():
    root = _tree()
    tree = py_trees.trees.BehaviourTree(root)
    clock = iter([0.5, 1.5, 2.5])  # read once a tick
    visitor = CoverageVisitor(root, lambda: next(clock))
    tree.visitors.append(visitor)
    for _ in range(3):
        tree.tick()
    rows = {n["name"]: n for n in visitor.report()}
    assert rows["fails"] == {"name": "fails", "ticks": 3, "success": 0, "failure": 3, "running": 0,
                             "first_t": 0.5, "last_t": 2.5}
    assert rows["succeeds"]["success"] == 3 and rows["pick"]["success"] == 3
    assert rows["never"]["ticks"] == 0 and rows["never"]["first_t"] is None
    cov = summarize(visitor.report())
    assert cov["never_ticked"] == ["never"] and cov["ticked"] == 3 and cov["fraction"] == 0.75


def test_runs_add_up_and_other_trees_do_not_merge():
    a = [{"name": "x", "ticks": 2, "success": 1, "failure": 1, "running": 0, "first_t": 1.0, "last_t": 2.0}]
    b = [{"name": "x", "ticks": 3, "success": 0, "failure": 0, "running": 3, "first_t": 0.5, "last_t": 1.5}]
    assert merge([a, b]) == [{"name": "x", "ticks": 5, "success": 1, "failure": 1, "running": 3,
                              "first_t": 0.5, "last_t": 2.0}]
    with pytest.raises(Exception, match="another tree"):
        merge([a, [{**a[0], "name": "y"}]])


def test_a_run_writes_coverage_to_the_summary_and_the_trace(tmp_path, capsys):
    out = tmp_path / "sq"
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--out", str(out)]) in (0, 1)
    summary = json.loads((out / "summary.json").read_text())
    lines = (out / "trace.jsonl").read_text().splitlines()
    start, end = json.loads(lines[0]), json.loads(lines[-1])
    assert [n["name"] for n in end["coverage"]] == [n[0] for n in start["nodes"]]
    assert summary["coverage"]["nodes"] == end["coverage"]
    root = end["coverage"][-1]
    assert root["ticks"] == end["ticks"] and root["success"] == 1 and root["running"] == end["ticks"] - 1
    assert summary["coverage"]["never_ticked"] == [] and summary["coverage"]["fraction"] == 1.0
    capsys.readouterr()
    assert main(["coverage", str(out / "trace.jsonl"), str(out / "trace.jsonl")]) == 0
    printed = capsys.readouterr().out
    assert "7 of 7 nodes ticked (100 %) over 2 run(s)" in printed
    assert main(["coverage", str(out / "trace.jsonl"), "--min", "1"]) == 0


def test_nodes_never_ticked_fail_min(tmp_path, capsys):
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nroot:\n  selector:\n    children:\n      - success: {name: first}\n"
                       "      - wait: {name: fallback, seconds: 1}\n")
    out = tmp_path / "m"
    assert main(["sim", str(mission), "--robot", MINIMAL, "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["coverage", str(out / "trace.jsonl"), "--min", "0.9"]) == 1
    captured = capsys.readouterr()
    assert "never ticked: fallback" in captured.out
    assert "coverage 0.6667 (2 of 3 nodes) is below --min 0.9" in captured.err
    # a --min just above the fraction is not shown as the fraction itself
    assert main(["coverage", str(out / "trace.jsonl"), "--min", "0.67"]) == 1
    assert "coverage 0.6667 (2 of 3 nodes) is below --min 0.67" in capsys.readouterr().err


@pytest.mark.parametrize("what, message", [
    ("missing", "cannot read: No such file or directory"),
    ("not_a_trace", "no end line (the run did not finish, or this is not a trace)"),
    ("old_trace", "its end line has no coverage (a trace of format version < 3)"),
    ("folder", "not a sweep's folder (no sweep.json)"),
])
def test_bad_inputs_are_one_line(tmp_path, capsys, what, message):
    path = tmp_path / what
    if what == "not_a_trace":
        path.write_text("hello\n")
    elif what == "old_trace":
        path.write_text('{"type": "start", "version": 2}\n{"type": "end", "status": "SUCCESS"}\n')
    elif what == "folder":
        path.mkdir()
    assert main(["coverage", str(path)]) == 2
    err = capsys.readouterr().err
    assert err == f"istallion: {path}: {message}\n"


def test_min_is_a_fraction(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["coverage", "x", "--min", "5"])
    assert stop.value.code == 2
    assert "argument --min: must be a number from 0 to 1, got '5'" in capsys.readouterr().err


def test_a_sweep_sums_its_trials(tmp_path, capsys):
    out = tmp_path / "sw"
    assert main(["sweep", SQUARE, "-n", "3", "--jobs", "1", "--robot", MINIMAL, "--out", str(out), "-q",
                 "--min-success", "0"]) == 0
    s = json.loads((out / "sweep.json").read_text())
    assert s["coverage"]["runs"] == 3 and all("coverage" not in r for r in s["records"])
    root = s["coverage"]["nodes"][-1]
    assert root["success"] == 3  # each trial's root succeeded once
    assert "nodes ticked: 7 of 7" in capsys.readouterr().out
    assert main(["coverage", str(out)]) == 0
    assert "over 3 run(s)" in capsys.readouterr().out


def test_the_report_asserts_for_tests():
    report = CoverageReport([
        {"name": "a", "ticks": 4, "success": 1, "failure": 0, "running": 3, "first_t": 0.0, "last_t": 1.0},
        {"name": "b", "ticks": 0, "success": 0, "failure": 0, "running": 0, "first_t": None, "last_t": None}])
    report.assert_succeeded("a")
    report.assert_ticked("a", at_least=4)
    report.assert_never_ticked("b")
    with pytest.raises(AssertionError, match=r"node 'a' failed 0 time\(s\) over 1 run\(s\), expected at least 1"):
        report.assert_failed("a")
    with pytest.raises(AssertionError, match="node 'a' was ticked 4 time"):
        report.assert_never_ticked("a")
    with pytest.raises(AssertionError, match="no node 'c' in the tree"):
        report.of("c")
    assert report.never_ticked == ["b"]


def test_the_kit_gives_coverage_and_prints_it_over_a_session(pytester):
    pytester.makepyfile(f"""
        def test_one(run_behaviour):
            result = run_behaviour("selector: {{children: [{{failure: {{name: no}}}}, {{success: {{name: yes}}}}]}}")
            result.coverage.assert_failed("no")
            result.coverage.assert_succeeded("yes")

        def test_mission(run_mission):
            result = run_mission({SQUARE!r}, robot={MINIMAL!r})
            result.coverage.assert_succeeded("stop")
    """)
    got = pytester.runpytest("--istallion-coverage", "-p", "no:randomly")
    got.assert_outcomes(passed=2)
    text = got.stdout.str()
    assert "istallion node coverage" in text and "mission square:" in text
    assert "7 of 7 nodes ticked (100 %) over 1 run(s)" in text


@pytest.mark.parametrize("entry", ['1', '{"name": "x"}', '{"name": ["x"], "ticks": 1, "success": 0, "failure": 0, '
                                   '"running": 1, "first_t": 0, "last_t": 0}',
                                   '{"name": "x", "ticks": "a", "success": 0, "failure": 0, "running": 0, '
                                   '"first_t": null, "last_t": null}'])
def test_a_damaged_coverage_record_is_one_line_not_an_internal_error(tmp_path, capsys, entry):
    trace = tmp_path / "trace.jsonl"
    trace.write_text('{"type": "start", "version": 4}\n{"type": "end", "coverage": [%s]}\n' % entry)
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    (sweep / "sweep.json").write_text('{"coverage": {"runs": 1, "nodes": [%s]}}' % entry)
    for path, shown in ((trace, trace), (sweep, sweep / "sweep.json")):
        assert main(["coverage", str(path)]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"istallion: {shown}: coverage entry 0 is not a node's counts") and err.count("\n") == 1
    (sweep / "sweep.json").write_text('{"coverage": {"runs": "a", "nodes": []}}')
    assert main(["coverage", str(sweep)]) == 2
    assert "its coverage's 'runs' is not a count of runs: 'a'" in capsys.readouterr().err

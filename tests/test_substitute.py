"""Substitution rules (test doubles): a rules file replaces nodes of a mission at load time,
by name, glob or type, with a test node or another node; `sim`, `run`, `sweep`, `validate`
and the test kit take it; the trace's start line records every replacement."""
import glob
import json
import os
import re
import shlex

import pytest

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMPETITION = os.path.join(ROOT, "missions", "competition.yaml")
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
MINIMAL = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
STUB = os.path.join(ROOT, "missions", "substitutions", "localize_stub.yaml")
BAD = sorted(glob.glob(os.path.join(ROOT, "tests", "bad", "substitutions", "*.yaml")))

pytest_plugins = ["pytester"]


def _golden(path):
    with open(path, encoding="utf-8") as fh:
        first, second = fh.readline(), fh.readline()
    line, col, text = re.match(r"# expect: (\d+):(\d+) (.*)", first).groups()
    return int(line), int(col), text.strip(), second.startswith("# mission:")


@pytest.mark.parametrize("path", BAD, ids=[os.path.basename(p) for p in BAD])
def test_bad_rules_report_place_and_reason(path, capsys):
    line, col, text, with_mission = _golden(path)
    args = ["validate", "-q", COMPETITION, "--substitute", path] if with_mission else ["validate", "-q", path]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert f"{os.path.basename(path)}:{line}:{col}: {text}" in err, err


def test_the_shipped_stub_tests_navigation_alone(tmp_path, capsys):
    # localize replaced: the robot starts navigating 2 s in, from the true pose, and the
    # competition still succeeds; the trace says what was replaced and by what
    out = tmp_path / "c"
    assert main(["sim", COMPETITION, "--substitute", STUB, "--out", str(out)]) == 0
    lines = [json.loads(line) for line in (out / "trace.jsonl").read_text().splitlines()]
    start = lines[0]
    assert start["substitutions"] == [{"rule": 1, "match": "name: localize", "node": "localize",
                                       "with": "test", "file": STUB}]
    entry = next(n for n in start["nodes"] if n[0] == "localize")
    assert entry[1] == "TestNode" and entry[3]["type"] == "test"
    localized = next(e for e in lines if e.get("kind") == "localized")
    assert abs(localized["t"] - 2.0) < 0.1  # after its 2 s, at the truth
    assert localized["pose_est"] == localized["pose_true"]
    assert not any(e.get("kind") == "localized" and e["t"] < 1.9 for e in lines)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["hits"] >= 1


def test_a_node_rule_and_a_glob(tmp_path, capsys):
    rules = tmp_path / "r.yaml"
    rules.write_text("substitutions:\n  - glob: 'si*'\n    with:\n      node: {log: {message: 'no side'}}\n"
                     "  - type: stop\n    with: {test: {result: FAILURE, after_s: 0.5, message: 'stop fails'}}\n")
    out = tmp_path / "sq"
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--substitute", str(rules), "--out", str(out)]) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["reason"] == "'stop' failed: stop fails" and 0.5 <= summary["sim_time_s"] < 0.7
    trace = (out / "trace.jsonl").read_text()
    assert trace.count('"kind":"log"') == 4  # the four sides' subtree is one log each
    start = json.loads(trace.splitlines()[0])
    assert [s["node"] for s in start["substitutions"]] == ["side", "stop"]


def test_a_sweep_takes_rules_and_reproduces_with_them(tmp_path):
    rules = tmp_path / "r.yaml"
    rules.write_text("substitutions:\n  - name: stop\n    with: {test: {result: FAILURE}}\n")
    out = tmp_path / "sw"
    assert main(["sweep", SQUARE, "-n", "2", "--jobs", "1", "--robot", MINIMAL, "--out", str(out), "-q",
                 "--substitute", str(rules), "--min-success", "0"]) == 0
    s = json.loads((out / "sweep.json").read_text())
    assert s["successes"] == 0 and all("'stop' failed" in r["reason"] for r in s["records"])
    assert f"--substitute {rules}" in s["failures"][0]["reproduce"]


def test_a_kept_trial_trace_is_what_its_reproduce_command_writes(tmp_path, monkeypatch):
    # run from the rules' folder with a relative path: the trace named the sweep's absolute path
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.yaml").write_text("substitutions:\n  - name: stop\n    with: {test: {result: FAILURE}}\n")
    assert main(["sweep", SQUARE, "-n", "1", "--jobs", "1", "--robot", MINIMAL, "--out", "sw", "-q",
                 "--substitute", "r.yaml", "--min-success", "0"]) == 0
    failure = json.loads((tmp_path / "sw" / "sweep.json").read_text())["failures"][0]
    main(shlex.split(failure["reproduce"])[1:] + ["--out", "one"])
    kept = (tmp_path / "sw" / "trials" / str(failure["seed"]) / "trace.jsonl").read_bytes()
    assert kept == (tmp_path / "one" / "trace.jsonl").read_bytes()



def test_the_kit_runs_a_mission_with_rules(pytester):
    pytester.makepyfile(f"""
        def test_stubbed(run_mission, tmp_path):
            rules = tmp_path / "r.yaml"
            rules.write_text("substitutions:\\n  - name: stop\\n    with: {{test: {{result: FAILURE}}}}\\n")
            result = run_mission({SQUARE!r}, robot={MINIMAL!r}, substitute=str(rules))
            assert result.status == "FAILURE"
            result.coverage.assert_failed("stop")
    """)
    pytester.runpytest("-p", "no:randomly").assert_outcomes(passed=1)


def test_the_readme_example_runs_as_written(pytester):
    # README "Testing a tree": the pytest example, paths made absolute (pytester runs elsewhere)
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as fh:
        readme = fh.read()
    section = readme.split("## Testing a tree", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    pytester.makepyfile(code.replace('"missions/', f'"{ROOT}/missions/'))
    pytester.runpytest("-p", "no:randomly").assert_outcomes(passed=1)


def test_a_rule_takes_one_of_two_same_named_nodes_by_its_trace_name(tmp_path):
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nroot:\n  sequence:\n    children:\n      - wait: {seconds: 0.1}\n"
                       "      - wait: {seconds: 0.2}\n")
    rules = tmp_path / "r.yaml"
    rules.write_text("substitutions:\n  - name: 'wait #2'\n    with: {test: {result: FAILURE}}\n")
    out = tmp_path / "o"
    # 'wait #2' used to be refused: "matches no node (did you mean 'wait'?)"
    assert main(["sim", str(mission), "--robot", MINIMAL, "--substitute", str(rules), "--out", str(out)]) == 1
    start = json.loads((out / "trace.jsonl").read_text().splitlines()[0])
    assert [(s["node"], s["with"]) for s in start["substitutions"]] == [("wait #2", "test")]
    kinds = {n[0]: n[1] for n in start["nodes"]}
    assert kinds["wait"] == "Wait" and kinds["wait #2"] == "TestNode", kinds
    rules.write_text("substitutions:\n  - name: 'wait #3'\n    with: {test: {result: FAILURE}}\n")
    assert main(["validate", str(mission), "--robot", MINIMAL, "--substitute", str(rules)]) == 2


def test_a_fault_starts_at_one_of_two_same_named_nodes(tmp_path, capsys):
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nroot:\n  sequence:\n    children:\n      - wait: {seconds: 0.1}\n"
                       "      - wait: {seconds: 0.2}\n")
    faults = tmp_path / "f.yaml"
    faults.write_text("faults:\n  - {kind: colour_miss, start: {node: 'wait #2'}, duration_s: 0.1}\n")
    assert main(["validate", str(mission), "--robot", MINIMAL, "--faults", str(faults)]) == 0, \
        capsys.readouterr().err

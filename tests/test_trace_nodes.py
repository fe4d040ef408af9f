"""The trace's start line carries each node's YAML type and given parameters; its end line the run's errors."""
from test_runtime import run

TEXT = ("blackboard: {side: 5.0}\nroot:\n  sequence:\n    name: Top\n    children:\n"
        "      - repeat:\n          count: 2\n          child: {drive: {distance_cm: '${side}'}}\n"
        "      - wait: {seconds: 0.04}\n      - wait: {seconds: 0.04}\n")


def test_start_nodes_carry_type_and_given_params(tmp_path):
    result, lines, _ = run(tmp_path, TEXT)
    assert result.status == "SUCCESS"
    nodes = lines[0]["nodes"]
    # root.iterate(): children first, the root last; names made unique as in the ticks
    assert [n[0] for n in nodes] == ["drive", "repeat", "wait", "wait #2", "Top"]
    info = {n[0]: n[3] for n in nodes}
    assert info["Top"] == {"type": "sequence", "params": {}}
    assert info["repeat"] == {"type": "repeat", "params": {"count": 2}}
    assert info["drive"] == {"type": "drive", "params": {"distance_cm": "${side}"}}
    assert info["wait #2"] == {"type": "wait", "params": {"seconds": 0.04}}
    assert [n[2] for n in nodes] == ["repeat", "Top", "Top", "Top", None]


def test_end_line_has_the_runs_errors(tmp_path):
    result, lines, _ = run(tmp_path, "root:\n  explode: {after: 2}\n")
    assert result.status == "FAILURE" and result.errors
    assert lines[-1]["type"] == "end" and lines[-1]["errors"] == result.errors
    assert "boom" in lines[-1]["errors"][0]


def test_end_line_errors_empty_for_a_clean_run(tmp_path):
    _, lines, _ = run(tmp_path, "root: success\n")
    assert lines[-1]["errors"] == []

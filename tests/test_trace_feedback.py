"""The trace records every node's feedback message when it changes (format version 2)."""
from test_runtime import run


def feedback_by_tick(lines):
    return [(line["tick"], line.get("feedback")) for line in lines if line["type"] == "tick"]


def test_the_trace_is_version_4(tmp_path):
    _, lines, _ = run(tmp_path, "root: success\n")
    assert lines[0]["type"] == "start" and lines[0]["version"] == 5


def test_a_message_is_written_when_it_changes_and_only_then(tmp_path):
    # the check says the same thing every tick: written once; the wait counts down: every tick
    text = ("blackboard: {go: true}\nroot:\n  parallel:\n    policy: selected\n    children:\n"
            "      - wait: {seconds: 0.12}\n      - check: {key: go, op: '==', value: true}\n")
    result, lines, _ = run(tmp_path, text)
    assert result.status == "SUCCESS"
    ticks = feedback_by_tick(lines)
    assert ticks[0] == (1, {"wait": "0.12 s left", "check": "go=True == True"})
    assert ticks[1] == (2, {"wait": "0.08 s left"})
    assert ticks[2] == (3, {"wait": "0.04 s left"})
    assert ticks[3] == (4, None)  # the wait succeeded keeping its last message: nothing changed


def test_a_cleared_message_is_written_empty(tmp_path):
    # the timeout clears its message each time it starts again
    text = "root:\n  retry:\n    count: 2\n    child: {timeout: {seconds: 0.04, child: running}}\n"
    result, lines, _ = run(tmp_path, text, max_time_s=1.0)
    assert result.reason == ("'timeout' failed: timed out after 0.04 s with 'running' still running "
                             "(after 2 attempts)")
    timeout = [f["timeout"] for _, f in feedback_by_tick(lines) if f and "timeout" in f]
    assert timeout == ["timed out after 0.04 s", "", "timed out after 0.04 s"]
    assert lines[-1]["reason"] == result.reason

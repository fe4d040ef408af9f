"""The run's reason names the node that really failed: the deepest node on the
failing branch that failed last, with its own feedback message."""
import json

import pytest
from py_trees.common import Status

from executive import Behaviour, Port
from executive.mission import load_mission
from executive.runtime import Runner
from fakes import fake_registry
from test_runtime import config

REG = fake_registry()


class FailAfter(Behaviour):
    """Runs for `ticks` ticks (saying which), then fails saying `message`."""

    TYPE = "fail_after"
    PORTS = (Port("ticks", "int", 0, description="ticks running before the failure"),
             Port("message", "str", "", description="the failure's feedback"))

    def initialise(self):
        self.n = 0

    def update(self):
        if self.n >= self.param("ticks"):
            self.feedback_message = self.param("message")
            return Status.FAILURE
        self.n += 1
        self.feedback_message = f"tick {self.n}"
        return Status.RUNNING


REG.add_behaviour(FailAfter)

MISSING = "check: {key: ready, op: '==', value: true, name: ready?}"
ACTION = "fail_after: {ticks: 2, message: motor stalled, name: action}"


def reason(tmp_path, root: str) -> tuple[str, list]:
    path = tmp_path / "m.yaml"
    path.write_text("blackboard: {ready: false}\nroot:\n" + "".join(f"  {line}\n" for line in root.splitlines()))
    trace = tmp_path / "trace.jsonl"
    result = Runner(load_mission(str(path), REG), config(), trace_path=str(trace), max_time_s=5.0).run()
    assert result.status == "FAILURE", result.reason
    return result.reason, [json.loads(line) for line in trace.read_text().splitlines()]


@pytest.mark.parametrize("root, expected", [
    # a sequence: the child that failed, not one that succeeded before it
    (f"sequence:\n  children:\n    - success\n    - {ACTION}", "'action' failed: motor stalled"),
    # the everyday fallback: the check failed, then the action did; the action is the reason
    (f"selector:\n  children:\n    - {MISSING}\n    - {ACTION}", "'action' failed: motor stalled"),
    # the same, reactive
    (f"selector:\n  memory: false\n  children:\n    - {MISSING}\n    - {ACTION}", "'action' failed: motor stalled"),
    # nested fallbacks: the deepest node of the branch tried last
    ("selector:\n  children:\n"
     f"    - selector: {{children: [{{check: {{key: ready, name: first check}}}}, failure]}}\n"
     f"    - selector: {{children: [{{{MISSING}}}, {{{ACTION}}}]}}", "'action' failed: motor stalled"),
    ("selector:\n  memory: false\n  children:\n"
     f"    - selector: {{memory: false, children: [{{check: {{key: ready, name: first check}}}}, failure]}}\n"
     f"    - selector: {{memory: false, children: [{{{MISSING}}}, {{{ACTION}}}]}}",
     "'action' failed: motor stalled"),
    # a check that failed inside a branch that then succeeded is not the reason
    ("sequence:\n  children:\n"
     f"    - selector: {{children: [{{{MISSING}}}, success]}}\n    - {ACTION}", "'action' failed: motor stalled"),
    # a parallel: the child that failed, not the one still running (stopped by the parallel)
    (f"parallel:\n  policy: all\n  children:\n    - running\n    - {ACTION}", "'action' failed: motor stalled"),
    (f"parallel:\n  policy: all\n  children:\n    - {ACTION}\n    - running", "'action' failed: motor stalled"),
    # a timeout that stopped its running child: the timeout's own message, naming the child
    ("selector:\n  children:\n"
     f"    - {MISSING}\n    - timeout: {{seconds: 0.5, child: {{running: {{name: approach}}}}}}",
     "'timeout' failed: timed out after 0.5 s with 'approach' still running"),
    # a timeout whose child failed in time: the child
    (f"timeout:\n  seconds: 3\n  child: {{{ACTION}}}", "'action' failed: motor stalled"),
    # a retry that ran out: the child's failure, and how many tries it had
    (f"retry:\n  count: 3\n  child: {{{ACTION}}}", "'action' failed: motor stalled (after 3 attempts)"),
    # a failure with no message
    ("sequence:\n  children:\n    - success\n    - failure: {name: nope}", "'nope' failed"),
])
def test_reason_names_the_node_that_really_failed(tmp_path, root, expected):
    assert reason(tmp_path, root)[0] == expected


def test_the_failing_nodes_message_is_in_the_trace_and_the_end_line(tmp_path):
    text, lines = reason(tmp_path, f"selector:\n  children:\n    - {MISSING}\n    - {ACTION}")
    last_tick = [line for line in lines if line["type"] == "tick"][-1]
    assert last_tick["feedback"]["action"] == "motor stalled"
    assert lines[-1]["type"] == "end" and lines[-1]["reason"] == text

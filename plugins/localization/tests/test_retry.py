"""The retry decision of the localization steps (retry.py) and the behaviours' retries against the simulator."""
import json
from types import SimpleNamespace

import pytest

from executive import LocalizationError

from ..retry import PermanentLocalizationError, final_reason, retry_note, should_retry
from .test_localize_sim import failure_event, still_after


@pytest.mark.parametrize("tries_done, retries, expected", [(1, 0, False), (1, 1, True), (2, 1, False),
                                                            (2, 2, True), (3, 2, False)])
def test_a_fixable_failure_is_tried_again_up_to_retries_times(tries_done, retries, expected):
    assert should_retry(LocalizationError("no wall edge"), tries_done, retries) is expected


def test_a_failure_no_retry_can_fix_fails_at_once():
    assert should_retry(PermanentLocalizationError("no ultrasonic sensor"), 1, 5) is False
    assert should_retry(ValueError("a bug"), 1, 5) is False


def test_the_final_reason_lists_every_try():
    assert final_reason("light fix", ["saw 3 lines"]) == "saw 3 lines"
    text = final_reason("light fix", ["saw 3 lines", "saw 2 lines"])
    assert text == "light fix failed in 2 tries: try 1: saw 3 lines; try 2: saw 2 lines"
    assert final_reason("light fix", ["a", "a", "b"]) == "light fix failed in 3 tries: tries 1-2: a; try 3: b"
    assert retry_note("light fix", 1, 2, "saw 3 lines") == "light fix: try 1 of 3 failed (saw 3 lines); trying again"


def _faults(tmp_path, at_s, duration_s, kind="ultrasonic_dropout"):
    path = tmp_path / "faults.yaml"
    path.write_text(f"faults:\n  - {{kind: {kind}, start: {{at_s: {at_s}}}, duration_s: {duration_s}}}\n")
    return str(path)


def _mission(tmp_path, retries):
    path = tmp_path / "loc.yaml"
    path.write_text("mission: loc\nblackboard:\n  start_corner: 0\n  field_size: [12, 12]\nroot:\n"
                    f"  selector:\n    children:\n      - localize: {{corner: 0, retries: {retries}}}\n"
                    "      - wait: {seconds: 1}\n")
    return str(path)


def _run(run_mission, tmp_path, retries, duration_s, at_s=0, kind="ultrasonic_dropout"):
    """The mission's RunResult as `run` and the trace's events as `events` (like run_behaviour's result)."""
    run = run_mission(_mission(tmp_path, retries), faults=_faults(tmp_path, at_s, duration_s, kind), seed=3)
    with open(tmp_path / "loc-3.trace.jsonl", encoding="utf-8") as fh:
        events = [e for e in map(json.loads, fh) if e.get("type") == "event"]
    return SimpleNamespace(run=run, events=events, robot=None)


def _retries(result):
    return [e for e in result.events if e.get("kind") == "localization_retry"]


def test_a_sweep_spoilt_by_a_dropout_is_tried_again_and_succeeds(run_mission, tmp_path):
    # no echo during the whole first sweep: no wall seen in a full turn; the second sweep sees both
    result = _run(run_mission, tmp_path, 2, 8.6)
    retries = _retries(result)
    assert len(retries) == 1, retries
    assert retries[0]["step"] == "ultrasonic heading" and retries[0]["attempt"] == 1
    assert "no wall nearer than" in retries[0]["reason"]
    assert not [e for e in result.events if e.get("kind") == "localization_failed"]
    est, true = result.run.pose_est, result.run.pose_true
    assert abs(est["x_cm"] - true["x_cm"]) < 1.0 and abs(est["y_cm"] - true["y_cm"]) < 1.0
    assert [e for e in result.events if e.get("kind") == "localize_light"]


def test_a_failed_light_fix_measures_again_from_the_walls_first(run_mission, tmp_path):
    # both colour sensors blind during most of the first measuring turn (18-26 s of a 17-30 s turn)
    result = _run(run_mission, tmp_path, 2, 8, at_s=18, kind="colour_miss")
    retries = _retries(result)
    assert [r["step"] for r in retries] == ["light fix"], retries
    after = [e.get("step") for e in result.events
             if e["t"] > retries[0]["t"] and e.get("kind") == "localize_ultrasonic"]
    assert after[-2:] == ["heading", "position"]
    est, true = result.run.pose_est, result.run.pose_true
    assert abs(est["x_cm"] - true["x_cm"]) < 1.0 and abs(est["y_cm"] - true["y_cm"]) < 1.0


def test_every_try_failing_fails_with_each_reason_and_stops(run_mission, tmp_path):
    result = _run(run_mission, tmp_path, 1, 1000)
    event = failure_event(result)
    assert event["reason"].startswith("ultrasonic heading failed in 2 tries: tries 1-2: no wall nearer than")
    assert len(_retries(result)) == 1
    assert event["t"] < 30.0
    assert still_after(result, event["t"] + 0.1)


class _Robot:
    def __init__(self):
        self.events, self.drives = [], []

    def event(self, kind, **fields):
        self.events.append(dict(kind=kind, **fields))

    def drive(self, left, right):
        self.drives.append((left, right))


def _attempt(failures, retries=2):
    """Run _RoutineBehaviour.attempt on a stand-in behaviour; failures: the exceptions of the first tries."""
    from ..behaviours import _RoutineBehaviour

    me = SimpleNamespace(name="loc", robot=_Robot(), feedback_message="", _failed_tries=[],
                         param=lambda key: {"retries": retries}[key])
    tries = list(failures)

    def make():
        yield
        if tries:
            raise tries.pop(0)
        return "fixed"

    gen = _RoutineBehaviour.attempt(me, "light fix", make)
    try:
        while True:
            next(gen)
    except StopIteration as done:
        return me, done.value


def test_attempt_tries_a_fixable_failure_again_with_an_event_and_stopped_wheels():
    me, value = _attempt([LocalizationError("saw 3 lines")])
    assert value == "fixed"
    assert me.robot.events == [dict(kind="localization_retry", node="loc", step="light fix", attempt=1, tries=3,
                                    reason="saw 3 lines")]
    assert me.robot.drives == [(0.0, 0.0)]
    assert me.feedback_message == "light fix: try 1 of 3 failed (saw 3 lines); trying again"


def test_attempt_fails_at_once_on_a_failure_no_retry_can_fix():
    with pytest.raises(LocalizationError, match=r"^the sensor is gone$"):
        _attempt([PermanentLocalizationError("the sensor is gone")])


def test_attempt_fails_after_the_last_try_with_every_reason():
    with pytest.raises(LocalizationError, match=r"^light fix failed in 2 tries: try 1: a; try 2: b$"):
        _attempt([LocalizationError("a"), LocalizationError("b")], retries=1)

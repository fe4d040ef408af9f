"""Fault injection: faults from a YAML file strike a run between the driver and the modules,
seeded, each strike a trace event; sweeps draw them per trial and break success down by fault."""
import glob
import json
import os
import re

import pytest

from executive.cli import main
from executive.faults import FaultPlan, FaultSpec, Range
from executive.frame import SensorFrame

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
LOCALIZE = os.path.join(ROOT, "missions", "localize.yaml")
COMPETITION = os.path.join(ROOT, "missions", "competition.yaml")
MINIMAL = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
BAD = sorted(glob.glob(os.path.join(ROOT, "tests", "bad", "faults", "*.yaml")))
SHIPPED = sorted(glob.glob(os.path.join(ROOT, "missions", "faults", "*.yaml")))

pytest_plugins = ["pytester"]


def spec(kind, at=1.0, duration=2.0, **settings):
    from executive.faults import KINDS

    full = {p.name: p.default for p in KINDS[kind][0]}
    full.update(settings)
    return FaultSpec(kind, kind, full, Range(duration, duration), 1.0, at=Range(at, at))


def frame(us=80.0, left=0, right=0, colour=15.0):
    return SensorFrame(t=0.0, tacho_deg={"left": left, "right": right}, ultrasonic_cm=us,
                       colour={"left": colour, "right": colour})


def test_a_fault_strikes_at_its_time_and_ends_after_its_duration():
    events = []
    plan = FaultPlan([spec("ultrasonic_dropout", at=1.0, duration=0.5)], seed=3,
                     emit=lambda kind, **d: events.append((kind, d)))
    seen = [plan.read(frame(), t / 10, 0.1).ultrasonic_cm for t in range(0, 20)]
    assert seen[:10] == [80.0] * 10 and seen[10:15] == [255.0] * 5 and seen[15:] == [80.0] * 5
    assert [k for k, _ in events] == ["fault", "fault_end"] and events[0][1]["until"] == 1.5
    assert plan.struck == [{"name": "ultrasonic_dropout", "kind": "ultrasonic_dropout", "t": 1.0, "duration_s": 0.5}]


@pytest.mark.parametrize("kind, settings, before, check", [
    ("ultrasonic_stuck", {}, frame(us=40.0), lambda f: f.ultrasonic_cm == 40.0),
    ("ultrasonic_spike", {"chance": 1.0, "min_cm": 3, "max_cm": 10}, frame(), lambda f: 3 <= f.ultrasonic_cm <= 10),
    ("colour_miss", {"sensor": "left", "floor": 50.0}, frame(), lambda f: f.colour == {"left": 50.0, "right": 15.0}),
])
def test_sensor_faults(kind, settings, before, check):
    plan = FaultPlan([spec(kind, at=0.0, **settings)], seed=1)
    plan.read(before, 0.0, 0.02)
    assert check(plan.read(frame(), 0.02, 0.02))


def test_a_slipping_wheel_counts_more_than_it_turns_for_good():
    plan = FaultPlan([spec("wheel_slip", at=0.1, duration=0.1, wheel="left", fraction=0.5)], seed=1)
    ticks = [plan.read(frame(left=100 * k, right=100 * k), k / 10, 0.1).tacho_deg for k in range(5)]
    # slipping from 0.1 s to 0.2 s: the left tachometer gains half of what it turned then, and keeps it
    assert [t["left"] for t in ticks] == [0, 100, 250, 350, 450]
    assert [t["right"] for t in ticks] == [0, 100, 200, 300, 400]


def test_motor_faults_change_what_the_driver_is_told():
    plan = FaultPlan([spec("motor_stall", at=0.0, motor="left"), spec("motor_weak", at=0.0, motor="right", factor=0.5),
                      spec("launcher_jam", at=0.0)], seed=1)
    wanted = {"left": 300.0, "right": 300.0, "m1": 200.0, "m2": -100.0}
    assert plan.commands(wanted) == wanted  # nothing struck yet
    plan.read(frame(), 0.0, 0.02)
    assert plan.commands(wanted) == {"left": 0.0, "right": 150.0, "m1": 0.0, "m2": 0.0}
    assert wanted["left"] == 300.0  # the behaviours' own commands are left alone


def test_a_late_driver_gives_old_readings():
    plan = FaultPlan([spec("sensor_delay", at=0.0, duration=10.0, delay_s=0.2)], seed=1)
    seen = [plan.read(frame(us=float(k)), k * 0.1, 0.1).ultrasonic_cm for k in range(6)]
    assert seen == [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]


def test_draws_follow_the_seed_and_probability():
    def struck(seed):
        plan = FaultPlan([FaultSpec("x", "motor_stall", {"motor": "left"}, Range(1, 2), 0.5, at=Range(0, 5))], seed)
        for k in range(400):
            plan.read(frame(), k * 0.02, 0.02)
        return plan.struck

    runs = [struck(seed) for seed in range(40)]
    assert runs == [struck(seed) for seed in range(40)]  # the same seed, the same faults
    assert 10 <= sum(bool(r) for r in runs) <= 30  # about half the runs have it
    assert len({r[0]["t"] for r in runs if r}) > 5  # at times drawn from [0, 5]


def test_a_fault_starts_at_a_node_and_fails_localization(tmp_path, capsys):
    faults = tmp_path / "f.yaml"
    faults.write_text("faults:\n  - {kind: ultrasonic_dropout, start: {node: localize}, duration_s: 60}\n")
    out = tmp_path / "loc"
    assert main(["sim", LOCALIZE, "--faults", str(faults), "--out", str(out)]) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert "no wall nearer than" in summary["reason"] and summary["faults"][0]["t"] < 0.1
    assert "fault ultrasonic_dropout struck at 0.0 s for 60.0 s" in capsys.readouterr().out
    events = [json.loads(line) for line in (out / "trace.jsonl").read_text().splitlines()]
    assert [e["kind"] for e in events if e.get("kind", "").startswith("fault")] == ["fault"]


def test_faults_that_never_strike_leave_the_run_as_it_was(tmp_path):
    faults = tmp_path / "f.yaml"
    faults.write_text("faults:\n  - {kind: motor_stall, start: {at_s: 1}, probability: 0}\n")
    traces = []
    for name, extra in (("plain", []), ("faults", ["--faults", str(faults)])):
        assert main(["sim", SQUARE, "--robot", MINIMAL, "--seed", "5", "--out", str(tmp_path / name), *extra]) == 0
        traces.append((tmp_path / name / "trace.jsonl").read_text())
    assert traces[0] == traces[1]


def test_a_sweep_breaks_success_down_by_fault(tmp_path, capsys):
    faults = tmp_path / "f.yaml"
    faults.write_text("faults:\n  - {name: stall, kind: motor_stall, start: {at_s: 2}, duration_s: 30, probability: 0.5}\n")
    out = tmp_path / "sw"
    assert main(["sweep", SQUARE, "-n", "6", "--jobs", "2", "--robot", MINIMAL, "--out", str(out), "-q",
                 "--faults", str(faults), "--min-success", "0", "--max-error-cm", "1000"]) == 0
    s = json.loads((out / "sweep.json").read_text())
    by = s["by_fault"]
    assert set(by) <= {"stall", "none"} and sum(b["trials"] for b in by.values()) == 6
    struck = [r for r in s["records"] if r["faults"] == ["stall"]]
    assert by.get("stall", {}).get("trials", 0) == len(struck)
    assert f"--faults {faults}" in s["command"]
    assert "fault stall: struck" in capsys.readouterr().out or not struck


@pytest.mark.parametrize("path", SHIPPED, ids=[os.path.basename(p) for p in SHIPPED])
def test_the_shipped_fault_files_validate_with_the_competition(path, capsys):
    assert main(["validate", COMPETITION, "--faults", path]) == 0


@pytest.mark.parametrize("path", BAD, ids=[os.path.basename(p) for p in BAD])
def test_bad_fault_files_report_place_and_reason(path, capsys):
    with open(path, encoding="utf-8") as fh:
        first, second = fh.readline(), fh.readline()
    line, col, text = re.match(r"# expect: (\d+):(\d+) (.*)", first).groups()
    args = ["validate", "-q", COMPETITION, "--faults", path] if second.startswith("# mission") else \
        ["validate", "-q", path]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and f"{os.path.basename(path)}:{line}:{col}: {text.strip()}" in err, err


def test_the_kit_runs_a_mission_with_faults(pytester):
    pytester.makepyfile(f"""
        def test_stalled(run_mission, tmp_path):
            faults = tmp_path / "f.yaml"
            faults.write_text("faults:\\n  - {{kind: motor_stall, motor: left, start: {{at_s: 1}}, duration_s: 3}}\\n")
            result = run_mission({SQUARE!r}, robot={MINIMAL!r}, faults=str(faults))
            assert result.faults[0]["kind"] == "motor_stall" and result.faults[0]["t"] == 1.0
    """)
    pytester.runpytest("-p", "no:randomly").assert_outcomes(passed=1)


LINK_ROBOT = os.path.join(ROOT, "missions", "robots", "sim-link.yaml")


@pytest.mark.parametrize("fault, lost_in, regained_in, counted", [
    # lost for 4 s: the ground station's heartbeats stop arriving, the link is lost after its
    # 3 s timeout and regained with the first heartbeat after the fault
    ("{kind: link_loss, start: {at_s: 1}, duration_s: 4}", (3.0, 5.0), (5.0, 6.5), "fault_dropped_in"),
    # 4 s late for 6 s: the same silence, but what was sent arrives, 4 s on
    ("{kind: link_delay, delay_s: 4, start: {at_s: 1}, duration_s: 6}", (3.0, 5.0), (5.0, 6.0), "fault_delayed"),
])
def test_link_faults_on_a_real_link(tmp_path, fault, lost_in, regained_in, counted):
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nblackboard: {start_corner: 0}\n"
                       "root: {sequence: {children: [wait_for_start: {}, wait: {seconds: 9}]}}\n")
    ins = tmp_path / "i.yaml"
    ins.write_text("parameters: {start_corner: 0}\n")   # the default field's own corner
    faults = tmp_path / "f.yaml"
    faults.write_text(f"faults:\n  - {fault}\n")
    out = tmp_path / "o"
    assert main(["sim", str(mission), "--robot", LINK_ROBOT, "--instructions", str(ins), "--out", str(out),
                 "--faults", str(faults)]) == 0
    events = [json.loads(line) for line in (out / "trace.jsonl").read_text().splitlines()]
    times = {e["kind"]: e["t"] for e in events if e.get("kind") in ("link_lost", "link_regained")}
    assert lost_in[0] < times["link_lost"] < lost_in[1], times
    assert regained_in[0] <= times["link_regained"] < regained_in[1], times
    stats = next(e for e in events if e.get("kind") == "link_stats")
    assert stats[counted] > 0


def test_a_link_fault_needs_a_robot_with_a_link(tmp_path, capsys):
    faults = tmp_path / "f.yaml"
    faults.write_text("faults:\n  - {kind: link_loss, start: {at_s: 1}}\n")
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--faults", str(faults), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"{faults}:2:5: fault 'link_loss' acts on the ground-station link, and the robot has none" in err
    assert not (tmp_path / "o" / "trace.jsonl").exists()


def test_every_problem_of_a_fault_is_reported_at_once(tmp_path, capsys):
    faults = tmp_path / "f.yaml"
    faults.write_text("faults:\n  - {kind: colour_miss, start: {at_s: [10, 5]}, duration_s: -1, probability: 2}\n")
    assert main(["validate", str(faults)]) == 2
    err = capsys.readouterr().err.splitlines()
    # a bad probability used to hide the bad start and duration
    assert [line.split(": ", 1)[0] for line in err] == [f"{faults}:2:39", f"{faults}:2:61", f"{faults}:2:78"], err

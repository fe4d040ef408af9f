"""`istallion sim` / `run` around the run: `run` needs a robot, the final line
prints a pose error only when the estimate is meant to be in the field frame,
and a long simulation on a terminal shows a progress line that changes nothing."""
import io
import json
import os
import sys

from executive import cli_run
from executive.cli import main
from executive.runtime import RunResult

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
MINIMAL = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _result(**kw) -> RunResult:
    base = dict(status="SUCCESS", reason="'Square' succeeded", sim_time_s=12.0, wall_time_s=0.3, ticks=300,
                cycles=600, pose_est={"x_cm": 10.0, "y_cm": 10.0, "theta_deg": 0.0},
                pose_true={"x_cm": 12.0, "y_cm": 10.0, "theta_deg": 1.0}, stats={}, localization=None)
    base.update(kw)
    return RunResult(**base)


def test_run_without_robot_is_an_error(tmp_path, capsys):
    m = tmp_path / "m.yaml"
    m.write_text("root: success\n")
    assert main(["run", str(m), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--robot" in err[0], err
    assert not (tmp_path / "o").exists()


def test_final_error_only_when_the_pose_is_known():
    summary = {"error": {"position_cm": 2.0, "heading_deg": 1.0}}
    unknown = cli_run.result_line("square", _result(), summary)
    assert "final error" not in unknown and unknown.startswith("square: SUCCESS ('Square' succeeded) in 12.0 s")
    started = cli_run.result_line("square", _result(start_known=True), summary)
    assert started.endswith("; final error 2.00 cm, 1.00°")
    localized = cli_run.result_line("square", _result(localization={"x_cm": 1}), summary)
    assert "final error 2.00 cm" in localized


def test_a_mission_that_never_localizes_prints_no_final_error(tmp_path, capsys):
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("square: SUCCESS") and "final error" not in out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert "error" in summary  # still recorded for those who know what it means


def test_no_progress_line_off_a_terminal(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(cli_run, "PROGRESS_AFTER_S", 0.0)
    monkeypatch.setattr(cli_run, "PROGRESS_EVERY_S", 0.01)
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "\r" not in err and "simulated" not in err


def test_progress_line_on_a_terminal_changes_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(cli_run, "PROGRESS_AFTER_S", 0.0)
    monkeypatch.setattr(cli_run, "PROGRESS_EVERY_S", 0.01)
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "plain"), "--seed", "3"]) == 0
    term = FakeTerminal()
    monkeypatch.setattr(sys, "stderr", term)
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "tty"), "--seed", "3"]) == 0
    shown = term.getvalue()
    assert "\r\x1b[K" in shown and " s simulated" in shown and "running" in shown, repr(shown[:300])
    assert shown.endswith("\r\x1b[K")  # cleared at the end: nothing left on the line
    assert (tmp_path / "plain" / "trace.jsonl").read_bytes() == (tmp_path / "tty" / "trace.jsonl").read_bytes()


def test_progress_line_is_cleared_before_other_messages(monkeypatch):
    term, before = FakeTerminal(), sys.stderr
    progress = cli_run.Progress(lambda: "7.0 s simulated, running 'x'", term, after_s=0.0, every_s=60.0)
    with progress:
        progress.show()
        print("istallion: ground station connected", file=sys.stderr)
        progress.show()
    text = term.getvalue()
    assert "\r\x1b[K7.0 s simulated, running 'x'\r\x1b[Kistallion: ground station connected\n" in text
    assert text.endswith("\r\x1b[K")
    assert sys.stderr is before  # put back


def test_progress_not_for_run(tmp_path, monkeypatch):
    monkeypatch.setattr(cli_run, "PROGRESS_AFTER_S", 0.0)
    monkeypatch.setattr(cli_run, "PROGRESS_EVERY_S", 0.01)
    m = tmp_path / "w.yaml"
    m.write_text("root:\n  wait: {seconds: 0.3}\n")
    term = FakeTerminal()
    monkeypatch.setattr(sys, "stderr", term)
    assert main(["run", str(m), "--robot", MINIMAL, "--out", str(tmp_path / "o")]) == 0
    assert "simulated" not in term.getvalue()


def test_a_known_start_prints_the_final_error(tmp_path, capsys):
    field = os.path.join(ROOT, "missions", "fields", "open.yaml")  # start: {pose: [6.5, 6.5, 0]}
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--field", field, "--out", str(tmp_path / "o")]) == 0
    assert "; final error " in capsys.readouterr().out

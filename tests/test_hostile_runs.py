"""`istallion sim` against hostile output folders and signals (issue 13, "Runs,
signals and output"): an output folder that cannot be used is one line and exit
2 before anything moves, an earlier trace untouched; a disk that fills up
mid-run stops the run and the motors, keeps what was written and says so in one
line; Ctrl-C or SIGTERM at any moment (plugins loading, the driver starting, a
second one while the run winds down) prints no traceback.

The signal tests run `istallion` as a real process (tests/hostile_launch.py,
the sim driver made slow and observable) and send it real signals. The full
and read-only disks are real: a small tmpfs in a user and mount namespace of
its own (`unshare -rm`), skipped where those are not allowed; /dev/full gives
ENOSPC for one file."""
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap

import pytest

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
MINIMAL = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
LAUNCH = os.path.join(ROOT, "tests", "hostile_launch.py")
EARLIER = '{"type":"start","mission":"earlier"}\n{"type":"end","status":"SUCCESS"}\n'


def _one_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    return lines[0]


# -- output folders that cannot be used, known at start ---------------------------------

@pytest.mark.parametrize("command", ["sim", "run"])
def test_out_is_a_file(tmp_path, capsys, command):
    out = tmp_path / "out"
    out.write_text("not a folder\n")
    assert main([command, SQUARE, "--robot", MINIMAL, "--out", str(out)]) == 2
    line = _one_line(capsys.readouterr().err)
    assert str(out) in line and "not a folder" in line, line
    assert out.read_text() == "not a folder\n"


def test_out_under_a_file(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    out = tmp_path / "file" / "run"
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--out", str(out)]) == 2
    line = _one_line(capsys.readouterr().err)
    assert str(out) in line and str(tmp_path / "file") in line and "not a folder" in line, line


def test_trace_in_the_way(tmp_path, capsys):
    (tmp_path / "out" / "trace.jsonl").mkdir(parents=True)  # a folder where the trace goes
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "out")]) == 2
    line = _one_line(capsys.readouterr().err)
    assert line.endswith("trace.jsonl: cannot write the trace: Is a directory"), line


def _unshare_ok() -> bool:
    if not shutil.which("unshare") or not shutil.which("mount"):
        return False
    try:
        return subprocess.run(["unshare", "-rm", "true"], capture_output=True, timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


needs_namespaces = pytest.mark.skipif(not _unshare_ok(), reason="no unprivileged user/mount namespaces")


def _in_tmpfs(mnt, size_k: int, prepare: str, after: str, args):
    """`hostile_launch.py ARGS` with a tmpfs of SIZE_K KiB on MNT: the shell's PREPARE
    before, AFTER once it ended (the tmpfs goes with the namespace: copy out what to check)."""
    script = f'mount -t tmpfs -o size={size_k}k tmpfs "{mnt}" && {prepare} "$@"; rc=$?; {after}; exit $rc'
    return subprocess.run(["unshare", "-rm", "sh", "-c", script, "sh", sys.executable, LAUNCH, *args],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)


@needs_namespaces
def test_read_only_out_keeps_the_earlier_trace(tmp_path):
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    prepare = f"mkdir {mnt}/out && printf '%s' '{EARLIER}' > {mnt}/out/trace.jsonl && mount -o remount,ro {mnt} &&"
    run = _in_tmpfs(mnt, 64, prepare, f"cat {mnt}/out/trace.jsonl > {tmp_path}/after",
                    ["sim", SQUARE, "--robot", MINIMAL, "--out", f"{mnt}/out"])
    assert run.returncode == 2, run.stderr
    line = _one_line(run.stderr)
    assert f"{mnt}/out" in line and "read-only" in line.lower(), line
    assert "START" not in run.stdout  # refused before the driver started
    assert (tmp_path / "after").read_text() == EARLIER


@needs_namespaces
def test_full_disk_at_start_keeps_the_earlier_trace(tmp_path):
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    prepare = (f"mkdir {mnt}/out && printf '%s' '{EARLIER}' > {mnt}/out/trace.jsonl && "
               f"{{ cat /dev/zero > {mnt}/filler 2>/dev/null; true; }} &&")
    run = _in_tmpfs(mnt, 64, prepare, f"cat {mnt}/out/trace.jsonl > {tmp_path}/after",
                    ["sim", SQUARE, "--robot", MINIMAL, "--out", f"{mnt}/out"])
    assert run.returncode == 2, run.stderr
    line = _one_line(run.stderr)
    assert f"{mnt}/out" in line and "no space left" in line.lower(), line
    assert "START" not in run.stdout
    assert (tmp_path / "after").read_text() == EARLIER


# -- a disk that fills up while the robot runs -------------------------------------------

@needs_namespaces
def test_disk_full_mid_run_stops_the_motors_and_keeps_the_trace(tmp_path):
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    run = _in_tmpfs(mnt, 40, "", f"cp -r {mnt}/out {tmp_path}/kept",
                    ["sim", SQUARE, "--robot", MINIMAL, "--out", f"{mnt}/out"])
    assert run.returncode == 1, run.stdout + run.stderr
    assert "Traceback" not in run.stderr and "internal error" not in run.stderr, run.stderr
    full = [ln for ln in run.stderr.splitlines() if "trace.jsonl" in ln]
    assert len(full) == 1 and "no space left" in full[0].lower() and "stopped" in full[0], run.stderr
    assert "START" in run.stdout and "STOP_ALL" in run.stdout  # it ran, and the motors were stopped
    lines = (tmp_path / "kept" / "trace.jsonl").read_text(encoding="utf-8").splitlines()
    records = [json.loads(ln) for ln in lines]  # what was written is whole lines, every one
    assert records[0]["type"] == "start" and any(r["type"] == "tick" for r in records)
    assert len(lines) < 700  # the run was cut short (the whole square is ~1,200 lines)


def _limit_file_size():
    import resource

    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails (EFBIG), no signal
    resource.setrlimit(resource.RLIMIT_FSIZE, (40_000, 40_000))


def test_a_file_size_limit_mid_run_stops_the_run(tmp_path):
    """The same without namespaces: RLIMIT_FSIZE makes the trace's writes fail partway."""
    proc = launch(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "o")], preexec_fn=_limit_file_size)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 2, err  # the trace, and the picture (too large as well)
    assert "trace.jsonl: File too large; the run was stopped, the trace keeps its first" in lines[1], err
    assert "could not draw the trajectory: File too large" in lines[0], err
    assert "STOP_ALL" in out
    trace = (tmp_path / "o" / "trace.jsonl").read_text(encoding="utf-8")
    assert trace.endswith("\n") and len(trace) <= 40_000
    records = [json.loads(ln) for ln in trace.splitlines()]
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["status"] == "FAILURE" and "the run was stopped" in summary["reason"]
    assert str(len(records)) in summary["reason"] and summary["sim_time_s"] < 20
    assert not (tmp_path / "o" / "trajectory.png").exists()


def test_summary_and_picture_on_a_full_device(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    os.symlink("/dev/full", out / "summary.json")      # every write: ENOSPC
    os.symlink("/dev/full", out / "trajectory.png")
    assert main(["sim", SQUARE, "--robot", MINIMAL, "--out", str(out)]) == 1
    captured = capsys.readouterr()
    err = [ln for ln in captured.err.splitlines() if ln.strip()]
    assert "Traceback" not in captured.err and "internal error" not in captured.err, captured.err
    assert len(err) == 2, captured.err
    assert "summary.json" in err[0] and "no space left" in err[0].lower(), err
    assert "trajectory" in err[1] and "no space left" in err[1].lower(), err
    assert captured.out.startswith("square: SUCCESS")
    assert f"wrote {out / 'trace.jsonl'}\n" in captured.out  # only what was written
    records = [json.loads(ln) for ln in (out / "trace.jsonl").read_text().splitlines()]
    assert records[-1]["type"] == "end" and records[-1]["status"] == "SUCCESS"
    assert not os.path.lexists(out / "summary.json") and not os.path.lexists(out / "trajectory.png")  # no half file


# -- a start that fails, and signals ----------------------------------------------------

def launch(args, env=None, **kw):
    return subprocess.Popen([sys.executable, LAUNCH, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=ROOT, env=dict(os.environ, **(env or {})), **kw)


def _wait_for(proc, word: str) -> str:
    seen = ""
    while word not in seen:
        line = proc.stdout.readline()
        assert line, f"the process ended before printing {word}: {proc.stderr.read()}"
        seen += line
    return seen


def test_a_start_that_fails_is_one_line(tmp_path):
    proc = launch(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "o")],
                  env={"HOSTILE_START_RAISES": "1"})
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 2, err
    line = _one_line(err)
    assert "the motor port is gone" in line and "start() was not called" not in line, line
    assert "STOP_ALL" in out
    records = [json.loads(ln) for ln in (tmp_path / "o" / "trace.jsonl").read_text().splitlines()]
    assert records[-1]["type"] == "end" and records[-1]["errors"] == [records[-1]["reason"]], records[-1]


@pytest.mark.parametrize("sig, reason", [(signal.SIGINT, "interrupted (Ctrl-C)"),
                                         (signal.SIGTERM, "stopped by SIGTERM")])
def test_a_signal_while_the_driver_starts(tmp_path, sig, reason):
    proc = launch(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "o")],
                  env={"HOSTILE_SLOW_START": "30"})
    _wait_for(proc, "START")
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert "Traceback" not in err and "start() was not called" not in err, err
    assert err.strip() == "", err  # the reason is in the result line
    assert "STOP_ALL" in out and f"square: FAILURE ({reason})" in out, out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["reason"] == reason and "errors" not in summary, summary


def test_a_second_ctrl_c_while_the_run_winds_down(tmp_path):
    proc = launch(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "o")],
                  env={"HOSTILE_SLOW_START": "30", "HOSTILE_SLOW_STOP": "30"})
    _wait_for(proc, "START")
    proc.send_signal(signal.SIGINT)
    _wait_for(proc, "STOPPING")   # the first stop_all of the shutdown hangs: a second Ctrl-C
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert "Traceback" not in err, err
    assert "STOP_ALL" in out  # the next stop step still ran
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["reason"] == "interrupted (Ctrl-C)"
    records = [json.loads(ln) for ln in (tmp_path / "o" / "trace.jsonl").read_text().splitlines()]
    assert records[-1]["type"] == "end"


def test_ctrl_c_while_the_picture_is_drawn(tmp_path):
    proc = launch(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "o")],
                  env={"HOSTILE_SLOW_PICTURE": "30"})
    _wait_for(proc, "DRAWING")
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    line = _one_line(err)
    assert line == "istallion: could not draw the trajectory: interrupted (Ctrl-C)", line
    assert "square: SUCCESS (mission complete)" in out  # the run's line and what was written
    assert f"wrote {tmp_path / 'o' / 'summary.json'}, {tmp_path / 'o' / 'trace.jsonl'}\n" in out, out
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["status"] == "SUCCESS"


def test_ctrl_c_while_the_monitor_starts_keeps_the_earlier_trace(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "trace.jsonl").write_text(EARLIER)
    proc = launch(["sim", SQUARE, "--robot", MINIMAL, "--out", str(out), "--monitor", "0"],
                  env={"HOSTILE_SLOW_MONITOR": "30"})
    _wait_for(proc, "MONITOR")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert _one_line(err) == "istallion: interrupted"
    assert (out / "trace.jsonl").read_text() == EARLIER  # put back where it was
    assert sorted(os.listdir(out)) == ["trace.jsonl"]


SLOW_PLUGIN = '''
import sys, time
print("LOADING", flush=True)
time.sleep(30)


def register(registry):
    pass
'''


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_plugins_load(tmp_path, sig):
    site = tmp_path / "site"
    (site / "istallion_slow").mkdir(parents=True)
    (site / "istallion_slow" / "__init__.py").write_text(textwrap.dedent(SLOW_PLUGIN))
    dist = site / "istallion_slow-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: istallion-slow\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[istallion.plugins]\nslow = istallion_slow:register\n")
    proc = launch(["sim", SQUARE, "--robot", MINIMAL, "--out", str(tmp_path / "o")],
                  env={"PYTHONPATH": str(site)})
    _wait_for(proc, "LOADING")
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    line = _one_line(err)
    assert line in ("istallion: interrupted", "istallion: stopped by SIGTERM"), line
    assert not (tmp_path / "o").exists()

"""An interrupted sweep, with real signals to a real `istallion sweep` process: one Ctrl-C
(SIGINT to the process group, as a terminal sends it) or one SIGTERM (to the sweep's process,
as `kill` sends it) stops the workers within seconds, writes sweep.json with the finished
trials and the sweep marked interrupted, exits 1, prints no traceback and leaves no process."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ISTALLION = os.path.join(os.path.dirname(sys.executable), "istallion")
MISSION = os.path.join(ROOT, "missions", "square.yaml")
ROBOT = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
N = 40  # ~0.4 s a trial: still running when the signal comes
STOP_WITHIN_S = 8.0  # from the signal to the exit, writing sweep.json and sweep.png included

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc for the processes")


def group_members(pgid: int) -> list[int]:
    """The live (not zombie) processes of a process group."""
    found = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat", encoding="utf-8") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            found.append(int(name))
    return found


def start_sweep(tmp_path, *extra):
    """The sweep in a session of its own (its process group: the sweep and its workers); returns
    the process once at least two trials have finished (their traces are kept)."""
    out = tmp_path / "sw"
    err = open(tmp_path / "stderr.txt", "w+", encoding="utf-8")
    proc = subprocess.Popen([ISTALLION, "sweep", MISSION, "-n", str(N), "--robot", ROBOT, "--out", str(out),
                             "-q", "--min-success", "0", "--keep-traces", *extra],
                            stdout=subprocess.DEVNULL, stderr=err, start_new_session=True, cwd=tmp_path)
    jobs = int(extra[extra.index("--jobs") + 1]) if "--jobs" in extra else 2
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        trials = out / "trials"
        if trials.is_dir() and len(os.listdir(trials)) >= jobs + 2:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the sweep ended before it could be interrupted"
    return proc, out, err


def interrupt(proc, signals, to_group: bool, gap_s: float = 0.3):
    """Send the signals; returns (exit code, seconds from the first signal to the exit)."""
    t0 = time.monotonic()
    for k, sig in enumerate(signals):
        if k:
            time.sleep(gap_s)
        (os.killpg if to_group else os.kill)(proc.pid, sig)
    try:
        code = proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        pytest.fail("the sweep did not stop within 30 s of the signal")
    return code, time.monotonic() - t0


def check_interrupted(proc, out, err, code, took, sig_name):
    err.seek(0)
    stderr = err.read()
    err.close()
    assert code == 1, stderr
    assert took < STOP_WITHIN_S, f"stopped {took:.1f} s after the signal"
    assert "Traceback" not in stderr and "Error" not in stderr, stderr
    assert "interrupted" in stderr
    time.sleep(0.2)
    assert group_members(proc.pid) == [], "worker processes left behind"
    s = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
    assert s["interrupted"] is True and s["interrupted_by"] == sig_name
    assert s["trials_planned"] == N
    finished = [r["seed"] for r in s["records"]]
    assert len(finished) >= 1 and s["trials"] == len(finished)
    # every trial is either finished, stopped part-way, or never started; none twice
    seeds = finished + s["interrupted_seeds"] + s["not_run_seeds"]
    assert sorted(seeds) == list(range(1, N + 1))
    # a finished trial ran to its end: none of them is the trial the signal stopped
    assert all("SIGTERM" not in r["reason"] and "interrupted" not in r["reason"] for r in s["records"])
    assert s["not_run_seeds"], "the sweep went on after the signal"
    # what an interrupted trial left is removed; the finished trials' traces stay
    assert sorted(int(d) for d in os.listdir(out / "trials")) == sorted(finished)
    assert (out / "sweep.png").stat().st_size > 1000
    return s


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_one_ctrl_c_stops_the_sweep(tmp_path, jobs):
    proc, out, err = start_sweep(tmp_path, "--jobs", jobs)
    code, took = interrupt(proc, [signal.SIGINT], to_group=True)
    check_interrupted(proc, out, err, code, took, "SIGINT")


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_one_sigterm_stops_the_sweep(tmp_path, jobs):
    proc, out, err = start_sweep(tmp_path, "--jobs", jobs)
    code, took = interrupt(proc, [signal.SIGTERM], to_group=False)
    check_interrupted(proc, out, err, code, took, "SIGTERM")


def test_sigterm_to_the_whole_group_stops_the_sweep(tmp_path):
    # as a service manager stops a process and its children: the workers get it too
    proc, out, err = start_sweep(tmp_path, "--jobs", "2")
    code, took = interrupt(proc, [signal.SIGTERM], to_group=True)
    check_interrupted(proc, out, err, code, took, "SIGTERM")


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_double_ctrl_c_stops_it_too(tmp_path, jobs):
    proc, out, err = start_sweep(tmp_path, "--jobs", jobs)
    code, took = interrupt(proc, [signal.SIGINT, signal.SIGINT], to_group=True, gap_s=0.05)
    check_interrupted(proc, out, err, code, took, "SIGINT")


def test_ctrl_c_on_a_local_dask_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed", reason="dask is an optional extra")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        proc, out, err = start_sweep(tmp_path, "--scheduler", cluster.scheduler_address)
        code, took = interrupt(proc, [signal.SIGINT], to_group=True)
        s = check_interrupted(proc, out, err, code, took, "SIGINT")
        assert s["scheduler"] == cluster.scheduler_address
        # the sweep's trials are cancelled on the cluster: none is left waiting for a worker
        with distributed.Client(cluster.scheduler_address, timeout=5) as client:
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline and client.run_on_scheduler(lambda dask_scheduler:
                                                                          len(dask_scheduler.tasks)):
                time.sleep(0.2)
            assert client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks)) == 0


def test_interrupted_before_any_trial_finished(tmp_path, monkeypatch, capsys):
    # sweep.json is still written (no record, every trial listed), without a warning from the picture
    import warnings

    import executive.sweep as sweep_mod
    from executive.cli import main

    def ctrl_c(spec):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_mod, "run_trial", ctrl_c)
    out = tmp_path / "sw"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code = main(["sweep", MISSION, "-n", "3", "--jobs", "1", "--robot", ROBOT, "--out", str(out), "-q"])
    assert code == 1
    s = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
    assert s["records"] == [] and s["trials"] == 0 and s["interrupted"] is True
    assert s["interrupted_seeds"] == [1] and s["not_run_seeds"] == [2, 3] and s["interrupted_by"] == "SIGINT"
    assert (out / "sweep.png").is_file()
    assert "interrupted after 0 of 3 trials" in capsys.readouterr().err


def test_a_sweep_that_ran_to_its_end_says_so(tmp_path):
    from executive.cli import main

    out = tmp_path / "sw"
    assert main(["sweep", MISSION, "-n", "2", "--jobs", "2", "--robot", ROBOT, "--out", str(out), "-q",
                 "--min-success", "0"]) == 0
    s = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
    assert s["interrupted"] is False and s["interrupted_by"] is None and s["trials_planned"] == 2
    assert s["interrupted_seeds"] == [] and s["not_run_seeds"] == [] and s["trials"] == 2


def test_an_interrupt_keeps_what_the_cluster_finished_before_this_process_heard(tmp_path, monkeypatch):
    # a worker's result reaches the sweep later than the worker finishes it (CI saw a Ctrl-C
    # land in between): the trials the scheduler holds as finished are still recorded
    distributed = pytest.importorskip("dask.distributed", reason="dask is an optional extra")
    from executive.sweep import SweepStop, TrialSpec, run_sweep

    specs = [TrialSpec(MISSION, ROBOT, seed, {}) for seed in (1, 2, 3)]
    monkeypatch.setattr(distributed.Future, "done", lambda self: False)  # no result ever heard
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster.scheduler_address) as watcher:
            def finished(dask_scheduler):
                return sum(ts.state == "memory" for ts in dask_scheduler.tasks.values())

            records: list = []
            with SweepStop() as stop:
                import threading

                def interrupt_after_two():
                    deadline = time.monotonic() + 60
                    while time.monotonic() < deadline and watcher.run_on_scheduler(finished) < 2:
                        time.sleep(0.05)
                    stop.note("SIGINT")

                threading.Thread(target=interrupt_after_two, daemon=True).start()
                run_sweep(specs, 1, cluster.scheduler_address, progress=False, records=records, stop=stop)
    assert len(records) >= 2 and all(r["status"] for r in records)
    assert not {r["seed"] for r in records} & set(stop.interrupted_seeds)


class _SignalsInItsFinalizer:
    """Garbage whose finalizer runs while the signal comes: the signal's handler runs inside
    it, where an exception is not raised but printed and dropped (as when the collector frees
    the last trial's pymunk bodies the moment Ctrl-C comes)."""

    def __init__(self, sig):
        self.sig, self.cycle = sig, self

    def __del__(self):
        os.kill(os.getpid(), self.sig)
        for _ in range(100_000):  # the handler runs at one of these steps
            pass


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_that_comes_in_a_finalizer_still_stops_the_trial(sig, monkeypatch):
    import gc

    import executive.sweep as sweep_mod
    from executive.errors import Stopped
    from executive.sweep import SweepStop, TrialSpec, run_sweep

    def on_term(signum, frame):  # what a Runner does with SIGTERM while its run goes
        raise Stopped()

    def trial(spec):
        if spec.seed == 1:
            return {"seed": 1}
        old = signal.signal(signal.SIGTERM, on_term)
        try:
            _SignalsInItsFinalizer(sig)
            gc.collect()
            deadline = time.monotonic() + 8
            while time.monotonic() < deadline:  # the trial goes on until the signal stops it
                time.sleep(0.01)
        finally:
            signal.signal(signal.SIGTERM, old)
        return {"seed": spec.seed}

    monkeypatch.setattr(sweep_mod, "run_trial", trial)
    records: list = []
    t0 = time.monotonic()
    with SweepStop() as stop:
        run_sweep([TrialSpec(MISSION, ROBOT, seed, {}) for seed in (1, 2, 3)], 1, progress=False,
                  records=records, stop=stop)
    assert time.monotonic() - t0 < 4
    assert records == [{"seed": 1}] and stop.interrupted_seeds == [2]
    assert stop.signals == [signal.Signals(sig).name]  # one signal, however often it was raised


def test_a_sigterm_that_comes_in_a_finalizer_still_stops_a_workers_trial(monkeypatch):
    import gc

    import executive.sweep as sweep_mod
    from executive.errors import Stopped
    from executive.sweep import TrialSpec, run_sweep

    def on_term(signum, frame):  # what a worker's Runner does with a SIGTERM
        raise Stopped()

    def trial(spec):  # in a worker (forked: it inherits the patched module)
        if spec.seed == 2:
            return {"seed": 2}
        signal.signal(signal.SIGTERM, on_term)
        _SignalsInItsFinalizer(signal.SIGTERM)
        gc.collect()
        deadline = time.monotonic() + 8
        while time.monotonic() < deadline:  # the trial goes on until the signal stops it
            time.sleep(0.01)
        return {"seed": 1}

    monkeypatch.setattr(sweep_mod, "run_trial", trial)
    t0 = time.monotonic()
    records = run_sweep([TrialSpec(MISSION, ROBOT, seed, {}) for seed in (1, 2)], 2, progress=False)
    assert time.monotonic() - t0 < 4
    assert records == [{"seed": 2}]  # trial 1 was stopped (a worker told so leaves)


def test_a_trial_started_after_its_sweep_ended_writes_nothing(tmp_path):
    """A cluster's worker may start a cancelled trial after the interrupted sweep left: it finds
    the sweep's running flag gone and writes nothing into the sweep's folder."""
    from executive.sweep import TrialSpec, run_trial, sweep_running_flag

    spec = TrialSpec(MISSION, ROBOT, 4, {}, trace_dir=str(tmp_path), running_flag=sweep_running_flag(str(tmp_path)))
    rec = run_trial(spec)
    assert rec["not_run"] and not rec["success"]
    assert os.listdir(tmp_path) == []


def test_a_trial_whose_sweep_ends_while_it_makes_its_folder_removes_it(tmp_path, monkeypatch):
    """The sweep removes its flag, then what trials left; a trial that made its folder in between
    sees the flag gone and removes the folder itself."""
    import executive.sweep as sweep

    flag = sweep.sweep_running_flag(str(tmp_path))
    open(flag, "w").close()
    made = os.makedirs

    def makedirs_as_the_sweep_ends(path, *args, **kwargs):
        made(path, *args, **kwargs)
        if str(path).startswith(str(tmp_path / "trials")) and os.path.exists(flag):
            os.remove(flag)

    monkeypatch.setattr(sweep.os, "makedirs", makedirs_as_the_sweep_ends)
    rec = sweep.run_trial(sweep.TrialSpec(MISSION, ROBOT, 4, {}, trace_dir=str(tmp_path), running_flag=flag))
    assert rec["not_run"]
    assert os.listdir(tmp_path / "trials") == []

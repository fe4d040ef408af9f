"""The temporary fake sysfs tree of `istallion sim --fake-sysfs` is removed
on every way out: a normal end, an error at start, a Ctrl-C (also one that
lands while the driver is closing), and after a simulation that was killed
outright (the next one removes it). Each test uses a private TMPDIR."""
import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import threading
import time

import pytest

from plugins.ev3.driver import Ev3Driver
from plugins.ev3.fake_world import FakeWorld

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
ISTALLION = os.path.join(os.path.dirname(sys.executable), "istallion")


@pytest.fixture
def private_tmp(tmp_path, monkeypatch):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp))
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    return tmp


def _interrupt_in(seconds):
    """A Ctrl-C (SIGINT to this process) after some seconds."""
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


@pytest.mark.parametrize("connection", ["local", "agent"])
def test_a_ctrl_c_while_the_driver_closes_still_removes_the_tree(private_tmp, connection):
    driver = Ev3Driver(connection=connection, reply_timeout_s=0.2)
    driver.attach_simulated_world(FakeWorld())
    driver.start()
    driver.command({"left": 100})
    driver.read()
    assert os.listdir(private_tmp)
    agent = driver._agent_proc
    if agent is not None:
        os.kill(agent.pid, signal.SIGSTOP)   # a slow agent: close() waits for it to exit
    else:
        real = driver._devices.close

        def slow():
            time.sleep(2.0)
            real()
        driver._devices.close = slow
    timer = _interrupt_in(0.6)   # after stop_all()'s reply timeout: while close() waits
    try:
        with pytest.raises(KeyboardInterrupt):
            driver.close()
    finally:
        timer.cancel()
        if agent is not None and agent.poll() is None:
            agent.kill()
            agent.wait(5)
    assert os.listdir(private_tmp) == [], "the tree is left behind"
    if agent is not None:
        assert agent.poll() is not None, "the agent is left behind"


def _sim(args, tmp, out, ctrl_c=False):
    """istallion sim --fake-sysfs with TMPDIR=tmp; ctrl_c: a SIGINT once the tree is there."""
    env = dict(os.environ, TMPDIR=str(tmp))
    proc = subprocess.Popen([ISTALLION, "sim", "missions/localize.yaml", "--fake-sysfs", "--out", str(out)]
                            + args, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if ctrl_c:
        deadline = time.monotonic() + 30
        while not os.listdir(tmp) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(0.5)   # the run is going
        proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    return proc.returncode, err.decode()


@pytest.mark.parametrize("robot, args, code", [
    ("ev3", [], 0),
    ("ev3-local", ["--set", "driver.sim_wiring={in1: colour_left}"], 2),
], ids=["agent-end", "local-error"])
def test_istallion_sim_fake_sysfs_leaves_no_temporary_tree(private_tmp, tmp_path, robot, args, code):
    rc, err = _sim(["--robot", f"missions/robots/{robot}.yaml"] + args, private_tmp, tmp_path / "out")
    assert rc == code, err
    assert os.listdir(private_tmp) == []


def test_istallion_sim_fake_sysfs_ctrl_c_leaves_no_temporary_tree(private_tmp, tmp_path):
    rc, err = _sim(["--robot", "missions/robots/ev3.yaml", "--realtime"], private_tmp, tmp_path / "out",
                   ctrl_c=True)
    assert rc == 1 and "Traceback" not in err, err
    assert os.listdir(private_tmp) == []


def test_the_tree_of_a_killed_simulation_is_removed_by_the_next_one(private_tmp):
    script = textwrap.dedent("""
        import os, signal, sys
        sys.path.insert(0, sys.argv[1])
        from plugins.ev3.driver import Ev3Driver
        from plugins.ev3.fake_world import FakeWorld
        d = Ev3Driver(connection="local")
        d.attach_simulated_world(FakeWorld())
        d.start()
        print(d.sim_tree, flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    run = subprocess.run([sys.executable, "-c", script, REPO], capture_output=True, timeout=30,
                         env=dict(os.environ, TMPDIR=str(private_tmp)))
    assert run.returncode == -9, run.stderr.decode()
    left = run.stdout.decode().strip()
    assert os.path.isdir(left)
    mine = Ev3Driver(connection="local")
    mine.attach_simulated_world(FakeWorld())   # not started: attaching is enough
    try:
        assert not os.path.exists(os.path.dirname(left)), "a dead simulation's tree is kept"
        assert os.path.isdir(mine.sim_tree)
    finally:
        mine.close()
    assert os.listdir(private_tmp) == []

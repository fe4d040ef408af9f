"""Whole missions through the EV3 driver against the simulated sysfs tree
(`istallion sim ... --fake-sysfs`): the real ev3dev2 classes read and write
the tree, the pymunk world behind it moves the motors and feeds the sensors.

Accuracy is compared with the sim driver on the same seeds and fields. The
bounds are those of benchmarks/localization_accuracy.py (max 2 cm, 3° per
trial), and the EV3 paths' mean errors may exceed the sim driver's by no more
than the trial-to-trial noise (0.25 cm, 0.5°; over 32 trials the three paths'
means are all about 0.02 cm and 0.1-0.2°): the agent adds one control period
of command latency, the driver rounds speeds to whole counts/s.
"""
import json
import os
import re
import select
import signal
import socket
import subprocess
import sys
import time

import pytest

from executive import Pose, default_registry, load_mission, load_robot_config
from executive.runtime import Runner
from plugins.ev3 import brick_agent
from plugins.ev3.fakesys import pending_commands
from plugins.sim.driver import SimDriver

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
ISTALLION = os.path.join(os.path.dirname(sys.executable), "istallion")
LOCALIZE = os.path.join(REPO, "missions", "localize.yaml")
COMPETITION = os.path.join(REPO, "missions", "competition.yaml")
ROBOTS = os.path.join(REPO, "missions", "robots")
FIELDS = [os.path.join(REPO, "missions", "fields", f)
          for f in ("default.yaml", "corner1.yaml", "corner2.yaml", "corner3.yaml")]
T = 30.48
MAX_POS_CM, MAX_HEAD_DEG = 2.0, 3.0         # per trial (the localization benchmark's max)
NOISE_POS_CM, NOISE_HEAD_DEG = 0.25, 0.5    # mean over the trials, EV3 path vs sim driver


def _errors(localization: dict) -> tuple[float, float]:
    est, true = Pose(**localization["pose_est"]), Pose(**localization["pose_true"])
    return est.distance_to(true), abs(est.heading_error_to(true))


def _run(mission_path, robot, seed, field, tmp_path, through_tree: bool):
    registry = default_registry()
    mission = load_mission(mission_path, registry)
    world = {"seed": seed, "field": field}
    if through_tree:
        config = load_robot_config(os.path.join(ROBOTS, robot), registry)
        runner = Runner(mission, config, seed=seed, world_driver=(SimDriver, world),
                        trace_path=str(tmp_path / f"{robot}-{seed}.jsonl"))
    else:
        config = load_robot_config(os.path.join(ROBOTS, "sim.yaml"), registry)
        runner = Runner(mission, config, seed=seed, overrides={"driver": world},
                        trace_path=str(tmp_path / f"sim-{seed}.jsonl"))
    return runner.run()


def _corner_crossing(corner: int, size=(12, 12)) -> tuple[float, float]:
    """The gridline crossing one tile in from corner k's walls (independent of the code)."""
    nx, ny = size
    x = T if corner in (0, 3) else (nx - 1) * T
    y = T if corner in (0, 1) else (ny - 1) * T
    return x, y


@pytest.mark.parametrize("robot", ["ev3-local.yaml", "ev3.yaml"])
def test_localization_through_the_ev3_driver_is_as_accurate_as_the_sim_driver(robot, tmp_path):
    sim_errors, ev3_errors = [], []
    for corner, field in enumerate(FIELDS):
        seed = 11 + corner
        sim = _run(LOCALIZE, None, seed, field, tmp_path, through_tree=False)
        ev3 = _run(LOCALIZE, robot, seed, field, tmp_path, through_tree=True)
        assert sim.success, sim.reason
        assert ev3.success, f"corner {corner}: {ev3.reason}"
        # it really went through the tree (and the agent for ev3.yaml), and nothing was refused
        assert ev3.stats["fake_sysfs_errors"] == 0
        assert ("agent_watchdog_stops" in ev3.stats) == (robot == "ev3.yaml")
        assert ev3.localization["corner"] == corner
        # the robot ends near its corner's crossing, in the truth too
        x, y = _corner_crossing(corner)
        truth = ev3.localization["pose_true"]
        assert abs(truth["x_cm"] - x) < 5 and abs(truth["y_cm"] - y) < 5, truth
        pos, head = _errors(ev3.localization)
        assert pos <= MAX_POS_CM and head <= MAX_HEAD_DEG, (corner, pos, head)
        sim_errors.append(_errors(sim.localization))
        ev3_errors.append((pos, head))
    n = len(FIELDS)
    sim_pos, sim_head = (sum(e[i] for e in sim_errors) / n for i in (0, 1))
    ev3_pos, ev3_head = (sum(e[i] for e in ev3_errors) / n for i in (0, 1))
    assert ev3_pos <= sim_pos + NOISE_POS_CM, (ev3_errors, sim_errors)
    assert ev3_head <= sim_head + NOISE_HEAD_DEG, (ev3_errors, sim_errors)


def _cli(*args, timeout=120):
    return subprocess.run([ISTALLION, *args], cwd=REPO, capture_output=True, text=True,
                          timeout=timeout)


def test_the_issue_command_localizes_through_the_brick_agent_on_loopback(tmp_path):
    """istallion sim missions/localize.yaml --robot missions/robots/ev3.yaml --fake-sysfs"""
    seed = 7
    run = _cli("sim", "missions/localize.yaml", "--robot", "missions/robots/ev3.yaml", "--fake-sysfs",
               "--seed", str(seed), "--out", str(tmp_path / "ev3"))
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""                    # the agent's log does not leak into the CLI
    summary = json.loads((tmp_path / "ev3" / "summary.json").read_text())
    assert summary["robot"] == "ev3" and summary["success"]
    pos, head = _errors(summary["localization"])
    assert pos <= MAX_POS_CM and head <= MAX_HEAD_DEG
    end = json.loads((tmp_path / "ev3" / "trace.jsonl").read_text().splitlines()[-1])
    assert end["stats"]["fake_sysfs_errors"] == 0 and "agent_watchdog_stops" in end["stats"]
    assert (tmp_path / "ev3" / "trajectory.png").exists()


def test_the_competition_runs_through_the_brick_agent(tmp_path):
    """What the README's `istallion run missions/competition.yaml --robot
    missions/robots/ev3.yaml` does on a brick, rehearsed on the simulated tree."""
    sim = _run(COMPETITION, None, 5, FIELDS[0], tmp_path, through_tree=False)
    ev3 = _run(COMPETITION, "ev3.yaml", 5, FIELDS[0], tmp_path, through_tree=True)
    assert sim.success, sim.reason
    assert ev3.success, ev3.reason
    assert ev3.stats["fake_sysfs_errors"] == 0
    # the launcher motors went through the tree too: every ball was fired
    assert ev3.stats["shots"] == sim.stats["shots"] > 0
    assert ev3.stats["hits"] >= sim.stats["hits"] - 1


@pytest.mark.parametrize("robot, who", [("ev3-local.yaml", "EV3: "),
                                        ("ev3.yaml", "brick agent at 127.0.0.1:")])
def test_a_wrong_device_at_a_port_stops_the_start_with_one_line_naming_the_port(robot, who, tmp_path):
    run = _cli("sim", "missions/localize.yaml", "--robot", f"missions/robots/{robot}", "--fake-sysfs",
               "--set", "driver.sim_wiring={in1: colour_left}", "--out", str(tmp_path))
    # the robot does not match its config: bad input, exit 2 (the summary is still written)
    assert run.returncode == 2, run.stderr
    lines = run.stderr.splitlines()
    assert len(lines) == 1, run.stderr
    assert lines[0].startswith("istallion: " + who)
    assert lines[0].endswith("port in1: expected an ultrasonic sensor (lego-ev3-us) for ultrasonic, "
                             "found lego-ev3-color")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "FAILURE" and "port in1" in summary["reason"]
    assert summary["sim_time_s"] == 0.0        # nothing moved


def test_run_from_a_computer_without_an_agent_says_how_to_start_it(tmp_path):
    with socket.socket() as s:                 # a port where nothing listens
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    run = _cli("run", "missions/competition.yaml", "--robot", "missions/robots/ev3.yaml",
               "--set", "driver.agent_host=127.0.0.1", "--set", f"driver.agent_port={port}",
               "--out", str(tmp_path))
    assert run.returncode == 2
    assert run.stderr.splitlines() == [
        f"istallion: cannot reach the brick agent at 127.0.0.1:{port} ([Errno 111] Connection refused); "
        f"start it on the brick: python3 brick_agent.py --port {port} --watchdog 0.5"]


def _motor_dir(tree, port):
    motors = os.path.join(tree, "tacho-motor")
    for name in os.listdir(motors) if os.path.isdir(motors) else []:
        with open(os.path.join(motors, name, "address")) as f:
            if f.read().strip() == f"ev3-ports:{port}":
                return os.path.join(motors, name)
    return None


def _read_stderr_until(proc, words, timeout):
    fd, seen, deadline = proc.stderr.fileno(), b"", time.monotonic() + timeout
    while words.encode() not in seen and time.monotonic() < deadline:
        if select.select([fd], [], [], 0.1)[0]:
            seen += os.read(fd, 4096)
    return seen.decode()


def test_the_agent_stops_the_motors_when_the_executive_dies_mid_mission(tmp_path):
    """A brick agent started on its own (as on a brick) serves the tree the
    simulation builds; the executive is killed (SIGKILL: no goodbye, no stop
    request) while the wheels turn; the agent sees the connection drop and
    writes stop to every motor. Its watchdog is 30 s, so only the disconnect
    can have done it, and it is still running afterwards."""
    tree = tmp_path / "tree"
    tree.mkdir()
    agent = subprocess.Popen([sys.executable, brick_agent.__file__, "--host", "127.0.0.1", "--port", "0",
                              "--watchdog", "30", "--fake-sysfs", str(tree)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    executive = None
    try:
        assert select.select([agent.stdout], [], [], 10)[0], "agent did not start"
        port = agent.stdout.readline().decode().split(":")[1].split()[0]
        executive = subprocess.Popen(
            [ISTALLION, "sim", "missions/competition.yaml", "--robot", "missions/robots/ev3.yaml",
             "--fake-sysfs", "--seed", "3", "--out", str(tmp_path / "out"),
             "--set", "driver.sim_agent=connect", "--set", "driver.agent_host=127.0.0.1",
             "--set", f"driver.agent_port={port}", "--set", f"driver.sim_tree={tree}"],
            cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        # the executive builds the whole tree, then connects
        assert "connected" in _read_stderr_until(agent, "connected", 30)
        motor = _motor_dir(tree, "outA")
        # wait until the simulation is well under way and the left wheel is turning
        deadline, positions, running = time.monotonic() + 60, set(), False
        while time.monotonic() < deadline and executive.poll() is None:
            with open(os.path.join(motor, "state")) as f:
                running = f.read().strip() == "running"
            with open(os.path.join(motor, "position")) as f:
                positions.add(f.read().strip())
            if running and len(positions) > 100:
                break
            time.sleep(0.002)
        assert executive.poll() is None, "the mission ended before it could be interrupted"
        assert running and len(positions) > 100
        executive.send_signal(signal.SIGKILL)
        executive.wait(10)
        # a clean close or a reset (the killed side had unread replies): either way, gone
        log = _read_stderr_until(agent, "; motors stopped", 5)
        assert re.search(r"client \S+ \d+\) (disconnected|lost \(.*\)); motors stopped", log), log
        assert agent.poll() is None, "the agent keeps serving after its client is gone"
        # what the kernel takes at its next tick: stop, for every motor
        assert pending_commands(str(tree)) == {p: "stop" for p in ("outA", "outB", "outC", "outD")}
    finally:
        if executive is not None and executive.poll() is None:
            executive.kill()
            executive.wait(10)
        if executive is not None:
            executive.stderr.close()
        agent.terminate()
        agent.wait(10)
        agent.stdout.close()
        agent.stderr.close()

"""Ev3Driver against a simulated world (what `istallion sim --fake-sysfs`
does): the driver builds the fake tree itself, advance() is the kernel's tick,
and the agent connection starts brick_agent.py on loopback."""
import os
import shutil
import subprocess
import sys
import textwrap
import time

import pytest

from executive.errors import DriverError
from plugins.ev3.driver import Ev3Driver
from plugins.ev3.fakesys import pending_commands
from plugins.ev3.fake_world import FakeWorld


def _gone(pid: int, timeout: float) -> bool:
    """True once no process with this pid is left (reaped or a zombie of someone else)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with open(f"/proc/{pid}/stat") as f:
                if f.read().split(") ")[-1].startswith("Z"):
                    return True
        except FileNotFoundError:
            return True
        time.sleep(0.02)
    return False


@pytest.mark.parametrize("connection", ["local", "agent"])
def test_commands_move_the_world_through_the_tree_and_readings_come_back(connection):
    world = FakeWorld(ultrasonic_cm=73, colour={"left": 16.0, "right": 49.0})
    driver = Ev3Driver(connection=connection)
    driver.attach_simulated_world(world)
    tree = driver.sim_tree
    assert os.path.isdir(os.path.join(tree, "tacho-motor"))
    driver.start()
    try:
        frame = driver.read()
        assert frame.tacho_deg == {"left": 0, "right": 0, "m1": 0, "m2": 0}
        assert frame.ultrasonic_cm == 73.0 and frame.colour == {"left": 16.0, "right": 49.0}
        driver.command({"left": 200, "right": -100, "m1": 0, "m2": 50})
        if connection == "agent":
            driver.read()          # the agent applies the speeds at the next round trip
        for _ in range(10):        # 10 ticks of 0.05 s = 0.5 s at the commanded speeds
            driver.advance(0.05)
        assert world.speed == {"left": 200.0, "right": -100.0, "m1": 0.0, "m2": 50.0}
        frame = driver.read()
        assert frame.tacho_deg == {"left": 100, "right": -50, "m1": 0, "m2": 25}
        assert driver.stats()["fake_sysfs_errors"] == 0
    finally:
        driver.close()
    assert not os.path.exists(tree), "the temporary tree is removed at close"


def test_the_spawned_agent_is_gone_after_close_and_has_stopped_the_motors(tmp_path):
    world = FakeWorld()
    driver = Ev3Driver(connection="agent", sim_tree=str(tmp_path / "tree"))
    driver.attach_simulated_world(world)
    driver.start()
    driver.command({"left": 300, "right": 300})
    driver.read()
    driver.advance(0.02)
    assert world.speed["left"] == 300.0
    pid = driver._agent_proc.pid
    driver.close()
    assert _gone(pid, 5)
    # the tree the user named is kept; its last writes are stop for every motor
    assert set(pending_commands(str(tmp_path / "tree")).values()) == {"stop"}


def test_a_killed_simulation_leaves_no_agent_behind(tmp_path):
    """The executive dies without close(): the agent gets SIGTERM (Linux
    parent-death signal) and exits instead of listening forever."""
    script = textwrap.dedent("""
        import os, signal, sys
        sys.path.insert(0, sys.argv[1])
        from plugins.ev3.driver import Ev3Driver
        from plugins.ev3.fake_world import FakeWorld
        d = Ev3Driver(connection="agent")
        d.attach_simulated_world(FakeWorld())
        d.start()
        print(d._agent_proc.pid, os.path.dirname(d.sim_tree), flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    run = subprocess.run([sys.executable, "-c", script, repo], capture_output=True, timeout=30)
    assert run.returncode == -9, run.stderr.decode()
    pid, temp_dir = run.stdout.decode().split()
    try:
        assert _gone(int(pid), 5)
    finally:
        shutil.rmtree(temp_dir, ignore_errors=True)   # nobody was left to remove it


def test_sim_wiring_puts_another_device_at_a_port_and_the_start_check_names_it():
    driver = Ev3Driver(connection="local", sim_wiring={"in1": "colour_left", "outD": ""})
    driver.attach_simulated_world(FakeWorld())
    with pytest.raises(DriverError) as err:
        driver.start()
    driver.close()
    message = str(err.value)
    assert "port in1: expected an ultrasonic sensor (lego-ev3-us) for ultrasonic, found lego-ev3-color" in message
    assert "port outD: expected a large motor (lego-ev3-l-motor) for right, found nothing" in message


@pytest.mark.parametrize("wiring, words", [
    ({"in9": "colour_left"}, "'in9' is not a port"),
    ({"in1": "sonar"}, "'sonar' is not a device role"),
    ({"in1": "left"}, "in1: the left device is a motor"),
    ({"outB": "colour_right"}, "outB: the colour_right device is a sensor"),
])
def test_sim_wiring_is_checked_when_the_driver_is_made(wiring, words):
    with pytest.raises(DriverError, match="sim_wiring: .*" + words):
        Ev3Driver(sim_wiring=wiring)


def test_sim_tree_must_be_new_or_empty_and_fake_sysfs_is_not_taken_in_simulation(tmp_path):
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "leftover").write_text("x")
    with pytest.raises(DriverError, match="sim_tree .* must be a new or empty directory"):
        Ev3Driver(sim_tree=str(tmp_path / "old")).attach_simulated_world(FakeWorld())
    with pytest.raises(DriverError, match="sim_agent: connect needs sim_tree"):
        Ev3Driver(sim_agent="connect").attach_simulated_world(FakeWorld())
    with pytest.raises(DriverError, match="fake_sysfs names a tree of your own"):
        Ev3Driver(connection="local", fake_sysfs=str(tmp_path)).attach_simulated_world(FakeWorld())


def test_advance_does_nothing_without_a_simulated_world(tmp_path):
    Ev3Driver(connection="local").advance(0.02)   # a real brick: time just passes


def test_frame_time_is_the_simulated_world_time_when_attached():
    world = FakeWorld()
    driver = Ev3Driver(connection="local")
    driver.attach_simulated_world(world)
    driver.start()
    try:
        for _ in range(25):
            driver.advance(0.02)
        assert world.time == pytest.approx(0.5) and driver.read().t == world.time
    finally:
        driver.close()

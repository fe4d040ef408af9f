"""The brick agent on loopback: the agent runs in a subprocess (as on the
brick) on a fake tree this process keeps in step with a fake world."""
import ast
import os
import select
import signal
import socket
import struct
import subprocess
import sys
import time

import pytest

from executive.errors import DriverError
from plugins.ev3 import brick_agent
from plugins.ev3.brick_agent import LineBuffer, encode_message
from plugins.ev3.driver import Ev3Driver
from plugins.ev3.fakesys import FakeDevice, FakeSysfs, layout_for_ports
from plugins.ev3.fake_world import FakeWorld

AGENT = os.path.abspath(brick_agent.__file__)
VENV_BIN = os.path.dirname(sys.executable)


class Agent:
    def __init__(self, tmp_path, watchdog=0.3, layout=None):
        self.world = FakeWorld(ultrasonic_cm=64, colour={"left": 44.0, "right": 52.0})
        self.fake = FakeSysfs(str(tmp_path / "sys"), layout or layout_for_ports(), world=self.world)
        self.watchdog = watchdog
        self.proc = subprocess.Popen(
            [sys.executable, AGENT, "--host", "127.0.0.1", "--port", "0",
             "--watchdog", str(watchdog), "--fake-sysfs", self.fake.root],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        ready, _, _ = select.select([self.proc.stdout], [], [], 10)
        assert ready, "agent did not start"
        line = self.proc.stdout.readline().decode()
        assert line.startswith("brick agent listening on 127.0.0.1:"), line
        self.port = int(line.split(":")[1].split()[0])

    def driver(self, **settings):
        return Ev3Driver(connection="agent", agent_host="127.0.0.1", agent_port=self.port, **settings)

    def raw_client(self):
        sock = socket.create_connection(("127.0.0.1", self.port), 2)
        client = RawClient(sock)
        assert client.ask({"op": "hello"})["ok"]
        return client

    def speeds_become_zero(self, timeout):
        """Seconds until every world motor is stopped (apply takes the agent's writes)."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            self.fake.apply(self.world)
            if all(v == 0.0 for v in self.world.speed.values()):
                return time.monotonic() - t0
            time.sleep(0.005)
        return None

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(5)
        self.proc.stdout.close()
        self.proc.stderr.close()


class RawClient:
    """A client speaking the wire protocol by hand, so it can vanish rudely."""

    def __init__(self, sock):
        self.sock, self.buffer, self.seq = sock, LineBuffer(), 0

    def ask(self, message):
        self.seq += 1
        self.sock.sendall(encode_message(dict(message, seq=self.seq)))
        while True:
            data = self.sock.recv(65536)
            if not data:
                raise ConnectionError("the agent closed the connection")
            for reply in self.buffer.feed(data):
                if reply.get("seq") == self.seq:
                    return reply


@pytest.fixture
def agent(tmp_path):
    a = Agent(tmp_path)
    yield a
    a.close()


def test_driver_through_the_agent_commands_and_reads(agent):
    driver = agent.driver()
    driver.start()
    assert driver.agent_info["devices"]["ultrasonic"] == "lego-ev3-us"
    first = driver.read()
    assert first.tacho_deg == {"left": 0, "right": 0, "m1": 0, "m2": 0}
    assert first.ultrasonic_cm == pytest.approx(64.0) and first.colour == {"left": 44.0, "right": 52.0}
    driver.command({"left": 90, "right": -180})
    agent.fake.apply(agent.world)
    assert agent.world.speed["left"] == 0.0        # command() only buffers
    driver.read()                                  # the cycle's round trip carries it
    agent.fake.sync(agent.world, 2.0)
    assert agent.world.speed == {"left": 90.0, "right": -180.0, "m1": 0.0, "m2": 0.0}
    agent.world.us = 23
    agent.fake.sync(agent.world, 0.0)
    frame = driver.read()
    assert frame.tacho_deg == {"left": 180, "right": -360, "m1": 0, "m2": 0}
    assert frame.ultrasonic_cm == pytest.approx(23.0)
    driver.stop_all()
    assert agent.speeds_become_zero(1.0) is not None
    driver.close()


def test_one_round_trip_per_control_cycle(agent):
    driver = agent.driver()
    driver.start()
    trips = []
    real = driver._link.request
    driver._link.request = lambda message: trips.append(message["op"]) or real(message)
    for k in range(5):
        driver.read()
        driver.command({"left": 10.0 * k, "right": 5.0})
        driver.advance(0.02)
    assert trips == ["cycle"] * 5
    driver.close()


@pytest.mark.parametrize("rude", [False, True], ids=["fin", "reset"])
def test_motors_stop_when_the_client_disappears(tmp_path, rude):
    agent = Agent(tmp_path, watchdog=3.0)  # long watchdog: the stop must come from the disconnect
    try:
        client = agent.raw_client()
        assert client.ask({"op": "cycle", "speeds": {"left": 300, "m1": -100}})["ok"]
        agent.fake.apply(agent.world)
        assert agent.world.speed["left"] == 300.0
        if rude:
            client.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        client.sock.close()
        elapsed = agent.speeds_become_zero(agent.watchdog)
        assert elapsed is not None and elapsed < 0.5
    finally:
        agent.close()


def test_watchdog_stops_the_motors_and_the_next_request_resumes(agent):
    client = agent.raw_client()
    client.ask({"op": "cycle", "speeds": {"right": 250}})
    t_last = time.monotonic()
    agent.fake.apply(agent.world)
    assert agent.world.speed["right"] == 250.0
    elapsed = agent.speeds_become_zero(agent.watchdog + 1.0)
    assert elapsed is not None
    since_request = time.monotonic() - t_last
    assert agent.watchdog - 0.05 <= since_request <= agent.watchdog + 0.3
    reply = client.ask({"op": "cycle", "speeds": {"right": 250}})
    assert reply["ok"] and reply["watchdog_stops"] == 1
    agent.fake.apply(agent.world)
    assert agent.world.speed["right"] == 250.0


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP],
                         ids=["SIGTERM", "SIGINT", "SIGHUP"])
def test_motors_stop_when_the_agent_is_told_to_exit(agent, sig):
    client = agent.raw_client()
    client.ask({"op": "cycle", "speeds": {"left": 400, "right": 400, "m2": 200}})
    agent.fake.apply(agent.world)
    assert agent.world.speed["m2"] == 200.0
    agent.proc.send_signal(sig)
    assert agent.proc.wait(5) == 0
    agent.fake.apply(agent.world)
    assert all(v == 0.0 for v in agent.world.speed.values())


def test_wrong_device_is_reported_by_the_agent(tmp_path):
    layout = layout_for_ports()
    layout["in1"] = FakeDevice("lego-ev3-color", "colour_left")
    agent = Agent(tmp_path, layout=layout)
    try:
        driver = agent.driver()
        with pytest.raises(DriverError) as err:
            driver.start()
        assert f"brick agent at 127.0.0.1:{agent.port}: port in1: expected an ultrasonic sensor " \
               "(lego-ev3-us) for ultrasonic, found lego-ev3-color" in str(err.value)
        driver.close()
    finally:
        agent.close()


def test_bad_requests_get_errors_and_stop_the_motors(agent):
    client = agent.raw_client()
    client.ask({"op": "cycle", "speeds": {"left": 100}})
    reply = client.ask({"op": "cycle", "speeds": {"left": "fast"}})
    assert not reply["ok"] and "speed must be a number" in reply["error"]
    assert agent.speeds_become_zero(0.5) is not None
    assert "unknown op" in client.ask({"op": "dance"})["error"]


def test_an_unreachable_agent_says_how_to_start_it():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]   # nobody listens here once closed
    driver = Ev3Driver(connection="agent", agent_host="127.0.0.1", agent_port=port,
                       connect_timeout_s=1.0)
    with pytest.raises(DriverError, match="python3 brick_agent.py --port"):
        driver.start()
    driver.stop_all()  # safe without a connection


def test_agent_is_python_3_5_compatible():
    result = subprocess.run([os.path.join(VENV_BIN, "vermin"), "-t=3.5-", "--no-tips", "--violations",
                             AGENT], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_agent_imports_only_the_standard_library_and_ev3dev2():
    tree = ast.parse(open(AGENT).read())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, "the agent must not import from its package"
            names.add(node.module.split(".")[0])
    assert names - set(sys.stdlib_module_names) == {"ev3dev2"}

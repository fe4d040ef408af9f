"""The brick agent against clients that misbehave (issue 13): one that stops
reading its replies, connections that try to take the brick from a client
that is driving, a line longer than the protocol allows."""
import pathlib
import socket
import subprocess
import sys
import time

import pytest

from executive.errors import DriverError
from plugins.ev3.brick_agent import MAX_LINE_BYTES, LineBuffer, ProtocolError, encode_message
from plugins.ev3.tests.test_agent import Agent, RawClient


@pytest.fixture
def agent(tmp_path):
    a = Agent(tmp_path, watchdog=0.3)
    yield a
    a.close()


def _running(agent, motor="left"):
    agent.fake.apply(agent.world)
    return agent.world.speed[motor] != 0.0


def _connect(agent):
    return RawClient(socket.create_connection(("127.0.0.1", agent.port), 2))


def _first_line(sock, timeout=2.0):
    """The first message the agent sends on this socket, or None if it closes first."""
    sock.settimeout(timeout)
    buffer = LineBuffer()
    while True:
        try:
            data = sock.recv(65536)
        except (ConnectionResetError, socket.timeout):
            return None
        if not data:
            return None
        messages = buffer.feed(data)
        if messages:
            return messages[0]


def _closed_by_agent(sock, timeout=3.0):
    """Read what is there: True if the agent has closed the connection (EOF or reset)."""
    sock.setblocking(True)
    sock.settimeout(timeout)
    try:
        while sock.recv(1 << 20):
            pass
        return True
    except ConnectionResetError:
        return True
    except socket.timeout:
        return False


def test_a_client_that_stops_reading_cannot_keep_the_motors_running(agent):
    """It floods requests into a tiny receive buffer and never reads a reply:
    the agent must not block in a send; the motors stop within the watchdog
    time of the replies backing up, and the next client gets the brick."""
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1024)   # before connect: a tiny window
    sock.connect(("127.0.0.1", agent.port))
    flooder = RawClient(sock)
    assert flooder.ask({"op": "hello"})["ok"]
    assert flooder.ask({"op": "cycle", "speeds": {"left": 300}})["ok"]
    assert _running(agent)
    request = encode_message({"op": "cycle", "speeds": {"left": 300}}) * 200
    sock.setblocking(False)
    stalled_at = stopped_at = None
    t0 = time.monotonic()
    while time.monotonic() - t0 < 6.0 and stopped_at is None:
        try:
            sock.send(request)
        except OSError:       # would block (the agent takes no more), or the agent dropped us
            stalled_at = stalled_at or time.monotonic()
        if not _running(agent):
            stopped_at = time.monotonic()
        time.sleep(0.001)
    print("flood: backed up after", stalled_at and stalled_at - t0, "s, motors stopped after",
          stopped_at and stopped_at - t0, "s")
    assert stopped_at is not None, "the motors kept running for a client that reads no reply"
    # it drove while its replies fitted in the agent's small buffers, then for the watchdog time
    assert stopped_at - t0 <= agent.watchdog + 0.7
    time.sleep(agent.watchdog + 0.2)   # its replies have found no room for the watchdog time
    assert _closed_by_agent(sock), "a client that reads no replies is kept"
    sock.close()
    # the agent is not stuck: another client drives
    deadline = time.monotonic() + 3.0
    while True:
        client = _connect(agent)
        reply = client.ask({"op": "hello"})
        if reply.get("ok") or time.monotonic() > deadline:
            break
        client.sock.close()
        time.sleep(0.05)
    assert reply["ok"], reply
    assert client.ask({"op": "cycle", "speeds": {"right": 90}})["ok"]
    agent.fake.apply(agent.world)
    assert agent.world.speed["right"] == 90.0


def _drive_for(client, seconds, speeds):
    t0 = time.monotonic()
    while time.monotonic() - t0 < seconds:
        assert client.ask({"op": "cycle", "speeds": speeds})["ok"]
        time.sleep(0.02)


def test_a_new_client_is_refused_while_another_one_drives(agent):
    driving = agent.raw_client()
    assert driving.ask({"op": "cycle", "speeds": {"left": 200}})["ok"]
    intruders = []
    for _ in range(200):   # many connections, one of them silent for longer than the watchdog
        intruders.append(socket.create_connection(("127.0.0.1", agent.port), 2))
        assert driving.ask({"op": "cycle", "speeds": {"left": 200}})["ok"]
    refusal = _first_line(intruders[0])
    assert refusal is not None and not refusal["ok"] and "busy" in refusal["error"], refusal
    assert all(_first_line(s) is not None for s in intruders[1:])
    _drive_for(driving, agent.watchdog * 2, {"left": 200})   # a silent intruder changes nothing
    assert _running(agent)
    # through the driver: a one-line error that says who drives
    driver = agent.driver()
    with pytest.raises(DriverError, match="brick agent at 127.0.0.1:.*busy: .*is driving"):
        driver.start()
    driver.close()
    assert _running(agent) and driving.ask({"op": "cycle", "speeds": {"left": 200}})["ok"]
    for s in intruders:
        s.close()


@pytest.mark.parametrize("how", ["silent", "closed"])
def test_a_new_client_gets_in_once_the_driving_one_is_silent_or_gone(agent, how):
    driving = agent.raw_client()
    assert driving.ask({"op": "cycle", "speeds": {"left": 200}})["ok"]
    if how == "closed":
        driving.sock.close()
    else:
        time.sleep(agent.watchdog + 0.1)   # connected, but silent for the watchdog time
    driver = agent.driver()
    driver.start()
    agent.fake.apply(agent.world)
    assert agent.world.speed["left"] == 0.0   # the old client's motors stopped
    driver.command({"right": 60})
    driver.read()
    agent.fake.apply(agent.world)
    assert agent.world.speed == {"left": 0.0, "right": 60.0, "m1": 0.0, "m2": 0.0}
    driver.close()


def test_the_line_buffer_refuses_a_line_longer_than_the_limit():
    buffer = LineBuffer()
    line = b'{"op":"ping","pad":"' + b"x" * 70000 + b'"}\n'
    with pytest.raises(ProtocolError, match="longer than 65536 bytes"):
        buffer.feed(line)
    assert buffer.feed(b'{"op":"ping"}\n') == [{"op": "ping"}]   # it starts clean again
    fits = b'{"pad":"' + b"x" * (MAX_LINE_BYTES - 10) + b'"}\n'
    assert len(fits) == MAX_LINE_BYTES + 1
    assert buffer.feed(fits)[0]["pad"].startswith("x")


def test_a_line_longer_than_the_limit_is_refused_and_the_client_dropped(agent):
    client = agent.raw_client()
    assert client.ask({"op": "cycle", "speeds": {"left": 250}})["ok"]
    assert _running(agent)
    client.sock.sendall(b'{"op":"cycle","speeds":{"left":250},"pad":"' + b"x" * 70000 + b'"}\n')
    reply = _first_line(client.sock)
    assert reply is not None and not reply["ok"] and "longer than 65536 bytes" in reply["error"], reply
    assert _first_line(client.sock) is None          # then the connection is closed
    assert agent.speeds_become_zero(0.2) is not None  # and the motors stopped at once
    assert agent.raw_client().ask({"op": "ping"})["ok"]   # the next client is served


def _usage_error(*args) -> str:
    """The agent's command line, as a process (a refusal that regresses must not hang the test run),
    refusing `args`: exit 2 and its one message, not a traceback."""
    agent = pathlib.Path(__file__).resolve().parents[1] / "brick_agent.py"
    done = subprocess.run([sys.executable, str(agent), *args], capture_output=True, text=True, timeout=30)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    return done.stderr


@pytest.mark.parametrize("port", ["70000", "-1"])
def test_a_port_out_of_range_is_one_line_not_a_traceback(port, tmp_path):
    # bind() raised OverflowError: a traceback, exit 1
    assert "--port must be 0 to 65535" in _usage_error("--port", port, "--fake-sysfs", str(tmp_path))


def test_a_fake_sysfs_that_is_not_a_folder_is_one_line(tmp_path):
    missing = tmp_path / "nowhere"   # it used to start and serve no devices
    assert "--fake-sysfs {}: no such folder".format(missing) in _usage_error("--port", "0", "--fake-sysfs",
                                                                             str(missing))

"""The brick agent exits on a signal even when the handler's exception is
lost: Python drops an exception raised inside a finalizer (a __del__, or io
closing a file that is being collected, as when ev3dev2's devices are
released at a disconnect), so the agent must not rely on it alone."""
import os
import select
import socket
import subprocess
import sys
import textwrap

from plugins.ev3 import brick_agent
from plugins.ev3.brick_agent import LineBuffer, encode_message
from plugins.ev3.fakesys import FakeSysfs, layout_for_ports, pending_commands
from plugins.ev3.fake_world import FakeWorld

# The agent, with a finalizer that sends SIGTERM to the agent itself right
# after the devices are closed: the handler then runs inside __del__, and the
# _Shutdown it raises is swallowed ("Exception ignored in ...").
BOOT = textwrap.dedent("""
    import os, signal, sys
    sys.path.insert(0, sys.argv[1])
    import brick_agent

    class SignalInFinalizer:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGTERM)
            sum(range(1000))   # bytecode to run the handler in

    real_close = brick_agent.Ev3Devices.close

    def close(self):
        real_close(self)
        SignalInFinalizer()    # collected at once

    brick_agent.Ev3Devices.close = close
    sys.exit(brick_agent.main(sys.argv[2:]))
""")


def test_a_signal_whose_exception_is_lost_still_stops_the_agent(tmp_path):
    world = FakeWorld()
    fake = FakeSysfs(str(tmp_path / "sys"), layout_for_ports(), world=world)
    proc = subprocess.Popen(
        [sys.executable, "-c", BOOT, os.path.dirname(brick_agent.__file__), "--host", "127.0.0.1",
         "--port", "0", "--watchdog", "30", "--fake-sysfs", fake.root],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert select.select([proc.stdout], [], [], 10)[0], "agent did not start"
        port = int(proc.stdout.readline().decode().split(":")[1].split()[0])
        sock = socket.create_connection(("127.0.0.1", port), 5)
        buffer, replies = LineBuffer(), []
        sock.sendall(encode_message({"op": "hello", "seq": 1}) +
                     encode_message({"op": "cycle", "seq": 2, "speeds": {"left": 300}}))
        while len(replies) < 2:
            replies += buffer.feed(sock.recv(65536))
        assert all(r["ok"] for r in replies), replies
        fake.apply(world)
        assert world.speed["left"] == 300.0
        sock.close()    # the agent closes the devices: the finalizer's signal fires there
        assert proc.wait(5) == 0
        err = proc.stderr.read().decode()
        assert "Exception ignored" in err, err          # the handler's exception was lost ...
        assert "signal 15: motors stopped, exiting" in err, err   # ... the agent exited anyway
        assert set(pending_commands(fake.root).values()) == {"stop"}
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(5)
        proc.stdout.close()
        proc.stderr.close()

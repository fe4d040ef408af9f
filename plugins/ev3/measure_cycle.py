"""Cost of one control cycle of the ev3 driver on this computer.

    .venv/bin/python -m plugins.ev3.measure_cycle [-n 2000]

Local: command() + read() through ev3dev2 on a fake tree. Agent: the same
through brick_agent.py in a subprocess on loopback (one round trip). The
fake tree's own tick (FakeSysfs.sync) is timed apart: it is the kernel's
work, not the driver's. A real brick is much slower (300 MHz ARM): measure
there with the agent's own --fake-sysfs left out.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

from .driver import Ev3Driver
from .fakesys import FakeSysfs
from .tests.fake_world import FakeWorld


def _summary(samples: list[float]) -> str:
    ms = sorted(s * 1000 for s in samples)
    p95 = ms[int(0.95 * (len(ms) - 1))]
    return f"median {statistics.median(ms):.3f} ms, mean {statistics.mean(ms):.3f} ms, p95 {p95:.3f} ms"


def _cycles(driver: Ev3Driver, fake: FakeSysfs, world: FakeWorld, n: int):
    driver_s, sync_s = [], []
    for k in range(n):
        t0 = time.perf_counter()
        driver.read()
        driver.command({"left": 100 + k % 7, "right": 90 - k % 5, "m1": 0, "m2": 0})
        t1 = time.perf_counter()
        fake.sync(world, 0.02)
        sync_s.append(time.perf_counter() - t1)
        driver_s.append(t1 - t0)
    return driver_s, sync_s


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=2000)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        world = FakeWorld()
        fake = FakeSysfs(os.path.join(tmp, "local"), world=world)
        driver = Ev3Driver(connection="local", fake_sysfs=fake.root)
        driver.start()
        local, sync = _cycles(driver, fake, world, args.n)
        driver.close()
        print(f"local cycle (command + read):  {_summary(local)}")
        print(f"fake tree tick (sync):         {_summary(sync)}")

        world = FakeWorld()
        fake = FakeSysfs(os.path.join(tmp, "agent"), world=world)
        agent_py = os.path.join(os.path.dirname(os.path.abspath(__file__)), "brick_agent.py")
        proc = subprocess.Popen([sys.executable, agent_py, "--host", "127.0.0.1", "--port", "0",
                                 "--fake-sysfs", fake.root], stdout=subprocess.PIPE)
        try:
            port = int(proc.stdout.readline().decode().split(":")[1].split()[0])
            driver = Ev3Driver(connection="agent", agent_host="127.0.0.1", agent_port=port)
            driver.start()
            agent, _ = _cycles(driver, fake, world, args.n)
            driver.close()
            print(f"agent cycle (loopback round trip): {_summary(agent)}")
        finally:
            proc.terminate()
            proc.wait(5)
    return 0


if __name__ == "__main__":
    sys.exit(main())

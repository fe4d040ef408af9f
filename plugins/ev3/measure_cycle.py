"""Cost of one control cycle of the ev3 driver on this computer.

    .venv/bin/python -m plugins.ev3.measure_cycle [-n 2000]

The driver runs against a simulated world exactly as under
`istallion sim --fake-sysfs`: local calls ev3dev2 on the fake tree in this
process; agent goes through brick_agent.py, which the driver starts on
loopback. A cycle's driver cost is read() + command() (for the agent: one
round trip). The fake tree's tick (advance(): apply, step the world,
publish) is timed apart: it is the kernel's work, not the driver's. A real
brick is much slower (300 MHz ARM): measure there before choosing the
control period. benchmarks/ev3_cycle.py builds on this.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time

from .driver import Ev3Driver
from .fake_world import FakeWorld


def time_cycles(connection: str, n: int, period_s: float = 0.02) -> dict[str, list[float]]:
    """Seconds per cycle over n cycles: 'driver' = read() + command(),
    'tick' = advance(period_s). Speeds change every cycle, so every cycle
    writes to the tree."""
    driver = Ev3Driver(connection=connection)
    driver.attach_simulated_world(FakeWorld())
    driver.start()
    times: dict[str, list[float]] = {"driver": [], "tick": []}
    try:
        for k in range(n):
            t0 = time.perf_counter()
            driver.read()
            driver.command({"left": 100 + k % 7, "right": 90 - k % 5, "m1": 0, "m2": 0})
            t1 = time.perf_counter()
            driver.advance(period_s)
            t2 = time.perf_counter()
            times["driver"].append(t1 - t0)
            times["tick"].append(t2 - t1)
    finally:
        driver.close()
    return times


def summarize(samples: list[float]) -> dict[str, float]:
    """median, mean and 95th percentile, in milliseconds."""
    ms = sorted(s * 1000 for s in samples)
    return {"median_ms": statistics.median(ms), "mean_ms": statistics.mean(ms),
            "p95_ms": ms[int(0.95 * (len(ms) - 1))]}


def _line(samples: list[float]) -> str:
    s = summarize(samples)
    return f"median {s['median_ms']:.3f} ms, mean {s['mean_ms']:.3f} ms, p95 {s['p95_ms']:.3f} ms"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=2000)
    args = parser.parse_args(argv)
    local = time_cycles("local", args.n)
    print(f"local cycle (command + read):      {_line(local['driver'])}")
    print(f"fake tree tick (advance):          {_line(local['tick'])}")
    agent = time_cycles("agent", args.n)
    print(f"agent cycle (loopback round trip): {_line(agent['driver'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

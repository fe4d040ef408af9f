"""Cost of one control cycle through the EV3 driver, per connection.

    .venv/bin/python benchmarks/ev3_cycle.py [-n 3000]

Two measurements, both against the simulated sysfs tree (plugins/ev3/fakesys.py)
that `istallion sim --fake-sysfs` uses:

* the driver's part of a cycle, read() + command(), through the real ev3dev2
  classes: `local` in this process, `agent` through brick_agent.py on loopback
  (one round trip per cycle). The fake tree's tick (the simulated kernel and
  world, advance()) is shown apart; a real brick has it for free. The control
  rate a connection allows is 1000 / (driver ms per cycle).
* the whole executive cycle in missions/localize.yaml (sensors, services,
  behaviour tree, trace, motors, tree tick), wall time / cycles, for the sim
  driver, EV3 local and EV3 agent on the same seed.

Target: the agent's round trip adds under 2 ms per cycle to the local
connection here. Prints a table; the last line is one JSON object
{"local_ms", "agent_ms", "agent_added_ms", "local_max_hz", "agent_max_hz", ...}.
A real brick (300 MHz ARM, Wi-Fi) is far slower: run the agent there and
measure before choosing the control period.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)

from executive import SimulatedDriver, default_registry, load_mission, load_robot_config  # noqa: E402
from executive.runtime import Runner  # noqa: E402
from plugins.ev3.measure_cycle import summarize, time_cycles  # noqa: E402
from plugins.sim.driver import SimDriver  # noqa: E402

TARGET_ADDED_MS = 2.0
MISSION = os.path.join(REPO, "missions", "localize.yaml")
ROBOTS = os.path.join(REPO, "missions", "robots")


def mission_cycle_ms(robot: str, seed: int, folder: str) -> tuple[float, int, bool]:
    """Wall ms per control cycle of the localization mission, cycles, success."""
    registry = default_registry()
    mission = load_mission(MISSION, registry)
    config = load_robot_config(os.path.join(ROBOTS, robot), registry)
    trace = os.path.join(folder, robot + ".jsonl")
    if issubclass(config.modules["driver"].cls, SimulatedDriver):
        runner = Runner(mission, config, trace_path=trace, seed=seed, overrides={"driver": {"seed": seed}})
    else:
        runner = Runner(mission, config, trace_path=trace, seed=seed, world_driver=(SimDriver, {"seed": seed}))
    result = runner.run()
    return 1000.0 * result.wall_time_s / max(1, result.cycles), result.cycles, result.success


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=3000, help="cycles per connection")
    parser.add_argument("--seed", type=int, default=7, help="seed of the mission runs")
    args = parser.parse_args(argv)

    timed = {c: time_cycles(c, args.n) for c in ("local", "agent")}
    driver = {c: summarize(t["driver"]) for c, t in timed.items()}
    tick = summarize(timed["local"]["tick"] + timed["agent"]["tick"])
    print(f"EV3 driver, one control cycle (read + command), {args.n} cycles each, this computer")
    print(f"{'connection':<28}{'median ms':>10}{'mean ms':>10}{'p95 ms':>10}{'max rate Hz':>13}")
    for c, s in driver.items():
        print(f"{c + (' (loopback)' if c == 'agent' else ''):<28}{s['median_ms']:>10.3f}{s['mean_ms']:>10.3f}"
              f"{s['p95_ms']:>10.3f}{1000.0 / s['median_ms']:>13.0f}")
    print(f"{'fake tree tick (kernel)':<28}{tick['median_ms']:>10.3f}{tick['mean_ms']:>10.3f}"
          f"{tick['p95_ms']:>10.3f}{'':>13}")

    print(f"\nWhole executive cycle, {os.path.relpath(MISSION, REPO)}, seed {args.seed}")
    print(f"{'robot':<28}{'ms/cycle':>10}{'cycles':>10}{'success':>10}")
    whole = {}
    with tempfile.TemporaryDirectory(prefix="ev3_cycle_") as folder:
        for name, robot in (("sim driver", "sim.yaml"), ("EV3 local", "ev3-local.yaml"),
                            ("EV3 agent (loopback)", "ev3.yaml")):
            ms, cycles, ok = mission_cycle_ms(robot, args.seed, folder)
            whole[robot] = ms
            print(f"{name:<28}{ms:>10.3f}{cycles:>10}{str(ok):>10}")

    local_ms, agent_ms = driver["local"]["median_ms"], driver["agent"]["median_ms"]
    added = agent_ms - local_ms
    print(f"\nthe agent's round trip adds {added:.3f} ms per cycle (target < {TARGET_ADDED_MS:g} ms): "
          f"{'met' if added < TARGET_ADDED_MS else 'NOT met'}")
    print(json.dumps({"local_ms": round(local_ms, 4), "agent_ms": round(agent_ms, 4),
                      "agent_added_ms": round(added, 4),
                      "local_p95_ms": round(driver["local"]["p95_ms"], 4),
                      "agent_p95_ms": round(driver["agent"]["p95_ms"], 4),
                      "local_max_hz": round(1000.0 / local_ms), "agent_max_hz": round(1000.0 / agent_ms),
                      "tree_tick_ms": round(tick["median_ms"], 4),
                      "mission_ms_per_cycle": {k: round(v, 4) for k, v in whole.items()},
                      "target_added_ms": TARGET_ADDED_MS, "target_met": added < TARGET_ADDED_MS}))
    return 0


if __name__ == "__main__":
    sys.exit(main())

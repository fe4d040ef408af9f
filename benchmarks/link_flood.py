"""A flood of MAVLink messages against the link of a robot running on the wall clock.

The simulated robot of missions/robots/sim-link.yaml (ticking every 20 ms control
cycle) drives back and forth on the wall clock while another process sends its
link 1,000 messages a second: heartbeats, parameter reads, commands it does not
support, mission list requests (each answered) and random bytes.  The link reads
at most `max_messages_per_cycle` per cycle, so the ticks keep their period.
Tick times come from the run's trace (executive clock = wall clock here).

Prints a table (a quiet run first, then the flood), then one JSON line:
{"msgs_per_s", "tick_p99_ms", "period_ms"} for the flood run.
"""
from __future__ import annotations

import json
import multiprocessing
import os
import random
import socket
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

RATE = 1000            # messages per second
WARMUP_S = 1.0
FLOOD_S = 5.0
MISSION = """mission: back_and_forth
root:
  repeat:
    child:
      sequence:
        children:
          - drive: {distance_cm: 40}
          - rotate: {angle_deg: 180}
"""


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def flood(port: int, rate: int, seconds: float, start_after: float, sent) -> None:
    """Send `rate` messages a second for `seconds` (in a child process: no GIL shared)."""
    os.environ["MAVLINK20"] = "1"
    from pymavlink.dialects.v20 import common as mavlink

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    class Out:
        def write(self, buf):
            sock.sendto(buf, ("127.0.0.1", port))

    mav = mavlink.MAVLink(Out(), srcSystem=255, srcComponent=190)
    rng = random.Random(1)
    time.sleep(start_after)
    t0 = time.monotonic()
    n = 0
    while True:
        elapsed = time.monotonic() - t0
        if elapsed >= seconds:
            break
        due = int(elapsed * rate) + 1
        while n < due:
            r = rng.random()
            if r < 0.3:
                mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            elif r < 0.55:
                mav.param_request_read_send(1, 1, b"BALLS", -1)
            elif r < 0.75:
                mav.command_long_send(1, 1, mavlink.MAV_CMD_DO_SET_HOME, 0, 0, 0, 0, 0, 0, 0, 0)
            elif r < 0.9:
                mav.mission_request_list_send(1, 1, mavlink.MAV_MISSION_TYPE_MISSION)
            else:
                sock.sendto(bytes(rng.randrange(256) for _ in range(rng.randrange(8, 60))), ("127.0.0.1", port))
            n += 1
        time.sleep(0.002)
    sent.value = n / (time.monotonic() - t0)


def run(tmp: str, rate: int) -> dict:
    from executive.config import load_robot_config
    from executive.mission import load_mission
    from executive.registry import default_registry
    from executive.runtime import Runner

    registry = default_registry()
    robot_path = os.path.join(tmp, "robot.yaml")
    with open(robot_path, "w", encoding="utf-8") as fh:  # sim-link.yaml, ticking every control cycle
        fh.write(f"include: {os.path.join(ROOT, 'missions', 'robots', 'sim-link.yaml')}\n"
                 "control: {tick_hz: 50}\n")
    mission_path = os.path.join(tmp, "mission.yaml")
    with open(mission_path, "w", encoding="utf-8") as fh:
        fh.write(MISSION)
    config = load_robot_config(robot_path, registry)
    period = config.control.period_s * config.control.tick_every
    port = free_port()
    trace = os.path.join(tmp, f"trace_{rate}.jsonl")
    runner = Runner(load_mission(mission_path, registry), config, trace_path=trace, realtime=True,
                    max_time_s=WARMUP_S + FLOOD_S + 0.5,
                    overrides={"link": {"url": f"udpin:127.0.0.1:{port}", "hold_until_start": False,
                                         "allow_unsigned_fire": True}})
    sent = multiprocessing.Value("d", 0.0)
    child = None
    if rate:
        child = multiprocessing.Process(target=flood, args=(port, rate, FLOOD_S, WARMUP_S, sent), daemon=True)
        child.start()
    result = runner.run()
    if child is not None:
        child.join(5)
    with open(trace, encoding="utf-8") as fh:
        ticks = [line["t"] for line in map(json.loads, fh) if line.get("type") == "tick"]
    window = [t for t in ticks if WARMUP_S <= t <= WARMUP_S + FLOOD_S]
    gaps = sorted(b - a for a, b in zip(window, window[1:]))
    p99 = gaps[min(len(gaps) - 1, int(0.99 * len(gaps)))]
    link = runner.robot.module("link").vehicle.stats()
    return {"msgs_per_s": round(sent.value, 1), "tick_p99_ms": round(p99 * 1000, 2),
            "tick_p50_ms": round(gaps[len(gaps) // 2] * 1000, 2),
            "tick_max_ms": round(gaps[-1] * 1000, 2), "period_ms": round(period * 1000, 2),
            "overruns": result.overruns, "ticks": len(window), "messages_in": link["messages_in"],
            "bad_data": link["bad_data"], "capped_cycles": link["service_capped"]}


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        quiet = run(tmp, 0)
        loud = run(tmp, RATE)
    print(f"{'run':<10}{'msgs/s':>9}{'ticks':>7}{'p50 gap ms':>12}{'p99 gap ms':>12}{'max gap ms':>12}"
          f"{'period ms':>11}{'overruns':>10}{'read':>8}{'capped':>8}")
    for name, r in (("quiet", quiet), ("flood", loud)):
        print(f"{name:<10}{r['msgs_per_s']:>9.0f}{r['ticks']:>7}{r['tick_p50_ms']:>12.2f}{r['tick_p99_ms']:>12.2f}"
              f"{r['tick_max_ms']:>12.2f}"
              f"{r['period_ms']:>11.1f}{r['overruns']:>10}{r['messages_in']:>8}{r['capped_cycles']:>8}")
    ok = loud["tick_p99_ms"] < 2 * loud["period_ms"]
    print(f"flood: 99 % of tick intervals within {loud['tick_p99_ms']:.2f} ms for a {loud['period_ms']:.0f} ms "
          f"period ({'ok' if ok else 'LATE'}: no tick delayed by a whole period)")
    print(json.dumps({"msgs_per_s": loud["msgs_per_s"], "tick_p99_ms": loud["tick_p99_ms"],
                      "period_ms": loud["period_ms"]}))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

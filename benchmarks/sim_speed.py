"""Simulator speed: 300 s of driving on the default field, in full and physics alone.

Full run: the whole control loop (pymunk physics, ultrasonic and colour
sensors, odometer, a small tree at 25 Hz, the trace written to disk).
Physics alone: a fresh World with the same seed, replaying the motor commands
the full run applied (recorded in a separate, untimed run of the same
deterministic mission), stepping only the physics. Prints a table, then
{"full_s", "physics_s", "rtf", "ratio_to_physics"}.
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

from executive.config import robot_config_from_dict  # noqa: E402
from executive.mission import load_mission  # noqa: E402
from executive.registry import default_registry  # noqa: E402
from executive.runtime import Runner  # noqa: E402

SIM_SECONDS = 300.0
MISSION = """\
mission: sim-speed
root:
  repeat:
    count: -1
    child:
      sequence:
        children:
          - drive: {distance_cm: 40}
          - rotate: {angle_deg: 90}
          - drive: {distance_cm: -20}
          - rotate: {angle_deg: -45}
"""


def _runner(tmp: str) -> Runner:
    reg = default_registry()
    path = os.path.join(tmp, "speed.yaml")
    with open(path, "w") as fh:
        fh.write(MISSION)
    mission = load_mission(path, reg)
    cfg = robot_config_from_dict({"robot": "bench", "control": {"period_s": 0.02, "tick_hz": 25},
                                  "modules": {"driver": {"use": "sim", "seed": 7},
                                              "odometer": {"use": "midpoint"}}}, reg)
    return Runner(mission, cfg, trace_path=os.path.join(tmp, "trace.jsonl"), max_time_s=SIM_SECONDS)


def full_run(tmp: str):
    """The timed run, uninstrumented."""
    runner = _runner(tmp)
    t0 = time.perf_counter()
    result = runner.run()
    return result, time.perf_counter() - t0, runner


def recorded_commands(tmp: str) -> tuple[list, Runner]:
    """The same (deterministic) run again, recording the motor commands in force
    at every physics step, to replay them on the physics alone."""
    applied, current = [], {}
    import plugins.sim.driver as simdriver

    original_command, original_advance = simdriver.SimDriver.command, simdriver.SimDriver.advance

    def recording_command(self, speeds):
        current.update(speeds)
        original_command(self, speeds)

    def recording_advance(self, dt):
        applied.append(dict(current))
        original_advance(self, dt)

    simdriver.SimDriver.command, simdriver.SimDriver.advance = recording_command, recording_advance
    try:
        runner = _runner(tmp)
        runner.run()
    finally:
        simdriver.SimDriver.command, simdriver.SimDriver.advance = original_command, original_advance
    return applied, runner


def physics_only(runner, applied) -> float:
    from plugins.sim.world import World

    drv = runner.robot.driver
    world = World(drv.field, drv.geometry, drv.model(), seed=drv.settings["seed"])
    t0 = time.perf_counter()
    last: dict = {}
    for speeds in applied:
        for motor, dps in speeds.items():
            if last.get(motor) != dps:
                world.set_motor_speed(motor, dps)
        last = speeds
        world.step(0.02)
    return time.perf_counter() - t0


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        applied, rec_runner = recorded_commands(tmp)
    fulls, physics = [], []
    for _ in range(5):  # the least disturbed of five runs, for each side alike
        with tempfile.TemporaryDirectory() as tmp:
            result, full_s, runner = full_run(tmp)
        fulls.append(full_s)
        physics.append(physics_only(rec_runner, applied))
    assert result.cycles == len(applied), (result.cycles, len(applied))
    full_s, phys_s, cycles = min(fulls), min(physics), len(applied)
    rtf = result.sim_time_s / full_s
    print(f"{'run':<34}{'wall (s)':>10}{'per cycle (us)':>16}")
    print(f"{'full (physics+sensors+tree+trace)':<34}{full_s:>10.3f}{full_s / cycles * 1e6:>16.1f}")
    print(f"{'physics alone, same steps':<34}{phys_s:>10.3f}{phys_s / cycles * 1e6:>16.1f}")
    print(f"simulated {result.sim_time_s:.1f} s in {cycles} cycles of 20 ms; {result.ticks} ticks; "
          f"real-time factor {rtf:.0f}x (target >= 300); full/physics {full_s / phys_s:.2f} (target <= 5)")
    print(json.dumps({"full_s": round(full_s, 4), "physics_s": round(phys_s, 4), "rtf": round(rtf, 1),
                      "ratio_to_physics": round(full_s / phys_s, 3)}))


if __name__ == "__main__":
    main()

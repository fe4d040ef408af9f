"""Simulator speed on the competition mission: the full loop, the physics alone, and where the time goes.

Full run: `istallion sim missions/competition.yaml` as a user runs it (the shipped
default field and robot config, missions/robots/sim.yaml), for several seeds:
pymunk physics, the ultrasonic and colour sensors, the services (filters,
odometer, corrector), the tree at 25 Hz and the trace written to disk.
Physics alone: a fresh World with the same field, model and seed replaying the
motor commands the full run applied at every control cycle (recorded in a
separate run of the same deterministic mission), stepping only the physics; its
final true pose must be the full run's.
Breakdown: one more run with a timer round every part of a cycle (physics, each
sensor, each service, the tree, the trace), in µs per control cycle; the timers
cost a little, so the parts add up to a bit more than the uninstrumented run.
Floor of the two libraries a run cannot do without, per control cycle. Chipmunk:
bare raw steps (the cpSpaceStep call the World makes) of the same field, times
the number of sub-steps the replay sent to Chipmunk (a still robot skips them).
py_trees: the competition tree ticked with every leaf replaced by a no-op that
returns RUNNING, alone and with the engine's coverage count as a run does: what
the tree's own machinery costs before any behaviour does work. 1,000x real time
leaves 20 us for a whole 20 ms cycle; these lines show how much of it the two take.
Second row: the old drive/rotate toy (300 s), for comparison with earlier figures.

Prints tables, then one JSON line {"rtf", "ratio_to_physics", "full_s", "physics_s",
"sim_s", "cycles", "breakdown_us", "tree_floor_us", "tree_floor_counted_us", "chipmunk_floor_us",
"toy_rtf", "toy_ratio_to_physics"}.
Usage: python benchmarks/sim_speed.py [--seeds 1,2,3] [--repeat 3] [--no-toy]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from contextlib import contextmanager

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

from executive.config import load_robot_config, robot_config_from_dict  # noqa: E402
from executive.mission import load_mission  # noqa: E402
from executive.registry import default_registry  # noqa: E402
from executive.runtime import Runner  # noqa: E402
import executive.runtime as runtime  # noqa: E402
import py_trees  # noqa: E402

COMPETITION = os.path.join(ROOT, "missions", "competition.yaml")
ROBOT = os.path.join(ROOT, "missions", "robots", "sim.yaml")
PERIOD_S = 0.02
TOY_SECONDS = 300.0
TOY = """\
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


def competition_runner(tmp: str, seed: int) -> Runner:
    reg = default_registry()
    mission = load_mission(COMPETITION, reg)
    config = load_robot_config(ROBOT, reg)
    return Runner(mission, config, trace_path=os.path.join(tmp, "trace.jsonl"),
                  overrides={"driver": {"seed": seed}}, seed=seed)


def toy_runner(tmp: str, seed: int) -> Runner:
    reg = default_registry()
    path = os.path.join(tmp, "speed.yaml")
    with open(path, "w") as fh:
        fh.write(TOY)
    mission = load_mission(path, reg)
    cfg = robot_config_from_dict({"robot": "bench", "control": {"period_s": PERIOD_S, "tick_hz": 25},
                                  "modules": {"driver": {"use": "sim", "seed": seed},
                                              "odometer": {"use": "midpoint"}}}, reg)
    return Runner(mission, cfg, trace_path=os.path.join(tmp, "trace.jsonl"), max_time_s=TOY_SECONDS)


@contextmanager
def patched(cls, name: str, wrapper):
    original = getattr(cls, name)
    setattr(cls, name, wrapper(original))
    try:
        yield original
    finally:
        setattr(cls, name, original)


def recorded_commands(make, seed: int):
    """The run once more, recording the motor commands in force at every advance()."""
    import plugins.sim.driver as simdriver

    applied, current = [], {}

    def rec_command(original):
        def command(self, speeds):
            current.update(speeds)
            original(self, speeds)
        return command

    def rec_advance(original):
        def advance(self, dt):
            applied.append(dict(current))
            original(self, dt)
        return advance

    with tempfile.TemporaryDirectory() as tmp:
        with patched(simdriver.SimDriver, "command", rec_command), \
                patched(simdriver.SimDriver, "advance", rec_advance):
            runner = make(tmp, seed)
            result = runner.run()
    return applied, runner, result


def physics_only(runner, applied) -> tuple[float, object]:
    """Replay the commands on a fresh World: only set_motor_speed and step. (seconds, final true pose)"""
    world = fresh_world(runner)
    t0 = time.perf_counter()
    replay(world, applied)
    return time.perf_counter() - t0, world.true_pose()


def fresh_world(runner):
    """A new World of the runner's field, geometry, model and seed."""
    from plugins.sim.world import World

    drv = runner.robot.driver
    return World(drv.field, drv.geometry, drv.model(), seed=drv.settings["seed"])


def replay(world, applied) -> None:
    """Set each cycle's motor speeds that changed and step the world one cycle."""
    last: dict = {}
    for speeds in applied:
        for motor, dps in speeds.items():
            if last.get(motor) != dps:
                world.set_motor_speed(motor, dps)
        last = speeds
        world.step(PERIOD_S)


def physics_floor(runner, applied, calls: int = 20000) -> float:
    """Seconds that Chipmunk's own step (the raw cpSpaceStep the World calls) takes for as many
    sub-steps as the replay of `applied` stepped: bare steps of a fresh World of the same field,
    its robot creeping in free space (the least of 3), times that count."""
    world = fresh_world(runner)
    *_, step = world._drive_calls
    stepped = [0]

    def counted(h):
        stepped[0] += 1
        step(h)
    world._drive_calls = (*world._drive_calls[:-1], counted)
    replay(world, applied)   # counting the sub-steps that reach Chipmunk
    bare = fresh_world(runner)
    *_, set_left, set_right, bare_step = bare._drive_calls
    h = bare._h
    best = math.inf
    for _ in range(3):
        set_left((0.01, 0.0))   # 0.01 cm/s: 2 mm a round, no contact
        set_right((0.01, 0.0))
        t0 = time.perf_counter()
        for _ in range(calls):
            bare_step(h)
        best = min(best, time.perf_counter() - t0)
    return best / calls * stepped[0]


def timed_run(make, seed: int):
    with tempfile.TemporaryDirectory() as tmp:
        runner = make(tmp, seed)
        t0 = time.perf_counter()
        result = runner.run()
        return result, time.perf_counter() - t0


class Timers:
    """Seconds spent in each named part, accumulated by wrappers."""

    def __init__(self):
        self.total: dict[str, float] = {}

    def wrap(self, name: str, fn):
        total, clock = self.total, time.perf_counter
        total.setdefault(name, 0.0)

        def timed(*args, **kwargs):
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                total[name] += clock() - t0
        return timed


def breakdown(make, seed: int, repeat: int) -> dict:
    """µs per control cycle in each part of the loop: the least of `repeat` instrumented runs, part by part."""
    runs = [_breakdown_once(make, seed) for _ in range(repeat)]
    return {k: min(r[k] for r in runs) for k in runs[0]}


def _breakdown_once(make, seed: int) -> dict:
    """µs per control cycle in each part of the loop, from one instrumented run."""
    import plugins.sim.driver as simdriver
    import plugins.sim.world as simworld

    timers = Timers()
    W, D, R = simworld.World, simdriver.SimDriver, runtime.Runner
    original_schedule = runtime.service_schedule

    def schedule(robot, config):
        by_update = {m.update: m.ROLE for m in robot.modules.values() if m.SERVICE}
        return [(timers.wrap(f"service {by_update.get(u, '?')}", u), n) for u, n in original_schedule(robot, config)]

    parts = [(W, "step", "physics (World.step)"), (W, "ultrasonic_cm", "sensor ultrasonic"),
             (W, "colours", "sensor colour"), (W, "tacho_counts", "sensor tacho"), (D, "read", "read"),
             (D, "command", "motor commands"), (R, "_tick", "tick"), (runtime.Recorder, "tick", "trace"),
             (D, "drain_events", "events"), (R, "_cycle", "cycle")]
    original_start = R._start

    def start(self):  # each leaf's update() timed by its behaviour type (on the instance: ticks call it)
        original_start(self)
        for node in self.root.iterate():
            if not node.children and type(node).update is not py_trees.behaviour.Behaviour.update:
                node.update = timers.wrap(f"behaviour {type(node).__name__}", node.update)

    stack = []
    try:
        R._start = start
        for cls, name, label in parts:
            cm = patched(cls, name, lambda fn, label=label: timers.wrap(label, fn))
            cm.__enter__()
            stack.append(cm)
        runtime.service_schedule = schedule
        result, _ = timed_run(make, seed)
    finally:
        runtime.service_schedule = original_schedule
        R._start = original_start
        for cm in reversed(stack):
            cm.__exit__(None, None, None)
    t = timers.total
    own = {
        "physics": t["physics (World.step)"],
        "sensor ultrasonic": t["sensor ultrasonic"],
        "sensor colour": t["sensor colour"],
        "sensor tacho": t["sensor tacho"],
        "sensor frame (rest of read)": t["read"] - t["sensor ultrasonic"] - t["sensor colour"] - t["sensor tacho"],
        **{k: v for k, v in t.items() if k.startswith("service ")},
        **{k: v for k, v in t.items() if k.startswith("behaviour ")},
        "tree (py_trees, composites, decorators)": t["tick"] - t["trace"] - sum(
            v for k, v in t.items() if k.startswith("behaviour ")),
        "trace (recorder)": t["trace"] - t["events"],
        "driver events": t["events"],
        "motor commands": t["motor commands"],
    }
    own["loop (the rest of _cycle)"] = t["cycle"] - sum(own.values())
    return {k: v / result.cycles * 1e6 for k, v in own.items()}


def tree_floor(make, seed: int, ticks: int = 20000) -> tuple[float, float]:
    """us per control cycle that py_trees' tick of the mission's tree costs with no-op leaves (the least of 3):
    (py_trees alone, with the engine's coverage count as a run does)."""
    with tempfile.TemporaryDirectory() as tmp:
        runner = make(tmp, seed)
        runner._build()
        runner._start()   # the decorators take their clock in setup()
        root, count = runner.root, runner.coverage.count
        for node in root.iterate():
            if not node.children:   # a leaf that does nothing and keeps running
                node.update = lambda: py_trees.common.Status.RUNNING
                node.initialise = node.terminate = lambda *a: None
        alone = counted = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            for _ in range(ticks):
                for _node in root.tick():
                    pass
            t1 = time.perf_counter()
            for _ in range(ticks):   # as the engine's loop counts coverage (runtime._tick_tree)
                count(root.tick())
            alone, counted = min(alone, t1 - t0), min(counted, time.perf_counter() - t1)
        runner._shutdown()
        runner._close()
    per_cycle = 1e6 / ticks / runner.config.control.tick_every
    return alone * per_cycle, counted * per_cycle


def measure(make, seeds, repeat: int) -> dict:
    """Full and physics-only seconds (the least disturbed of `repeat` runs each, per seed), summed."""
    full_s = phys_s = sim_s = chipmunk_s = 0.0
    cycles = ticks = 0
    for seed in seeds:
        applied, rec_runner, _ = recorded_commands(make, seed)
        fulls, physics = [], []
        for _ in range(repeat):  # interleaved, so a load change hits both sides alike
            result, wall = timed_run(make, seed)
            fulls.append(wall)
            p, pose = physics_only(rec_runner, applied)
            physics.append(p)
        assert result.cycles == len(applied), (result.cycles, len(applied))
        truth = rec_runner.robot.driver.true_pose()
        assert pose == truth, f"the physics-only replay ended at {pose}, the full run at {truth}"
        full_s, phys_s = full_s + min(fulls), phys_s + min(physics)
        chipmunk_s += physics_floor(rec_runner, applied)
        sim_s, cycles, ticks = sim_s + result.sim_time_s, cycles + result.cycles, ticks + result.ticks
    return {"full_s": full_s, "physics_s": phys_s, "sim_s": sim_s, "cycles": cycles, "ticks": ticks,
            "rtf": sim_s / full_s, "ratio": full_s / phys_s, "chipmunk_us": chipmunk_s / cycles * 1e6}


def _seeds(text: str) -> list[int]:
    try:
        seeds = [int(s) for s in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"seeds are whole numbers separated by commas, got '{text}'") from None
    return seeds


def _positive(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"a whole number >= 1, got '{text}'")
    return int(text)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=_seeds, default=[1, 2, 3], help="competition seeds, e.g. 1,2,3 "
                    "(the default field, random start)")
    ap.add_argument("--repeat", type=_positive, default=3, help="runs per seed; the fastest counts")
    ap.add_argument("--no-toy", action="store_true", help="skip the drive/rotate toy row")
    a = ap.parse_args()
    seeds = a.seeds

    comp = measure(competition_runner, seeds, a.repeat)
    toy = None if a.no_toy else measure(toy_runner, [7], a.repeat)
    parts = breakdown(competition_runner, seeds[0], a.repeat)
    tree_alone_us, tree_counted_us = tree_floor(competition_runner, seeds[0])

    print(f"{'run':<44}{'sim (s)':>9}{'wall (s)':>10}{'us/cycle':>10}{'RTF':>8}{'/physics':>10}")
    rows = [(f"competition, seeds {','.join(map(str, seeds))}: full loop", comp, comp["full_s"]),
            ("competition: physics alone, same steps", comp, comp["physics_s"])]
    if toy:
        rows += [("toy drive/rotate 300 s: full loop", toy, toy["full_s"]),
                 ("toy: physics alone, same steps", toy, toy["physics_s"])]
    for label, m, wall in rows:
        print(f"{label:<44}{m['sim_s']:>9.1f}{wall:>10.3f}{wall / m['cycles'] * 1e6:>10.1f}"
              f"{m['sim_s'] / wall:>8.0f}{wall / m['physics_s']:>10.2f}")
    print(f"\nper control cycle (competition seed {seeds[0]}, instrumented runs, each part's least of {a.repeat}; "
          f"{PERIOD_S * 1000:.0f} ms cycles, tree every other cycle; 'scaled': the share of the full loop's "
          f"{comp['full_s'] / comp['cycles'] * 1e6:.1f} us/cycle)")
    print(f"{'part':<40}{'us/cycle':>10}{'share':>8}{'scaled':>9}")
    total = sum(parts.values())
    full_us = comp["full_s"] / comp["cycles"] * 1e6
    for k, v in parts.items():
        print(f"{k:<40}{v:>10.2f}{v / total:>8.1%}{v / total * full_us:>9.2f}")
    print(f"{'sum':<40}{total:>10.2f}")
    budget_us, chipmunk_us = PERIOD_S / 1000 * 1e6, comp["chipmunk_us"]
    print(f"\nfloor of the two libraries, per {PERIOD_S * 1000:.0f} ms cycle (1000x real time leaves "
          f"{budget_us:.0f} us for the whole cycle):")
    print(f"  Chipmunk's own step (raw cpSpaceStep), for the sub-steps the runs took  {chipmunk_us:6.2f} us")
    print(f"  py_trees' tick of this tree, every leaf a no-op                        {tree_alone_us:6.2f} us "
          f"({tree_counted_us:.2f} with the engine's coverage count)")
    print(f"  together {chipmunk_us + tree_alone_us:.2f} us: {budget_us - chipmunk_us - tree_alone_us:.2f} us "
          f"left for the sensors, services, behaviours, motor commands and the trace")
    replay_us = comp["physics_s"] / comp["cycles"] * 1e6
    print(f"  (the physics-only replay takes {replay_us:.2f} us: {replay_us - chipmunk_us:.2f} us of it is the "
          f"World's own Python round Chipmunk: motor ramps, slip, wheel kinematics)")
    print(f"\ncompetition: real-time factor {comp['rtf']:.0f}x (target >= 1000), "
          f"full/physics {comp['ratio']:.2f} (target <= 2.5)")
    out = {"rtf": round(comp["rtf"], 1), "ratio_to_physics": round(comp["ratio"], 3),
           "full_s": round(comp["full_s"], 4), "physics_s": round(comp["physics_s"], 4),
           "sim_s": round(comp["sim_s"], 2), "cycles": comp["cycles"],
           "breakdown_us": {k: round(v, 2) for k, v in parts.items()}, "tree_floor_us": round(tree_alone_us, 2),
           "tree_floor_counted_us": round(tree_counted_us, 2), "chipmunk_floor_us": round(chipmunk_us, 2)}
    if toy:
        out.update(toy_rtf=round(toy["rtf"], 1), toy_ratio_to_physics=round(toy["ratio"], 3))
    print(json.dumps(out))


if __name__ == "__main__":
    main()

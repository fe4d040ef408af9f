"""`istallion sim` and `run`: one mission on a simulated or real robot."""
from __future__ import annotations

import json
import os
import sys

from .cli_files import check_file
from .config import load_robot_config
from .errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, IStallionError, SourceErrors
from .geometry import pose_error
from .mission import load_mission
from .ports import PortError, did_you_mean
from .roles import SimulatedDriver
from .yamlsrc import Where, load_text, plain

DEFAULT_ROBOT = os.path.join("missions", "robots", "sim.yaml")
# a checkout's missions/ folder, for running from anywhere
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def default_robot() -> str:
    here = DEFAULT_ROBOT
    return here if os.path.exists(here) else os.path.join(REPO, DEFAULT_ROBOT)


def _load_run_inputs(args, registry, need_sim: bool):
    """Everything a run needs from the command line, checked before anything moves:
    (mission, config, overrides by role, initial blackboard values, extra Runner arguments)."""
    from .instructions import load_instructions

    robot_path = args.robot or default_robot()
    config = load_robot_config(robot_path, registry)
    instructions = load_instructions(args.instructions) if getattr(args, "instructions", None) else None
    mission = load_mission(args.mission, registry)
    missing = sorted(r for r in mission.requires if r not in config.modules)
    if missing:
        raise SourceErrors([Where(robot_path).error(
            f"mission '{mission.name}' needs modules this robot config lacks: {', '.join(missing)}")])
    extra: dict = {}
    overrides: dict = {}
    world_driver = _world_driver(args, registry, config, robot_path, need_sim)
    _driver_options(args, registry, config, world_driver, overrides)
    if world_driver:
        extra["world_driver"] = tuple(world_driver)
    for item in getattr(args, "set", None) or []:
        role, key, value = _parse_set(item, config)
        overrides.setdefault(role, {})[key] = value
    config = _link_options(args, registry, config, overrides, need_sim, instructions is not None)
    initial = {}
    if instructions is not None:
        # checked against the mission either way; with a link they travel over it
        as_blackboard = instructions.blackboard(mission, args.instructions)
        if "link" in config.modules:
            extra["instructions"] = instructions
        else:
            initial = as_blackboard
    return mission, config, overrides, initial, extra


def _world_driver(args, registry, config, robot_path: str, need_sim: bool) -> list | None:
    """[simulator class, settings] when the config's hardware driver runs on a simulated
    world (--fake-sysfs); None otherwise. Refuses a run that cannot be simulated."""
    driver = config.modules["driver"]
    fake_sysfs = getattr(args, "fake_sysfs", False)
    if need_sim and not issubclass(driver.cls, SimulatedDriver) and not fake_sysfs:
        raise SourceErrors([Where(robot_path).error(
            f"'istallion sim' needs a simulated driver; this config uses '{driver.use}' "
            f"(add --fake-sysfs for an EV3 config, or use 'istallion run')")])
    if not fake_sysfs:
        return None
    sims = {n: c for n, c in registry.modules["driver"].items() if issubclass(c, SimulatedDriver)}
    if not sims:
        raise IStallionError("--fake-sysfs needs a simulator driver plugin (none is installed)")
    if issubclass(driver.cls, SimulatedDriver):
        raise IStallionError(f"--fake-sysfs: '{robot_path}' already uses a simulated driver "
                             f"('{driver.use}'); give an EV3 config, e.g. missions/robots/ev3.yaml")
    sim_cls = sims["sim"] if "sim" in sims else sims[sorted(sims)[0]]
    return [sim_cls, {}]


def _driver_options(args, registry, config, world_driver, overrides: dict) -> None:
    """--seed, --field and --view: settings of the (simulating) driver."""
    target = world_driver[0] if world_driver else config.modules["driver"].cls
    settings = {p.name for p in target.SETTINGS}
    if getattr(args, "view", False):
        args.view_flag = True
    for opt, key in (("seed", "seed"), ("field", "field"), ("view_flag", "view")):
        value = getattr(args, opt, None)
        if value is None:
            continue
        if key not in settings:
            raise IStallionError(f"--{opt.replace('_flag', '')}: the '{target.NAME}' driver has no "
                                 f"'{key}' setting")
        if key == "field":
            errors = check_file(value, registry)
            if errors:
                raise SourceErrors(errors)
        if world_driver:
            world_driver[1][key] = value
        else:
            overrides.setdefault("driver", {})[key] = value


def _link_options(args, registry, config, overrides: dict, need_sim: bool, has_instructions: bool):
    """--link and --allow-unsigned-fire; returns the config, with a link module added when asked."""
    link_url = getattr(args, "link", None)
    if has_instructions and not link_url and "link" not in config.modules \
            and registry.modules.get("link") and need_sim and not getattr(args, "no_link", False):
        # the embedded default: the instructions travel over a real link on loopback,
        # sent by an in-process ground station
        link_url = "udpin:127.0.0.1:0"
    if link_url:
        if "link" not in config.modules:
            impls = registry.modules.get("link", {})
            if not impls:
                raise IStallionError("--link: no link implementation is installed")
            config = config.with_module("link", impls[sorted(impls)[0]])
        overrides.setdefault("link", {})["url"] = link_url
    if getattr(args, "allow_unsigned_fire", False):
        if "link" not in config.modules:
            raise IStallionError("--allow-unsigned-fire: the robot config has no link")
        if any(p.name == "allow_unsigned_fire" for p in config.modules["link"].cls.SETTINGS):
            overrides.setdefault("link", {})["allow_unsigned_fire"] = True
    return config


def _parse_set(item: str, config):
    """--set ROLE.KEY=VALUE: one module setting for this run (VALUE is YAML)."""
    if "=" not in item or "." not in item.split("=", 1)[0]:
        raise IStallionError(f"--set {item}: write ROLE.SETTING=VALUE, e.g. --set driver.slip_sigma=0.01")
    lhs, raw = item.split("=", 1)
    role, key = lhs.split(".", 1)
    if role not in config.modules:
        raise IStallionError(f"--set {item}: the robot config has no '{role}' module")
    ports = {p.name: p for p in config.modules[role].cls.SETTINGS}
    if key not in ports:
        raise IStallionError(f"--set {item}: {role} '{config.modules[role].use}' has no setting '{key}'"
                             f"{did_you_mean(key, ports)}")
    try:
        return role, key, ports[key].coerce(plain(load_text(raw, "--set")))
    except PortError as exc:
        raise IStallionError(f"--set {item}: {exc}") from None


def _summary(mission_path, mission, result, seed, config) -> dict:
    s = {
        "mission": mission.name, "mission_file": mission_path, "robot": config.name, "seed": seed,
        "status": result.status, "success": result.success, "reason": result.reason,
        "sim_time_s": result.sim_time_s, "wall_time_s": round(result.wall_time_s, 3),
        "ticks": result.ticks, "started": result.started,
        "pose_true": result.pose_true, "pose_est": result.pose_est,
        "shots": result.stats.get("shots", 0), "hits": result.stats.get("hits", 0),
        "collisions": result.stats.get("collisions", 0),
    }
    err = pose_error(result.pose_true, result.pose_est)
    if err:
        s["error"] = {"position_cm": err[0], "heading_deg": err[1]}
    if result.localization:
        s["localization"] = result.localization
    if result.errors:
        s["errors"] = result.errors
    if result.overruns:
        s["overruns"] = result.overruns
    return s


def run_mission(args, registry, simulate: bool) -> int:
    from .runtime import Runner

    mission, config, overrides, initial, extra = _load_run_inputs(args, registry, need_sim=simulate)
    seed = getattr(args, "seed", None)
    if seed is None and "seed" in config.modules["driver"].settings:
        seed = config.modules["driver"].settings["seed"]
    out = args.out or os.path.join("out", os.path.splitext(os.path.basename(args.mission))[0])
    os.makedirs(out, exist_ok=True)
    runner = Runner(mission, config, trace_path=os.path.join(out, "trace.jsonl"), initial=initial,
                    overrides=overrides, realtime=not simulate or getattr(args, "realtime", False),
                    seed=seed, max_time_s=getattr(args, "max_time", None),
                    instructions=extra.get("instructions"), world_driver=extra.get("world_driver"))
    result = runner.run()
    summary = _summary(args.mission, mission, result, seed, config)
    with open(os.path.join(out, "summary.json"), "w", encoding="utf-8") as fh:
        json.dump(summary, fh, indent=2, sort_keys=True)
        fh.write("\n")
    outputs = ["summary.json", "trace.jsonl"]
    simulator = runner.robot.simulator if runner.robot is not None else None
    if simulator is not None:  # a simulator's own outputs (the trajectory picture)
        try:
            result.history["title"] = f"{mission.name} · seed {seed} · {result.status}"
            outputs += [os.path.basename(p) for p in simulator.write_outputs(out, result.history)]
        except Exception as exc:  # a picture must never cost the recorded run
            print(f"istallion: could not draw the trajectory: {exc}", file=sys.stderr)
    line = f"{mission.name}: {result.status} ({result.reason}) in {result.sim_time_s:.1f} s"
    if "error" in summary and result.ticks:
        line += (f"; final error {summary['error']['position_cm']:.2f} cm, "
                 f"{summary['error']['heading_deg']:.2f}°")
    print(line)
    print(f"wrote {', '.join(os.path.join(out, o) for o in outputs)}")
    if result.errors:
        for e in result.errors:
            print(f"istallion: {e}", file=sys.stderr)
    if not result.started:
        return EXIT_BAD_INPUT
    return EXIT_OK if result.success else EXIT_FAILED


def cmd_sim(args, registry) -> int:
    return run_mission(args, registry, simulate=True)


def cmd_run(args, registry) -> int:
    return run_mission(args, registry, simulate=False)



def _run_options(sp, sim: bool) -> None:
    """The options `sim` and `run` share (and those only a simulation takes)."""
    sp.add_argument("mission")
    sp.add_argument("--robot", help=f"robot config (default {DEFAULT_ROBOT})")
    sp.add_argument("--out", help="output folder (default out/MISSION)")
    sp.add_argument("--instructions", help="instructions file (parameters, waypoints)")
    sp.add_argument("--max-time", type=float, dest="max_time", help="fail after this many seconds")
    sp.add_argument("--link", help="vehicle-side MAVLink URL; wait for a ground station")
    sp.add_argument("--no-link", action="store_true", dest="no_link",
                    help="with --instructions: put them straight on the blackboard instead of sending "
                         "them over a loopback link")
    sp.add_argument("--set", action="append", metavar="ROLE.KEY=VALUE",
                    help="override one module setting, e.g. --set driver.slip_sigma=0")
    if sim:
        sp.add_argument("--field", help="field file")
        sp.add_argument("--seed", type=int)
        sp.add_argument("--realtime", action="store_true", help="pace the clock to wall time")
        sp.add_argument("--view", action="store_true", help="open a live window")
        sp.add_argument("--fake-sysfs", action="store_true", dest="fake_sysfs",
                        help="run an EV3 config through its driver against a simulated sysfs")



"""The `istallion` command line (README: "The command line")."""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

from .config import load_robot_config
from .errors import IStallionError, SourceError, SourceErrors
from .geometry import pose_error
from .includes import resolve_include
from .mission import load_mission
from .registry import default_registry
from .roles import SimulatedDriver
from .ports import PortError, did_you_mean
from .yamlsrc import Where, load_file, load_text, plain

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
DEFAULT_ROBOT = os.path.join("missions", "robots", "sim.yaml")
# a checkout's missions/ folder, for running from anywhere
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def default_robot() -> str:
    here = DEFAULT_ROBOT
    return here if os.path.exists(here) else os.path.join(REPO, DEFAULT_ROBOT)


def _print_errors(exc: IStallionError) -> None:
    for line in str(exc).splitlines() or [type(exc).__name__]:
        print(line, file=sys.stderr)


# -- validate ------------------------------------------------------------------
def kind_of(path: str, registry, _depth: int = 0) -> str:
    """What a file is, from its top-level keys; anything unclear is checked as a mission."""
    doc = load_file(path)
    if isinstance(doc, dict):
        if "root" not in doc and any(k in doc for k in ("modules", "geometry", "control", "robot")):
            return "robot"
        inc = doc.get("include")
        if "root" not in doc and isinstance(inc, str) and _depth < 8:  # what it includes says
            target, error = resolve_include(inc, Where(path), (os.path.realpath(path),))
            if error is None:
                return kind_of(target, registry, _depth + 1)
        for kind in registry.config_kinds.values():
            if kind.top_key in doc and "root" not in doc:
                return kind.name
        if ("parameters" in doc or "items" in doc) and "root" not in doc:
            return "instructions"
    return "mission"


def check_file(path: str, registry) -> list[SourceError]:
    try:
        kind = kind_of(path, registry)
        if kind == "mission":
            load_mission(path, registry)
        elif kind == "robot":
            load_robot_config(path, registry)
        elif kind == "instructions":
            from .instructions import load_instructions
            load_instructions(path)
        else:
            return list(registry.config_kinds[kind].check(path))
    except SourceErrors as exc:
        return exc.errors
    except SourceError as exc:
        return [exc]
    return []


def cmd_validate(args, registry) -> int:
    bad = 0
    for path in args.files:
        errors = check_file(path, registry)
        for e in errors:
            print(e, file=sys.stderr)
        bad += bool(errors)
        if not errors and not args.quiet:
            print(f"{path}: ok")
    return EXIT_BAD_INPUT if bad else EXIT_OK


# -- show / plugins ------------------------------------------------------------
def cmd_show(args, registry) -> int:
    import py_trees

    mission = load_mission(args.mission, registry)
    root = mission.build()
    if args.format == "dot":
        print(py_trees.display.dot_tree(root).to_string())
    else:
        print(py_trees.display.ascii_tree(root, show_status=False))
    return EXIT_OK


def cmd_plugins(args, registry) -> int:
    info = registry.describe()
    if args.json:
        print(json.dumps(info, indent=2, default=str))
        return EXIT_OK
    print("Control nodes (composites take 'children', decorators 'child')")
    for c in info["control_nodes"]:
        print(f"  {c['type']:<22} {c['kind']}: {c['description']}")
        for p in c["ports"]:
            print("      " + _port_line(p))
    print("\nBehaviours")
    for b in info["behaviours"]:
        req = f"  (needs: {', '.join(b['requires'])})" if b["requires"] else ""
        print(f"  {b['type']:<22} {b['description']}{req}   [{b['plugin']}]")
        for p in b["ports"]:
            print("      " + _port_line(p))
    print("\nModules")
    for m in info["modules"]:
        svc = " (service)" if m["service"] else ""
        print(f"  {m['role']}: {m['name']}{svc} — {m['description']}   [{m['plugin']}]")
        for p in m["settings"]:
            print("      " + _port_line(p))
    return EXIT_OK


def _port_line(p: dict) -> str:
    if p.get("direction") == "out":
        key = "key required" if p["required"] else f"writes '{p['default']}'"
        return f"{p['name']} (output): {p['type']}, {key} — {p['description']}"
    default = "required" if p["required"] else f"default {json.dumps(p['default'])}"
    unit = f" {p['unit']}" if p["unit"] else ""
    return f"{p['name']}: {p['type']}{unit}, {default} — {p['description']}"


# -- sim / run -------------------------------------------------------------------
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


def cmd_sweep(args, registry) -> int:
    from .sweep import TrialSpec, print_table, run_sweep, summarize, write_sweep

    if args.n < 1:
        raise IStallionError("-n must be at least 1")
    if args.jobs < 1:
        raise IStallionError("--jobs must be at least 1")
    args.instructions = None
    mission, config, overrides, _, _ = _load_run_inputs(args, registry, need_sim=True)
    robot = args.robot or default_robot()
    driver = config.modules["driver"].cls
    sweep_settings = dict(driver.SWEEP_SETTINGS) if issubclass(driver, SimulatedDriver) else {}
    trial_overrides = {role: dict(v) for role, v in overrides.items()}
    trial_overrides.setdefault("driver", {}).update(sweep_settings)
    trial_overrides["driver"].pop("seed", None)
    field = trial_overrides["driver"].pop("field", None)
    out = args.out or os.path.join("out", "sweep_" + os.path.splitext(os.path.basename(args.mission))[0])
    sets = "".join(f" --set driver.{k}={json.dumps(v)}" for k, v in sweep_settings.items())
    sets += "".join(f" --set {x}" for x in (args.set or []))
    command = f"istallion sim {args.mission} --robot {robot}" + (f" --field {field}" if field else "") + sets
    specs = [TrialSpec(os.path.abspath(args.mission), os.path.abspath(robot), args.seed + i, trial_overrides,
                       os.path.abspath(field) if field else None, max_error_cm=args.max_error_cm,
                       min_hits=args.min_hits) for i in range(args.n)]
    t0 = time.perf_counter()
    records: list = []
    interrupted = False
    try:
        run_sweep(specs, args.jobs, scheduler=args.scheduler, progress=not args.quiet, records=records)
    except KeyboardInterrupt:  # keep what finished
        interrupted = True
    s = summarize(mission.name, records, time.perf_counter() - t0, args.jobs, command)
    s["seed"] = args.seed
    s["command"] = command
    if interrupted:
        s["interrupted"] = True
        print(f"istallion: interrupted after {len(records)} of {len(specs)} trials; writing those",
              file=sys.stderr)
    paths = write_sweep(s, out) if records else []
    if records:
        print_table(s)
        print(f"wrote {', '.join(paths)}")
    return EXIT_FAILED if interrupted else EXIT_OK


# -- parser ------------------------------------------------------------------------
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


def _sweep_parser(sub) -> None:
    sw = sub.add_parser("sweep", help="N randomized simulated trials in parallel")
    sw.add_argument("mission")
    sw.add_argument("-n", type=int, default=20, help="number of trials (default 20)")
    sw.add_argument("--jobs", "-j", type=int, default=os.cpu_count() or 1, help="worker processes")
    sw.add_argument("--seed", type=int, default=1, help="seed of the first trial (trial i: seed+i)")
    sw.add_argument("--robot", help=f"robot config (default {DEFAULT_ROBOT})")
    sw.add_argument("--field", help="field file (default: each trial's randomized layout)")
    sw.add_argument("--out", help="output folder (default out/sweep_MISSION)")
    sw.add_argument("--set", action="append", metavar="ROLE.KEY=VALUE", help="a module setting for every trial")
    sw.add_argument("--scheduler", help="run on a Dask cluster at this address (the dask extra)")
    sw.add_argument("--max-error-cm", type=float, default=5.0, dest="max_error_cm",
                    help="a trial whose final estimate is further than this from the truth fails (default 5)")
    sw.add_argument("--min-hits", type=int, default=0, dest="min_hits",
                    help="a trial with fewer hits on the target fails (default 0)")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    sw.set_defaults(func=cmd_sweep)


BUILTIN_COMMANDS = ("validate", "show", "plugins", "sim", "sweep", "run")


def build_parser(registry) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="istallion", description="Behaviour-tree mission executive for "
                                "small differential-drive robots.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    v = sub.add_parser("validate", help="check mission trees and configs")
    v.add_argument("files", nargs="+", metavar="FILE")
    v.add_argument("-q", "--quiet", action="store_true", help="print only problems")
    v.set_defaults(func=cmd_validate)

    s = sub.add_parser("show", help="render a mission tree")
    s.add_argument("mission")
    s.add_argument("--format", choices=("ascii", "dot"), default="ascii")
    s.set_defaults(func=cmd_show)

    pl = sub.add_parser("plugins", help="list behaviours and module implementations")
    pl.add_argument("--json", action="store_true")
    pl.set_defaults(func=cmd_plugins)

    sm = sub.add_parser("sim", help="run a mission in the simulator")
    _run_options(sm, True)
    sm.set_defaults(func=cmd_sim)
    _sweep_parser(sub)
    r = sub.add_parser("run", help="run a mission on a robot (wall clock)")
    _run_options(r, False)
    r.add_argument("--allow-unsigned-fire", action="store_true",
                   help="allow the fire command on a link without signing")
    r.set_defaults(func=cmd_run)
    # plugin commands are listed in the help; main() hands them their own argv
    for name, run in sorted(plugin_commands(registry).items()):
        sub.add_parser(name, help=getattr(run, "help", f"{name} (plugin command)"), add_help=False)
    return p


def plugin_commands(registry) -> dict:
    """The plugins' commands; one named like a built-in command never replaces it."""
    return {n: run for n, run in registry.commands.items() if n not in BUILTIN_COMMANDS}


def main(argv: list[str] | None = None) -> int:
    try:
        registry = default_registry()
    except IStallionError as exc:
        _print_errors(exc)
        return EXIT_BAD_INPUT
    for line in registry.broken:
        print(f"istallion: warning: {line}", file=sys.stderr)
    for name in sorted(set(registry.commands) & set(BUILTIN_COMMANDS)):
        print(f"istallion: warning: plugin '{registry.origins.get('c:' + name)}' defines a command "
              f"'{name}', which is built in; ignored", file=sys.stderr)
    argv = sys.argv[1:] if argv is None else list(argv)
    commands = plugin_commands(registry)
    if argv and argv[0] in commands:  # a plugin's command parses its own options
        try:
            return commands[argv[0]](argv[1:])
        except KeyboardInterrupt:
            print("istallion: interrupted", file=sys.stderr)
            return EXIT_FAILED
    parser = build_parser(registry)
    args = parser.parse_args(argv)
    try:
        return args.func(args, registry)
    except SourceErrors as exc:
        _print_errors(exc)
        return EXIT_BAD_INPUT
    except IStallionError as exc:
        print(f"istallion: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("istallion: interrupted", file=sys.stderr)
        return EXIT_FAILED
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # never a traceback for the user; say what and where
        tb = exc.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        where = f" ({os.path.basename(tb.tb_frame.f_code.co_filename)}:{tb.tb_lineno})" if tb else ""
        print(f"istallion: internal error: {type(exc).__name__}: {exc}{where}", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover - python -m executive.cli
    sys.exit(main())

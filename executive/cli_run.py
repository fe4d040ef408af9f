"""`istallion sim` and `run`: one mission on a simulated or real robot.

Before anything moves, the files are checked as `validate --robot --field
--instructions` checks them (cli_files.load_run_files, check_combination).
A simulation that runs longer than a few seconds on a terminal shows a
progress line on stderr (`Progress`).
"""
from __future__ import annotations

import contextlib
import json
import math
import os
import sys
import tempfile
import threading
import time

from .cli_files import (DEFAULT_ROBOT, check_combination, default_robot, load_run_files, simulator_class,
                        world_label)
from .coverage import summarize as coverage_summary
from .errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, IStallionError, OutputError, SourceErrors
from .geometry import pose_error
from .ports import PortError, did_you_mean
from .roles import SimulatedDriver
from .yamlsrc import Where, load_text, plain

PROGRESS_AFTER_S = 3.0   # wall seconds before a simulation on a terminal shows its progress line
PROGRESS_EVERY_S = 0.25  # how often the line is updated
CLEAR_LINE = "\r\x1b[K"
PROBE_BYTES = 64 * 1024  # written (and removed) in the output folder before a run, to find a full disk


def _load_run_inputs(args, registry, need_sim: bool):
    """Everything a run needs from the command line, checked before anything moves:
    (mission, config, overrides by role, initial blackboard values, extra Runner arguments)."""
    if not need_sim and not args.robot:
        raise IStallionError("run needs --robot ROBOT.yaml, the config of the robot to run on "
                             "(to simulate one, use 'istallion sim')")
    robot_path = args.robot or default_robot()
    files = load_run_files(args.mission, robot_path, registry, instructions=getattr(args, "instructions", None),
                           field=getattr(args, "field", None), substitute=args.substitute,
                           faults=args.faults)
    mission, config, instructions = files.mission, files.config, files.instructions
    mission = _time_limit_option(args, mission)
    extra: dict = {}
    overrides: dict = {}
    world_driver = _world_driver(args, registry, config, robot_path, need_sim)
    _driver_options(args, config, world_driver, overrides)
    if world_driver:
        extra["world_driver"] = tuple(world_driver)
    extra["faults"] = files.faults
    for item in getattr(args, "set", None) or []:
        role, key, value = _parse_set(item, config, registry)
        overrides.setdefault(role, {})[key] = value
    config = _link_options(args, registry, config, overrides, need_sim, instructions is not None)
    world = _hint_world(config, overrides, world_driver)
    given = check_combination(mission, config, instructions=instructions, world=world,
                              world_label=world_label(*world) if world else "")
    initial = {}
    if instructions is not None:  # with a link they travel over it, checked all the same
        if "link" in config.modules:
            extra["instructions"] = instructions
        else:
            initial = given
    return mission, config, overrides, initial, extra


def _time_limit_option(args, mission):
    """--time-limit SECONDS: the mission's time limit for this run (its on_timeout still runs).
    --max-time, the loop's hard stop, is held to the same rule."""
    _seconds_option("--max-time", getattr(args, "max_time", None), "the hard stop")
    value = _seconds_option("--time-limit", getattr(args, "time_limit", None), "the time limit")
    return mission if value is None else mission.with_time_limit(value)


def _seconds_option(option: str, value: float | None, what: str) -> float | None:
    """A duration option's value (None when not given), or one line why it is not a duration."""
    if value is not None and (not math.isfinite(value) or value <= 0):
        raise IStallionError(f"{option} {value:g}: give {what} in seconds, more than 0")
    return value


def _hint_world(config, overrides: dict, world_driver) -> tuple | None:
    """(simulated driver class, settings) whose map hints the run starts with, or None."""
    if world_driver:
        return world_driver[0], dict(world_driver[1])
    driver = config.modules["driver"]
    if not issubclass(driver.cls, SimulatedDriver):
        return None
    return driver.cls, {**driver.settings, **overrides.get("driver", {})}


def _world_driver(args, registry, config, robot_path: str, need_sim: bool) -> list | None:
    """[simulator class, settings] when the config's hardware driver runs on a simulated
    world (--fake-sysfs); None otherwise. Refuses a run that cannot be simulated."""
    driver = config.modules["driver"]
    fake_sysfs = getattr(args, "fake_sysfs", False)
    if need_sim and not issubclass(driver.cls, SimulatedDriver) and not fake_sysfs:
        hint = (f"a sweep runs on the simulator only: e.g. --robot {DEFAULT_ROBOT}" if args.command == "sweep"
                else "add --fake-sysfs for an EV3 config, or use 'istallion run'")
        raise SourceErrors([Where(robot_path).error(
            f"'istallion {args.command}' needs a simulated driver; this config uses '{driver.use}' ({hint})")])
    if not fake_sysfs:
        return None
    if issubclass(driver.cls, SimulatedDriver):
        raise IStallionError(f"--fake-sysfs: '{robot_path}' already uses a simulated driver "
                             f"('{driver.use}'); give an EV3 config, e.g. missions/robots/ev3.yaml")
    return [simulator_class(registry), {}]


def _driver_options(args, config, world_driver, overrides: dict) -> None:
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


def _parse_set(item: str, config, registry):
    """--set ROLE.KEY=VALUE: one module setting for this run (VALUE is YAML)."""
    if "=" not in item or "." not in item.split("=", 1)[0]:
        raise IStallionError(f"--set {item}: write ROLE.SETTING=VALUE, e.g. --set driver.slip_sigma=0.01")
    lhs, raw = item.split("=", 1)
    role, key = lhs.split(".", 1)
    if role not in config.modules:
        raise IStallionError(f"--set {item}: the robot config has no '{role}' module")
    ports = {p.name: p for p in config.modules[role].cls.SETTINGS}
    if key == "use" and "use" not in ports:
        others = ", ".join(sorted(registry.modules.get(role, {})))
        raise IStallionError(f"--set {item}: --set changes a setting of the {role} the robot config chose "
                             f"('{config.modules[role].use}'); to run another ({others}), give a robot config "
                             f"that includes this one and sets it: include: {os.path.basename(config.path)}, "
                             f"then modules: {{{role}: {{use: NAME}}}}")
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
    if result.results:
        s["results"] = result.results
    # what the run was judged by (docs/missions.md, "Objectives"): success needs every one met
    s["objectives"] = [{k: o[k] for k in ("name", "required", "value", "met", "op", "unit", "text")}
                       for o in result.objectives]
    if result.time_limit is not None:
        s["time_limit"] = result.time_limit
    if result.tree_reason and result.tree_reason != result.reason:
        s["tree_reason"] = result.tree_reason
    if result.errors:
        s["errors"] = result.errors
    if result.overruns:
        s["overruns"] = result.overruns
    s["coverage"] = coverage_summary(result.coverage)
    if result.faults is not None:
        s["faults"] = result.faults
    if result.scheduling is not None:
        s["scheduling"] = result.scheduling
    return s


def run_mission(args, registry, simulate: bool) -> int:
    mission, config, overrides, initial, extra = _load_run_inputs(args, registry, need_sim=simulate)
    seed = getattr(args, "seed", None)
    if seed is None and "seed" in config.modules["driver"].settings:
        seed = config.modules["driver"].settings["seed"]
    out = args.out or os.path.join("out", os.path.splitext(os.path.basename(args.mission))[0])
    if getattr(args, "monitor", None) is not None:
        parse_monitor_address(args.monitor)   # a bad address before the output folder is made
    check_out(out)
    trace_path = os.path.join(out, "trace.jsonl")
    monitor = _start_monitor(args, registry, trace_path)
    try:
        return _run_and_report(args, mission, config, overrides, initial, extra, seed, out, simulate)
    finally:
        if monitor is not None:
            monitor.finish()


def _run_and_report(args, mission, config, overrides, initial, extra, seed, out, simulate) -> int:
    from .runtime import Runner

    runner = Runner(mission, config, trace_path=os.path.join(out, "trace.jsonl"), initial=initial,
                    overrides=overrides, realtime=not simulate or getattr(args, "realtime", False),
                    seed=seed, max_time_s=getattr(args, "max_time", None),
                    instructions=extra.get("instructions"), world_driver=extra.get("world_driver"),
                    faults=extra.get("faults"))
    watch = simulate and sys.stderr.isatty()  # a terminal, never a pipe or a test's capture
    with Progress(lambda: _progress_text(runner), sys.stderr) if watch else contextlib.nullcontext():
        result = runner.run()
    summary = _summary(args.mission, mission, result, seed, config)
    written = _write_summary(os.path.join(out, "summary.json"), summary)
    outputs = (["summary.json"] if written else []) + ["trace.jsonl"]
    simulator = runner.robot.simulator if runner.robot is not None else None
    drawn = True
    if simulator is not None:  # a simulator's own outputs (the trajectory picture)
        result.history["title"] = f"{mission.name} · seed {seed} · {result.status}"
        drawn = _write_outputs(simulator, out, result.history, outputs)
    print(result_line(mission.name, result, summary))
    for line in objective_lines(result.objectives):
        print(line)
    for f in result.faults or []:
        print(f"  fault {f['name']} struck at {f['t']:.1f} s for {f['duration_s']:.1f} s")
    print(f"wrote {', '.join(os.path.join(out, o) for o in outputs)}")
    if result.errors:
        for e in result.errors:
            print(f"istallion: {e}", file=sys.stderr)
    if not result.started and not result.interrupted:
        return EXIT_BAD_INPUT
    return EXIT_OK if result.success and written and drawn else EXIT_FAILED


def _write_outputs(simulator, out: str, history: dict, outputs: list) -> bool:
    """The simulator's pictures (it leaves no half file), added to `outputs`; False when
    Ctrl-C stopped them. One that cannot be drawn (a full disk) is one line: it never costs
    the recorded run."""
    try:
        outputs += [os.path.basename(p) for p in simulator.write_outputs(out, history)]
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM: the run's line still comes
        print(f"istallion: could not draw the trajectory: {str(exc) or 'interrupted (Ctrl-C)'}", file=sys.stderr)
        return False
    except Exception as exc:
        print(f"istallion: could not draw the trajectory: {_oneline(exc)}", file=sys.stderr)
    return True


def check_out(out: str) -> None:
    """The output folder, made if need be, and writable: a folder in the way of
    nothing, on a disk neither read-only nor full. Checked before anything moves,
    without touching what an earlier run left there; OutputError says what is wrong."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise OutputError(f"--out {out}: not a folder (a file is in the way)")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        blocker = _file_above(out)
        why = f"{blocker} is a file, not a folder" if blocker else exc.strerror or str(exc)
        raise OutputError(f"--out {out}: cannot make the folder: {why}") from None
    try:
        fd, probe = tempfile.mkstemp(prefix=".istallion-probe-", dir=out)
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot write there: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb", buffering=0) as fh:
            fh.write(bytes(PROBE_BYTES))  # room for the first lines of the trace, at least
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot write there: {exc.strerror or exc}") from None
    finally:
        _remove(probe)


def _file_above(path: str) -> str | None:
    """The nearest existing ancestor of `path` (or itself) when it is not a folder."""
    p = os.path.abspath(path)
    while not os.path.exists(p):
        parent = os.path.dirname(p)
        if parent == p:
            return None
        p = parent
    return None if os.path.isdir(p) else (p if os.path.isabs(path) else os.path.relpath(p))


def _write_summary(path: str, summary: dict) -> bool:
    """summary.json; on a full disk one line and no half file (False)."""
    try:
        with open(path, "w", encoding="utf-8") as fh:
            json.dump(summary, fh, indent=2, sort_keys=True)
            fh.write("\n")
        return True
    except OSError as exc:
        _remove(path)
        print(f"istallion: could not write {path}: {exc.strerror or exc}", file=sys.stderr)
        return False


def _remove(path: str) -> None:
    try:
        os.remove(path)
    except OSError:
        pass


def _oneline(exc: BaseException) -> str:
    return " ".join(str(getattr(exc, "strerror", None) or exc).split())


def _start_monitor(args, registry, trace_path: str):
    """--monitor [HOST:]PORT: the web monitor serving the trace this run writes, or None."""
    value = getattr(args, "monitor", None)
    if value is None:
        return None
    host, port = parse_monitor_address(value)
    if "monitor" not in registry.commands:
        raise IStallionError(f"--monitor {value}: the monitor plugin ('istallion monitor', "
                             f"plugins/monitor) is not installed")
    monitor = LiveMonitor(trace_path, host, port, value)
    print(f"istallion: monitor at {monitor.start()}", flush=True)
    return monitor


def parse_monitor_address(value: str) -> tuple[str, int]:
    """[HOST:]PORT (HOST may be [v6]) as (host, port); one line that says what is wrong."""
    host, sep, port = value.rpartition(":")
    host = host.strip("[]") if sep else "127.0.0.1"
    if not port.strip().isdigit() or (sep and not host):
        raise IStallionError(f"--monitor {value}: give [HOST:]PORT, e.g. 8765, 127.0.0.1:8765 or "
                             f"0.0.0.0:8765 (port 0: any free port)")
    if not 0 <= int(port) <= 65535:
        raise IStallionError(f"--monitor {value}: the port must be 0 to 65535")
    return host, int(port)


def _die_with_parent() -> None:
    """In the monitor's process (Linux): SIGTERM when the run's process dies, even killed."""
    import ctypes
    import signal

    try:
        ctypes.CDLL(None).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # not there: the run still stops it when it ends
        pass


class LiveMonitor:
    """`istallion monitor TRACE --wait` in a process of its own: the run only writes the
    trace, never waits for the monitor. The old trace is set aside while the monitor starts
    (put back if it cannot), so the monitor sees the new run from its first line."""

    START_TIMEOUT_S = 20.0

    def __init__(self, trace_path: str, host: str, port: int, value: str):
        self.trace_path, self.host, self.port, self.value = trace_path, host, port, value
        self.proc = None
        self.url = None

    def start(self) -> str:
        import subprocess
        import tempfile

        aside = self.trace_path + ".before-monitor"
        had_old = os.path.exists(self.trace_path)
        if had_old:
            os.replace(self.trace_path, aside)
        self._err = tempfile.TemporaryFile(mode="w+", encoding="utf-8")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "executive.cli", "monitor", self.trace_path, "--wait", "--host", self.host,
             "--port", str(self.port)], stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=self._err,
            text=True, cwd=os.getcwd(), preexec_fn=_die_with_parent if sys.platform == "linux" else None)
        try:
            self.url = self._read_url()
        except BaseException:  # Ctrl-C, SIGTERM while it starts: the earlier trace goes back
            if had_old:
                os.replace(aside, self.trace_path)
            self.stop()
            raise
        if self.url is None:
            why = self._failure()
            self.stop()
            if had_old:
                os.replace(aside, self.trace_path)
            raise IStallionError(f"--monitor {self.value}: {why}")
        if had_old:
            os.remove(aside)
        return self.url

    def _read_url(self) -> str | None:
        import re

        got: list = []
        reader = threading.Thread(target=lambda: got.append(self.proc.stdout.readline()), daemon=True)
        reader.start()
        reader.join(self.START_TIMEOUT_S)
        m = re.search(r"http://\S+", got[0]) if got else None
        return m.group(0) if m else None

    def _failure(self) -> str:
        if self.proc.poll() is None:  # silent for too long: its last words once stopped
            self.proc.terminate()
            self.proc.wait(5)
        self._err.seek(0)
        lines = [ln.strip() for ln in self._err.read().splitlines() if ln.strip()]
        if not lines:
            return f"the monitor did not start within {self.START_TIMEOUT_S:g} s"
        return lines[-1].removeprefix("istallion monitor: ")

    def finish(self) -> None:
        """At the end of the run: on a terminal, serve on until Ctrl-C; otherwise stop."""
        if self.proc.poll() is None and sys.stdin.isatty() and sys.stdout.isatty():
            print(f"istallion: the monitor keeps serving the run at {self.url} until Ctrl-C", flush=True)
            try:
                self.proc.wait()
            except KeyboardInterrupt:  # the monitor has it too (one process group): it stops
                pass
        self.stop()

    def stop(self) -> None:
        import subprocess

        if self.proc.poll() is None:
            self.proc.terminate()  # SIGTERM: the monitor closes its server and exits 0
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.proc.stdout.close()
        self._err.close()


def result_line(name: str, result, summary: dict) -> str:
    """The run's one line: status, reason, time; the final pose error only when the
    estimate is meant to be in the field frame (localized, or started at a known pose)."""
    status = "FAILURE" if result.status == "SUCCESS" and not result.success else result.status
    line = f"{name}: {status} ({result.reason}) in {result.sim_time_s:.1f} s"
    if "error" in summary and result.ticks and result.pose_known:
        line += (f"; final error {summary['error']['position_cm']:.2f} cm, "
                 f"{summary['error']['heading_deg']:.2f}°")
    return line


MET = {True: "met", False: "NOT MET", None: "unknown"}


def objective_lines(objectives: list) -> list[str]:
    """The objectives under the run's line: `  hits         5 (at least 5)  met`."""
    out = []
    for o in objectives:
        unit = f" {o['unit']}" if o["unit"] else ""
        value = "?" if o["value"] is None else f"{o['value']:g}{unit}"
        bound = "?" if o["required"] is None else f"{'at least' if o['op'] == '≥' else 'at most'} {o['required']:g}{unit}"
        out.append(f"  objective {o['name']:<11} {value:>10}  {'(' + bound + ')':<17} {MET[o['met']]}")
    return out


def _progress_text(runner) -> str:
    """Simulated time and what is running, read from the runner without changing it."""
    now = runner.clock.now()
    tip = runner.root.tip()
    running = f", running '{tip.name}'" if tip is not None else ""
    return f"istallion sim: {now:.1f} s simulated{running}"


class Progress:
    """A progress line on a terminal while a long simulation runs: `describe()`
    every PROGRESS_EVERY_S once PROGRESS_AFTER_S of wall time have passed, written
    over itself, cleared at the end. Meanwhile sys.stderr clears the line before
    any other message, so the two never mix. It only reads: the run is the same."""

    def __init__(self, describe, stream, after_s: float | None = None, every_s: float | None = None):
        self.describe, self.stream = describe, stream
        self.after_s = PROGRESS_AFTER_S if after_s is None else after_s
        self.every_s = PROGRESS_EVERY_S if every_s is None else every_s
        self._lock = threading.Lock()
        self._shown = False
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="istallion progress", daemon=True)

    def __enter__(self) -> "Progress":
        self._saved, self._t0 = sys.stderr, time.perf_counter()
        sys.stderr = _ClearingStream(self)
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()
        sys.stderr = self._saved
        with self._lock:
            self._clear()

    def _loop(self) -> None:
        while not self._stop.wait(self.every_s):
            if time.perf_counter() - self._t0 >= self.after_s:
                self.show()

    def show(self) -> None:
        try:
            text = self.describe()
        except Exception:  # the run is not built yet, or between two states: the next time
            return
        with self._lock:
            self.stream.write(CLEAR_LINE + text)
            self.stream.flush()
            self._shown = True

    def write_through(self, text: str) -> int:
        """Another message: the progress line cleared first."""
        with self._lock:
            self._clear()
            return self.stream.write(text)

    def _clear(self) -> None:
        if self._shown:
            self.stream.write(CLEAR_LINE)
            self.stream.flush()
            self._shown = False


class _ClearingStream:
    """sys.stderr while a progress line shows."""

    def __init__(self, progress: Progress):
        self._progress = progress

    def write(self, text: str) -> int:
        return self._progress.write_through(text)

    def flush(self) -> None:
        self._progress.stream.flush()

    def isatty(self) -> bool:
        return True

    def fileno(self) -> int:
        return self._progress.stream.fileno()

    @property
    def encoding(self) -> str:
        return self._progress.stream.encoding


def cmd_sim(args, registry) -> int:
    return run_mission(args, registry, simulate=True)


def cmd_run(args, registry) -> int:
    return run_mission(args, registry, simulate=False)


def _run_options(sp, sim: bool) -> None:
    """The options `sim` and `run` share (and those only a simulation takes)."""
    sp.add_argument("mission")
    sp.add_argument("--robot", help=f"robot config (default {DEFAULT_ROBOT})" if sim else
                    "the robot's config (required)")
    sp.add_argument("--out", help="output folder (default out/MISSION)")
    sp.add_argument("--instructions", help="instructions file (parameters, waypoints)")
    sp.add_argument("--substitute", metavar="RULES", help="substitution rules: replace nodes of the mission "
                    "with test nodes or other nodes (docs/missions.md)")
    sp.add_argument("--faults", metavar="FAULTS", help="faults to inject: sensor dropouts, slip, stalled "
                    "motors, a jammed launcher, ... (docs/missions.md)")
    sp.add_argument("--max-time", type=float, dest="max_time", help="fail after this many seconds")
    sp.add_argument("--time-limit", type=float, dest="time_limit", metavar="SECONDS",
                    help="the mission's time limit for this run (instead of its time_limit_s): the running "
                         "branch is stopped and the mission's on_timeout runs")
    sp.add_argument("--link", help="vehicle-side MAVLink URL; wait for a ground station")
    sp.add_argument("--no-link", action="store_true", dest="no_link",
                    help="with --instructions: put them straight on the blackboard instead of sending "
                         "them over a loopback link")
    sp.add_argument("--set", action="append", metavar="ROLE.KEY=VALUE",
                    help="override one module setting, e.g. --set driver.slip_sigma=0")
    sp.add_argument("--monitor", metavar="[HOST:]PORT",
                    help="serve the web monitor live on HOST:PORT (default host 127.0.0.1; 0.0.0.0: every "
                         "interface; port 0: any free port) while the robot runs; prints its URL")
    if sim:
        sp.add_argument("--field", help="field file")
        sp.add_argument("--seed", type=int)
        sp.add_argument("--realtime", action="store_true", help="pace the clock to wall time")
        sp.add_argument("--view", action="store_true", help="open a live window")
        sp.add_argument("--fake-sysfs", action="store_true", dest="fake_sysfs",
                        help="run an EV3 config through its driver against a simulated sysfs")



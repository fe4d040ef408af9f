"""The control loop: read sensors → services → tick the tree (at its own
rate) → apply motor commands → advance the clock. Whatever happens, the
motors stop and the trace is closed.

`Runner` does the control; `Recorder` keeps the record (trace, pose
history, change tracking) apart from it.
"""
from __future__ import annotations

import signal
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import py_trees
from py_trees.blackboard import Blackboard
from py_trees.common import Status

from .clock import PacedClock, SimClock, WallClock
from .config import RobotConfig
from .coverage import CoverageVisitor
from .faults import LINK_KINDS, FaultPlan
from .priority import raise_priority, restore as restore_priority
from .driver import OnSimulatedWorld
from .entries import FIELD_SIZE_KEY
from .roles import SERVICE_ORDER, SimulatedDriver
from .errors import DriverError, IStallionError, Stopped
from .mission import Mission
from .nodes import ClockTimeout
from .objectives import Facts, home_point, judge, time_limit_of, unmet, verdict
from .ports import Ref
from .frame import MOTORS
from .geometry import TILE_CM
from .robot import Robot
from .trace import VERSION as TRACE_VERSION, ChangeTracker, Trace, kept_value, same_value


@dataclass
class RunResult:
    status: str
    reason: str
    sim_time_s: float
    wall_time_s: float
    ticks: int
    cycles: int
    pose_est: dict | None
    pose_true: dict | None
    stats: dict
    localization: dict | None
    history: dict = field(default_factory=dict)
    errors: list = field(default_factory=list)
    overruns: int = 0
    started: bool = True  # False: the robot never came up (wrong device, no agent): bad input
    start_known: bool = False  # the world fixed the start pose and the odometer started there
    interrupted: bool = False  # Ctrl-C or SIGTERM ended it (before the robot came up too: not bad input)
    coverage: list = field(default_factory=list)  # per node: ticks, results (executive/coverage.py)
    faults: list | None = None  # the faults that struck (executive/faults.py); None: none were given
    scheduling: str | None = None  # a wall-clock loop's: "SCHED_FIFO 10" or why it is normal
    results: dict = field(default_factory=dict)  # what behaviours and modules reported (Robot.report)
    objectives: list = field(default_factory=list)  # objectives.judge's results
    time_limit: dict | None = None  # the mission's time limit: {limit_s, hit, at_s, ...}
    tree_reason: str = ""  # why the tree ended, before the objectives were judged
    facts: Any = None  # objectives.Facts the objectives were judged from (a sweep judges its own with them)

    @property
    def pose_known(self) -> bool:
        """The estimate is meant to be in the field frame: localized, or started at a known pose."""
        return self.start_known or self.localization is not None

    @property
    def success(self) -> bool:
        """The tree succeeded and no objective is known to be unmet."""
        return self.status == "SUCCESS" and not unmet(self.objectives)


_ZERO = {m: 0.0 for m in MOTORS}
_RUNNING = Status.RUNNING   # read once: each `Status.RUNNING` is a Python-level descriptor call (Python 3.11)


def build_robot(config: RobotConfig, clock, emit=None, overrides: dict | None = None,
                world_driver=None) -> Robot:
    """Make every module of the config and bind them to one Robot.

    With `world_driver` (a simulator's driver class and settings), the
    config's hardware driver runs against that simulated world."""
    overrides = overrides or {}
    made = {}
    for role, choice in config.modules.items():
        settings = dict(choice.settings)
        settings.update(overrides.get(role, {}))
        made[role] = choice.cls(**settings)
    driver = made.pop("driver")
    if world_driver is not None:
        cls, settings = world_driver
        driver = OnSimulatedWorld(driver, cls(**settings))
    robot = Robot(driver, made, clock, config.geometry, emit)
    for module in robot.modules.values():
        module.bind(robot)
    return robot


def prepare_blackboard(mission: Mission, robot: Robot, initial: dict | None) -> dict:
    """Initial values: the mission's, then what the world knows, then instructions."""
    values = dict(mission.blackboard)
    hints = robot.simulator.map_hints() if robot.simulator is not None else {}
    for k, v in hints.items():
        if k in values:
            values[k] = v
    values.update(initial or {})
    for k, v in values.items():
        Blackboard.set("/" + k, v)
    return values


def service_schedule(robot: Robot, config: RobotConfig) -> list[tuple[Any, int]]:
    """Each service's update with how many control cycles apart it runs
    (rate_hz 0: every cycle), in SERVICE_ORDER."""
    period = config.control.period_s
    services = sorted((m for m in robot.modules.values() if m.SERVICE),
                      key=lambda m: SERVICE_ORDER.index(m.ROLE) if m.ROLE in SERVICE_ORDER else 99)
    out = []
    for m in services:
        rate = config.modules[m.ROLE].rate_hz
        out.append((m.update, max(1, round(1.0 / (rate * period))) if rate > 0 else 1))
    return out


class Recorder:
    """What a run leaves behind: the trace, the pose history (the picture's
    path) and the change tracking that keeps tick lines short. The control
    loop tells it what happened; it never changes the run."""

    def __init__(self, trace: Trace, clock):
        self.trace = trace
        self.clock = clock
        self.history: dict = {"true": [], "est": []}
        self.tracker: ChangeTracker | None = None
        self.last_us: float | None = None   # the last ultrasonic reading written

    def emit(self, kind: str, **data) -> None:
        """A robot event, stamped with the executive clock."""
        self.trace.write({"type": "event", "t": self.clock.now(), "kind": kind, **data})

    def start(self, runner: "Runner", root) -> None:
        cfg = runner.config
        self.tracker = ChangeTracker(root, Blackboard.storage)
        self.trace.write({"type": "start", "version": TRACE_VERSION, "mission": runner.mission.name,
                          "robot": cfg.name, "seed": runner.seed, "period_s": cfg.control.period_s,
                          "tick_every": cfg.control.tick_every, "simulated": bool(self.clock.simulated),
                          "geometry": asdict(cfg.geometry),
                          "nodes": [self.node_entry(n) for n in root.iterate()],
                          **({"substitutions": runner.mission.substitutions} if runner.mission.substitutions
                             else {})})

    @staticmethod
    def node_entry(node) -> list:
        """`[name, class, parent, {type, params}]`; the fourth only for a node built from a mission."""
        entry = [node.name, type(node).__name__, node.parent.name if node.parent else None]
        spec = getattr(node, "spec", None)
        return entry + [spec.info()] if spec is not None else entry

    def blackboard(self, initial: dict) -> None:
        self.trace.write({"type": "event", "t": 0.0, "kind": "blackboard", "values": initial})

    def tick(self, ticks: int, now: float, robot: Robot, has_odometer: bool) -> None:
        """The tick's line: changed statuses and keys, the poses, the driver's events first."""
        tracker, history = self.tracker, self.history
        changes, feedback = tracker.node_changes()
        bb = tracker.bb_changes()
        est = robot.pose if has_odometer else None
        truth = robot.true_pose()
        e = tr = None
        if est is not None:
            e = (est.x_cm, est.y_cm, est.theta_deg)
            history["est"].append([now, *e])
        if truth is not None:
            tr = (truth.x_cm, truth.y_cm, truth.theta_deg)
            history["true"].append([now, *tr])
        events = robot.driver.drain_events()
        if events:
            self.driver_events(now, events)
        us = robot.frame.ultrasonic_cm
        if us == self.last_us:
            us = None
        else:
            self.last_us = us
        self.trace.write_tick(ticks, now, changes, feedback, bb, e, tr, us)

    def driver_events(self, now: float, events) -> None:
        for ev in events or []:
            self.trace.write({"type": "event", "t": now, **ev})

    def final_sample(self, now: float, truth, est) -> None:
        """The poses at the end (None: not known)."""
        if truth is not None:
            self.history["true"].append([now, truth.x_cm, truth.y_cm, truth.theta_deg])
        if est is not None:
            self.history["est"].append([now, est.x_cm, est.y_cm, est.theta_deg])

    def end(self, now: float, status: str, reason: str, ticks: int, stats: dict, errors=(),
            coverage=(), **judged) -> None:
        """The end line; `judged`: success, objectives, time_limit (docs/trace.md)."""
        try:
            self.trace.write({"type": "end", "t": now, "status": status, "reason": reason,
                              "ticks": ticks, "stats": stats, "errors": list(errors),
                              "coverage": list(coverage), **judged})
        finally:
            self.trace.close()


class _Ended(Exception):
    """The run is over (the loop's normal way out): status and reason."""

    def __init__(self, status: Status, reason: str):
        super().__init__(reason)
        self.status, self.reason = status, reason


class Runner:
    """Runs one mission on one robot, from start to a clean stop.

    The control loop: read sensors → services → tick the tree (every
    `tick_every` cycles) → apply motor commands → advance the clock. It ends
    when the root stops running, on a stop or emergency stop the robot
    reports, at the time limit, on Ctrl-C or SIGTERM, or when anything
    raises; whichever it is, the motors stop, every module is told and
    closed, and the trace gets its `end` line. `run()` returns a RunResult.
    """

    def __init__(self, mission: Mission, config: RobotConfig, *, trace_path: str | None = None,
                 initial: dict | None = None, overrides: dict | None = None,
                 realtime: bool = False, seed: int | None = None, max_time_s: float | None = None,
                 instructions=None, world_driver=None, objectives: list | None = None, faults=None):
        self.mission = mission
        self.config = config
        self.trace_path = trace_path
        self.initial = initial
        self.overrides = overrides or {}
        self.realtime = realtime
        self.seed = seed
        self.max_time_s = config.control.max_time_s if max_time_s is None else max_time_s
        self.instructions = instructions  # sent through the link when the config has one
        self.world_driver = world_driver  # (cls, settings): run the hardware driver on a simulated world
        # what the run is judged by (a sweep adds its own); None: the mission's
        self.objectives = mission.objectives if objectives is None else objectives
        self.fault_specs = faults  # executive/faults.py FaultSpecs, or None
        self.stop_reason: str | None = None
        self.robot: Robot | None = None
        self.signals = _Signals()

    def request_stop(self, reason: str) -> None:
        """Stop the run at the next cycle (from another thread, a test's time-out)."""
        self.stop_reason = reason

    # -- the steps -------------------------------------------------------------------
    def _build(self) -> None:
        """Everything a run needs, before anything moves."""
        self.wall0 = time.perf_counter()
        self.recorder = Recorder(Trace(), None)   # the file is opened once the robot is built
        Blackboard.clear()
        self.root = self.mission.build()
        driver_cls = self.config.modules["driver"].cls
        simulated = issubclass(driver_cls, SimulatedDriver) or self.world_driver is not None
        # a simulation asked for real time is paced, not switched to the wall clock: the same run
        self.clock = (WallClock() if not simulated else PacedClock() if self.realtime else SimClock())
        self.recorder.clock = self.clock
        self.robot = build_robot(self.config, self.clock, overrides=self.overrides,
                                 world_driver=self.world_driver, emit=self.recorder.emit)
        if self.fault_specs:
            self._check_link_faults()
        # a robot that cannot be made (a taken port, a bad setting) leaves an earlier trace alone
        self.recorder.trace = Trace.open(self.trace_path)
        self.tree = py_trees.trees.BehaviourTree(self.root)
        self.coverage = CoverageVisitor(self.root, self.clock.now)
        self.faults = None
        if self.fault_specs:
            self.faults = FaultPlan(self.fault_specs, self.seed or 0, emit=self.recorder.emit)
            self.faults.watch(self.root, self.robot.module("link") if self.robot.has("link") else None)
        self.tree.visitors.append(self.coverage)
        self.services = service_schedule(self.robot, self.config)
        control = self.config.control   # frozen: read once, not every cycle (tick_every computes)
        self.period_s, self.tick_every = control.period_s, control.tick_every
        self.status, self.reason, self.errors = Status.INVALID, "", []
        self.cycle = self.ticks = 0
        self.applied: dict = {}
        self.started = False  # the driver came up; a failure before is a setup problem (bad input)
        self.interrupted = False
        self.start_known = False
        self.given = _GivenValues(None, [])

    def _check_link_faults(self) -> None:
        """Link faults need a link to act on: a robot without one is bad input."""
        if self.robot.has("link"):
            return
        names = [s.name for s in self.fault_specs if s.kind in LINK_KINDS]
        if names:
            raise IStallionError(f"fault '{names[0]}' acts on the ground-station link, and robot "
                                 f"'{self.config.name}' has none (a config with a link: "
                                 "missions/robots/sim-link.yaml)")

    def _start(self) -> None:
        """Bring the robot up: devices, blackboard, instructions, the tree's setup."""
        robot = self.robot
        self.recorder.start(self, self.root)
        try:
            robot.driver.start()
        except Exception as exc:  # not a behaviour's: say whose it is
            if isinstance(exc, IStallionError):
                raise
            raise DriverError(f"{_module(robot.driver)} start(): {type(exc).__name__}: {exc}") from None
        self.started = True
        self.start_known = self._start_at_known_pose()
        initial = prepare_blackboard(self.mission, robot, self.initial)
        self.given = _GivenValues(self.tree, [o.bound.key for o in self.objectives if isinstance(o.bound, Ref)])
        if robot.has("link"):
            link = robot.module("link")
            link.begin(dict(initial))
            if self.instructions is not None:
                link.deliver(self.instructions)
        self.recorder.blackboard(initial)
        self.tree.setup(robot=robot)
        self.has_odometer = robot.has("odometer")

    def _start_at_known_pose(self) -> bool:
        """Where the world fixes the start pose, the odometer starts there."""
        robot = self.robot
        start = robot.simulator.start_pose() if robot.simulator is not None else None
        if start is None or not robot.has("odometer"):
            return False
        robot.set_pose(start)
        robot.event("start_pose", **start.as_dict())
        return True

    def _stop_wanted(self) -> str | None:
        """A stop asked for since the last cycle: by a test or thread, the robot, an e-stop."""
        robot = self.robot
        if self.stop_reason is None and robot.stop_request is not None:
            self.stop_reason = robot.stop_request
        if self.stop_reason is None and robot.estop_reason is not None:
            self.stop_reason = f"emergency stop: {robot.estop_reason}"
        return self.stop_reason

    def _cycle(self) -> None:
        """One control cycle; raises _Ended when the run is over."""
        robot, driver, period = self.robot, self.robot.driver, self.period_s
        if self.recorder.trace.error is not None:  # it failed in an event a behaviour wrote
            raise self.recorder.trace.error
        frame = driver.read()
        if self.faults is not None:  # they strike between the driver and the modules
            frame = self.faults.read(frame, self.clock.now(), period)
        robot.frame = frame
        now = self.clock.now()
        cycle = self.cycle
        for update, n in self.services:
            if n == 1 or cycle % n == 0:
                update(frame, now)
        if self.stop_reason is not None or robot.stop_request is not None or robot.estop_reason is not None:
            raise _Ended(Status.FAILURE, self._stop_wanted())
        if robot.paused:
            if self.applied != _ZERO:
                driver.command(_ZERO)
                self.applied = dict(_ZERO)
        elif cycle % self.tick_every == 0:
            self._tick(now)
        wanted = robot.commands if self.faults is None else self.faults.commands(robot.commands)
        if not robot.paused and wanted != self.applied:  # most cycles: nothing new
            # only what changed: a motor not named keeps its last command
            applied = self.applied
            changed = {m: v for m, v in wanted.items() if applied.get(m) != v}
            if changed:
                driver.command(changed)
                applied.update(changed)
        if robot.simulator is not None:
            robot.simulator.advance(period)
        self.clock.advance(period)
        self.cycle = cycle + 1
        if now >= self.max_time_s:
            raise _Ended(Status.FAILURE, f"time limit of {self.max_time_s:g} s reached")

    def _tick(self, now: float) -> None:
        """Tick the tree once and record it; raises _Ended when the root stopped running."""
        tree, root = self.tree, self.root
        if any([v.full for v in tree.visitors]):
            tree.tick()
        else:
            _tick_tree(tree, root, self.coverage)
        self.ticks += 1
        self.status = root.status
        self.recorder.tick(self.ticks, now, self.robot, self.has_odometer)
        if self.status is not _RUNNING:
            raise _Ended(self.status, _reason(root, self.status))

    def _shutdown(self) -> None:
        """Motors stopped, the tree stopped, modules told, the trace ended. Each step
        on its own: one that raises (or a second Ctrl-C) skips only itself."""
        robot, driver, root = self.robot, self.robot.driver, self.root
        step, drv = self._cleanup, _module(driver)
        step(f"{drv} stop_all()", driver.stop_all)
        step("the tree's stop()", lambda: root.stop(Status.INVALID) if root.status == Status.RUNNING else None)
        if self.started:  # commands need a started driver; stop_all() does not
            step(f"{drv} command()", lambda: driver.command(_ZERO))
        step(f"{drv} stop_all()", driver.stop_all)
        now = self.end_time = self.clock.now()
        self.truth = step(f"{drv} true_pose()", robot.true_pose)
        self.est = None
        if robot.has("odometer"):
            self.est = step(f"{_module(robot.module('odometer'))} pose", lambda: robot.pose)
        self.recorder.final_sample(now, self.truth, self.est)
        events = step(f"{drv} drain_events()", driver.drain_events)
        step("the trace's events", lambda: self.recorder.driver_events(now, events))
        self.stats = step(f"{drv} stats()", driver.stats) or {}
        self.judged, self.tree_reason, self.facts = [], self.reason, None
        self.judged = step("the objectives", lambda: self._judge(now)) or []
        for m in robot.modules.values():
            step(f"{_module(m)} finish()", lambda m=m: m.finish(self.status.name, self.reason))
        limit = time_limit_of(root)
        judged = {"success": self.status == Status.SUCCESS and not unmet(self.judged),
                  "objectives": self.judged, "time_limit": limit.record() if limit else None,
                  # a stopped run's final poses come a cycle or two after its last tick line
                  **self._final_poses()}
        step("the trace's end line",
             lambda: self.recorder.end(now, self.status.name, self.reason, self.ticks, self.stats, self.errors,
                                       self.coverage.report(), **judged))

    def _judge(self, now: float) -> list:
        """The objectives judged from what the run knows (the truth where a simulator gives it);
        a tree that succeeded with an objective unmet says which in its reason."""
        robot, limit = self.robot, time_limit_of(self.root)
        hints = robot.simulator.map_hints() if robot.simulator is not None else {}
        layout = robot.simulator.layout() if robot.simulator is not None else {}
        # a ${key} bound reads the value last given from outside the tree (a `fire` counts `balls` down)
        board = {**{k.lstrip("/"): v for k, v in Blackboard.storage.items()}, **self.given.values()}
        corner = hints.get("start_corner", board.get("start_corner"))
        size = hints.get(FIELD_SIZE_KEY, board.get(FIELD_SIZE_KEY))
        facts = Facts(truth=robot.simulator is not None, end_s=now, stats=self.stats, **self._final_poses(),
                      home=home_point(corner, size, layout.get("tile_cm") or TILE_CM), blackboard=board,
                      limit=limit.record() if limit else None,
                      tree_ended=self.root.status in (Status.SUCCESS, Status.FAILURE))  # not stopped
        self.facts = facts
        judged = judge(self.objectives, facts)
        _, self.reason = verdict(self.status == Status.SUCCESS, self.reason, judged)
        return judged

    def _final_poses(self) -> dict:
        """The run's last poses, as the objectives, the trace's end line and the summary have them."""
        return {"pose_est": self.est.as_dict() if self.est else None,
                "pose_true": self.truth.as_dict() if self.truth else None}

    def _close(self) -> None:
        self._cleanup("the tree's shutdown()", self.tree.shutdown)
        for m in self.robot.modules.values():
            self._cleanup(f"{_module(m)} close()", m.close)

    def _cleanup(self, what: str, fn):
        """One cleanup step; what it returns, or None when it raised. A problem is one
        line in the run's errors (the CLI prints them), naming what raised, and the
        cleanup goes on: the motors must stop and the trace must end whatever one step does."""
        try:
            self.signals.armed = True  # a signal now skips this step; between two, it waits
            return fn()
        except KeyboardInterrupt as exc:  # a second Ctrl-C or a SIGTERM: skip this step
            problem = str(exc) or "interrupted (Ctrl-C)"
        except Exception as exc:
            problem = f"{type(exc).__name__}: {exc}"
            if what.startswith("the tree") and _origin(exc) != "the tree":
                what = f"{_origin(exc)} in {what}"
        finally:
            self.signals.armed = False
        line = f"cleanup: {what}: {problem}"
        if line not in self.errors:
            self.errors.append(line)
        return None

    def _fail(self, reason: str, error: bool = False) -> None:
        self.status, self.reason = Status.FAILURE, reason
        if error:
            self.errors.append(reason)

    def run(self) -> RunResult:
        self._build()
        # a wall-clock loop at real-time priority where allowed: nothing else on the machine delays it
        self.scheduling, normal = (raise_priority(self.config.control.realtime_priority)
                                   if isinstance(self.clock, (PacedClock, WallClock)) else (None, None))
        try:
            self.signals.install()
            self._start()
            while True:
                self._cycle()
        except _Ended as end:
            self.status, self.reason = end.status, end.reason
        except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM (Stopped)
            self.interrupted = True
            self._fail(str(exc) or "interrupted (Ctrl-C)")
        except IStallionError as exc:
            self._fail(str(exc), error=True)
        except Exception as exc:  # a behaviour raised: the mission fails, the robot stops
            self._fail(f"{type(exc).__name__} in {_origin(exc)}: {exc}", error=True)
        finally:
            self.signals.armed = False  # from here a signal only skips the cleanup step it comes in
            try:  # every step of these catches its own problems (_cleanup)
                self._shutdown()
            finally:
                try:
                    self._close()
                finally:  # after the close: a SIGTERM while closing skips a step, not the rest
                    self.signals.restore()
                    restore_priority(normal)
        return self._result()

    def _result(self) -> RunResult:
        history = self.recorder.history
        history["stats"] = self.stats
        return RunResult(status=self.status.name, reason=self.reason, sim_time_s=round(self.end_time, 6),
                         wall_time_s=time.perf_counter() - self.wall0, ticks=self.ticks, cycles=self.cycle,
                         **self._final_poses(), stats=self.stats,
                         localization=self.robot.localization, history=history, errors=self.errors,
                         overruns=self.clock.overruns,
                         started=self.started, start_known=self.start_known, interrupted=self.interrupted,
                         coverage=self.coverage.report(), results=dict(self.robot.results),
                         scheduling=self.scheduling,
                         faults=self.faults.struck if self.faults is not None else None,
                         objectives=self.judged, tree_reason=self.tree_reason, facts=self.facts,
                         time_limit=limit.record() if (limit := time_limit_of(self.root)) else None)


def _tick_tree(tree, root, coverage: CoverageVisitor) -> None:
    """What BehaviourTree.tick does when no visitor is a full one (a run has one visitor, the
    coverage counter), without its second pass over the whole tree that only full visitors
    need: the handlers before, the visitors told of each node the tick yields (what
    node.visit(v) does), the handlers after."""
    visitors = tree.visitors
    for handler in tree.pre_tick_handlers:
        handler(tree)
    for v in visitors:
        v.initialise()
    if len(visitors) == 1 and visitors[0] is coverage:  # the usual case: its run() in one loop
        coverage.count(root.tick())
    else:   # (no visitor: what root.tick_once() does)
        for node in root.tick():
            for v in visitors:
                v.run(node)
    for v in visitors:
        v.finalise()
    for handler in tree.post_tick_handlers:
        handler(tree)
    tree.count += 1


def _reason(root, status) -> str:
    """Why the run ended: the node that really failed, with its own feedback. Under a time
    limit: the mission's own reason, or the limit's and what on_timeout did."""
    limit = time_limit_of(root)
    if limit is not None and limit.hit_at is None:
        return _reason(root.mission_root, root.mission_root.status)
    if limit is not None and root.on_timeout is not None:
        fallback = root.on_timeout
        then = (f"on_timeout '{fallback.name}' succeeded" if fallback.status == Status.SUCCESS
                else f"on_timeout: {_reason(fallback, fallback.status)}")
        return f"{limit.feedback_message}; then {then}"
    if status == Status.SUCCESS:
        return "mission complete"
    if status != Status.FAILURE:
        return status.name.lower()
    culprit, attempts = _culprit(root)
    fb = f": {culprit.feedback_message}" if culprit.feedback_message else ""
    if isinstance(culprit, ClockTimeout):  # its child did not fail: the timeout stopped it
        fb += f" with '{culprit.decorated.name}' still running"
    if attempts:
        fb += f" (after {attempts} attempt{'s' if attempts > 1 else ''})"
    return f"'{culprit.name}' failed{fb}"


def _culprit(root):
    """The deepest node on the failing branch that failed last, and how many attempts
    a retry on the way gave it (0: no retry).

    From the root down through failed nodes: a composite's failed child ticked last
    (a fallback's last child, a sequence's failing one, a parallel's), a decorator's
    child when it failed too. A decorator that failed on its own (a timeout that
    stopped its running child, a guard) is the culprit itself. Going down, not
    searching the whole tree, keeps out a check that failed inside a branch that
    then succeeded."""
    node, attempts = root, 0
    while True:
        if isinstance(node, py_trees.decorators.Retry):
            attempts = node.num_failures
        kids = node.children if isinstance(node, py_trees.composites.Composite) else (
            [node.decorated] if isinstance(node, py_trees.decorators.Decorator) else [])
        failed = [c for c in kids if c.status == Status.FAILURE]
        if not failed:
            return node, attempts
        node = failed[-1]


def _origin(exc: BaseException) -> str:
    """Which behaviour raised: the innermost frame whose `self` is a behaviour."""
    tb = exc.__traceback__
    found = "the tree"
    while tb is not None:
        me = tb.tb_frame.f_locals.get("self")
        if isinstance(me, py_trees.behaviour.Behaviour):
            found = f"'{me.name}'"
        tb = tb.tb_next
    return found


def _module(m) -> str:
    """A module as messages name it: its role and implementation."""
    return f"{m.ROLE} '{m.NAME}'"


class _GivenValues:
    """The values the objectives' `${key}` bounds read: what was last given to each key from
    outside the tree (the mission, the world, the instructions, a ground station between two
    ticks), not what the tree's own nodes wrote (a `fire` counting `balls` down). Tree hooks
    only when there are such keys, so other runs tick as before."""

    def __init__(self, tree, keys: list):
        self.keys = ["/" + k for k in dict.fromkeys(keys)]
        self.given = {k: Blackboard.storage.get(k) for k in self.keys}
        self.after = dict(self.given)   # each key's value after the last tick
        if tree is not None and self.keys:
            tree.add_pre_tick_handler(self._before)
            tree.add_post_tick_handler(self._after)

    def _before(self, tree) -> None:
        storage = Blackboard.storage
        for k in self.keys:
            v = storage.get(k)
            if not same_value(self.after[k], v):   # written between two ticks: from outside
                self.given[k] = v

    def _after(self, tree) -> None:
        storage, after = Blackboard.storage, self.after
        for k in self.keys:
            after[k] = kept_value(storage.get(k))

    def values(self) -> dict:
        return {k.lstrip("/"): v for k, v in self.given.items() if v is not None}


class _Signals:
    """Ctrl-C and SIGTERM during one run. While the run goes (`armed`), they end it at
    once (KeyboardInterrupt, Stopped); once it winds down, one only skips the cleanup
    step it comes in (Runner._cleanup arms them for each step), never the rest.
    Ctrl-C is handled only where Python's default handler is in place (a caller that
    set its own, such as a sweep's worker, keeps it)."""

    def __init__(self):
        self.armed = True
        self.old: dict = {}

    def install(self) -> None:
        self.armed = True
        try:
            if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
                self.old[signal.SIGINT] = signal.signal(signal.SIGINT, self._on_int)
            self.old[signal.SIGTERM] = signal.signal(signal.SIGTERM, self._on_term)
        except ValueError:  # not the main thread: the caller handles its own signals
            pass

    def _on_int(self, signum, frame):
        if self.armed:
            raise KeyboardInterrupt

    def _on_term(self, signum, frame):
        if self.armed:
            raise Stopped("stopped by SIGTERM")

    def restore(self) -> None:
        for sig, old in self.old.items():
            try:
                signal.signal(sig, old)
            except (ValueError, TypeError):
                pass
        self.old = {}

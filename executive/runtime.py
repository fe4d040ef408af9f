"""The control loop: read sensors → services → tick the tree (at its own
rate) → apply motor commands → advance the clock. Whatever happens, the
motors stop and the trace is closed.
"""
from __future__ import annotations

import signal
import time
import traceback
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.blackboard import Blackboard
from py_trees.common import Status

from .clock import SimClock, WallClock
from .config import RobotConfig
from .driver import OnSimulatedWorld
from .errors import IStallionError
from .mission import Mission
from .modules import SERVICE_ORDER
from .robot import MOTORS, Robot
from .trace import VERSION as TRACE_VERSION, ChangeTracker, Trace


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

    @property
    def success(self) -> bool:
        return self.status == "SUCCESS"


_ZERO = {m: 0.0 for m in MOTORS}


class _Stop(Exception):
    """Raised from a signal handler to leave the loop at once."""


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
    for k, v in robot.driver.map_hints().items():
        if k in values:
            values[k] = v
    values.update(initial or {})
    for k, v in values.items():
        Blackboard.set("/" + k, v)
    return values


class Runner:
    def __init__(self, mission: Mission, config: RobotConfig, *, trace_path: str | None = None,
                 initial: dict | None = None, overrides: dict | None = None,
                 realtime: bool = False, seed: int | None = None, max_time_s: float | None = None,
                 instructions=None, world_driver=None):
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
        self.stop_reason: str | None = None
        self.robot: Robot | None = None

    def request_stop(self, reason: str) -> None:
        """Stop the run at the next cycle (emergency stop, a ground station)."""
        self.stop_reason = reason

    def run(self) -> RunResult:
        wall0 = time.perf_counter()
        trace = Trace.open(self.trace_path)
        Blackboard.clear()
        root = self.mission.build()
        cfg = self.config
        driver_cls = cfg.modules["driver"].cls
        simulated = driver_cls.SIMULATED or self.world_driver is not None
        clock = SimClock() if simulated and not self.realtime else WallClock()
        robot = build_robot(cfg, clock, overrides=self.overrides, world_driver=self.world_driver,
                            emit=lambda kind, **data: trace.write({"type": "event", "t": clock.now(),
                                                                   "kind": kind, **data}))
        robot.runner = self
        self.robot = robot
        tree = py_trees.trees.BehaviourTree(root)
        tracker = ChangeTracker(root, Blackboard.storage)
        period = cfg.control.period_s
        tick_every = cfg.control.tick_every
        services = sorted((m for m in robot.modules.values() if m.SERVICE),
                          key=lambda m: SERVICE_ORDER.index(m.ROLE) if m.ROLE in SERVICE_ORDER else 99)
        # each service with how many control cycles apart it runs (rate_hz 0: every cycle)
        service_calls = [(m.update, max(1, round(1.0 / (cfg.modules[m.ROLE].rate_hz * period)))
                          if cfg.modules[m.ROLE].rate_hz > 0 else 1) for m in services]
        history = {"true": [], "est": []}
        status, reason, errors = Status.INVALID, "", []
        cycle = ticks = 0
        old_handlers = _install_signal_handlers()
        driver = robot.driver
        applied: dict = {}
        started = False  # the driver came up; a failure before is a setup problem (bad input)
        try:
            trace.write({"type": "start", "version": TRACE_VERSION, "mission": self.mission.name, "robot": cfg.name,
                         "seed": self.seed, "period_s": period, "tick_every": tick_every,
                         "simulated": bool(clock.simulated),
                         "nodes": [[n.name, type(n).__name__, n.parent.name if n.parent else None]
                                   for n in root.iterate()]})
            driver.start()
            started = True
            initial = prepare_blackboard(self.mission, robot, self.initial)
            if self.instructions is not None and robot.has("link"):
                robot.module("link").deliver(self.instructions)
            trace.write({"type": "event", "t": 0.0, "kind": "blackboard", "values": initial})
            tree.setup(robot=robot)
            has_odometer = robot.has("odometer")
            while True:
                frame = driver.read()
                robot.frame = frame
                now = clock.now()
                for update, n in service_calls:
                    if n == 1 or cycle % n == 0:
                        update(frame, now)
                if self.stop_reason is None and robot.estop_reason is not None:
                    self.stop_reason = f"emergency stop: {robot.estop_reason}"
                if self.stop_reason is not None:
                    status, reason = Status.FAILURE, self.stop_reason
                    break
                if robot.paused:
                    if applied != _ZERO:
                        driver.command(_ZERO)
                        applied = dict(_ZERO)
                elif cycle % tick_every == 0:
                    if tree.visitors or tree.pre_tick_handlers or tree.post_tick_handlers:
                        tree.tick()
                    else:  # nothing watches the tick: skip BehaviourTree's per-node visitor pass
                        root.tick_once()
                        tree.count += 1
                    ticks += 1
                    status = root.status
                    changes = tracker.node_changes()
                    bb = tracker.bb_changes()
                    est = robot.pose if has_odometer else None
                    truth = driver.true_pose()
                    # the trace's poses are also the picture's path: one sample per tick
                    e = tr = None
                    if est is not None:
                        e = (est.x_cm, est.y_cm, est.theta_deg)
                        history["est"].append([now, *e])
                    if truth is not None:
                        tr = (truth.x_cm, truth.y_cm, truth.theta_deg)
                        history["true"].append([now, *tr])
                    for ev in driver.drain_events():
                        trace.write({"type": "event", "t": now, **ev})
                    trace.write_tick(ticks, now, changes, bb, e, tr)
                    if status != Status.RUNNING:
                        reason = _reason(root, status)
                        break
                if not robot.paused:
                    # only what changed: a motor not named keeps its last command
                    changed = {m: v for m, v in robot.commands.items() if applied.get(m) != v}
                    if changed:
                        driver.command(changed)
                        applied.update(changed)
                driver.advance(period)
                clock.advance(period)
                cycle += 1
                if now >= self.max_time_s:
                    status, reason = Status.FAILURE, f"time limit of {self.max_time_s:g} s reached"
                    break
        except _Stop as exc:
            status, reason = Status.FAILURE, str(exc)
        except KeyboardInterrupt:
            status, reason = Status.FAILURE, "interrupted (Ctrl-C)"
        except IStallionError as exc:
            status, reason = Status.FAILURE, str(exc)
            errors.append(str(exc))
        except Exception as exc:  # a behaviour raised: the mission fails, the robot stops
            where = _origin(exc)
            status, reason = Status.FAILURE, f"{type(exc).__name__} in {where}: {exc}"
            errors.append(reason)
        finally:
            _safe(driver.stop_all)
            _safe(lambda: root.stop(Status.INVALID) if root.status == Status.RUNNING else None)
            _safe(lambda: driver.command(_ZERO))
            _safe(driver.stop_all)
            now = clock.now()
            _sample(history, now, robot if robot.has("odometer") else None, driver)
            for ev in _safe(driver.drain_events) or []:
                trace.write({"type": "event", "t": now, **ev})
            stats = _safe(driver.stats) or {}
            est = robot.pose if robot.has("odometer") else None
            truth = driver.true_pose()
            for m in robot.modules.values():
                _safe(lambda m=m: m.finish(status.name, reason))
            trace.write({"type": "end", "t": now, "status": status.name, "reason": reason,
                         "ticks": ticks, "stats": stats})
            trace.close()
            _restore_signal_handlers(old_handlers)
            _safe(tree.shutdown)
            for m in robot.modules.values():
                _safe(m.close)
        history["stats"] = stats
        return RunResult(status=status.name, reason=reason, sim_time_s=round(now, 6),
                         wall_time_s=time.perf_counter() - wall0, ticks=ticks, cycles=cycle,
                         pose_est=est.as_dict() if est else None,
                         pose_true=truth.as_dict() if truth else None, stats=stats,
                         localization=robot.localization, history=history, errors=errors,
                         overruns=getattr(clock, "overruns", 0), started=started)


def _sample(history, now, robot, driver) -> None:
    truth = driver.true_pose()
    if truth is not None:
        history["true"].append([now, truth.x_cm, truth.y_cm, truth.theta_deg])
    if robot is not None:
        p = robot.pose
        history["est"].append([now, p.x_cm, p.y_cm, p.theta_deg])


def _reason(root, status) -> str:
    """The deepest node that failed, with its feedback, as the reason."""
    if status == Status.SUCCESS:
        return "mission complete"
    # iterate() visits children before their parents: the first failure found
    # is the deepest one, whose feedback says why
    culprit = next((n for n in root.iterate() if n.status == Status.FAILURE), None)
    if culprit is None:
        return status.name.lower()
    fb = f": {culprit.feedback_message}" if culprit.feedback_message else ""
    return f"'{culprit.name}' failed{fb}"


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


def _safe(fn):
    try:
        return fn()
    except Exception:  # cleanup must go on whatever one step does
        traceback.print_exc(limit=1)
        return None


def _install_signal_handlers():
    def on_term(signum, frame):
        raise _Stop("stopped by SIGTERM")

    try:
        return signal.signal(signal.SIGTERM, on_term)
    except ValueError:  # not the main thread: the caller handles its own signals
        return None


def _restore_signal_handlers(old) -> None:
    if old is not None:
        try:
            signal.signal(signal.SIGTERM, old)
        except ValueError:
            pass

"""The contract of every robot role: one abstract class per role.

A robot config picks one implementation per role (`pathfinder: {use: astar}`).
An implementation subclasses its role's class here and provides every
abstract member; the registry refuses one that does not, naming what is
missing. Consumers (behaviours, other modules) use only what the role's class
declares, so any implementation can stand in for any other.

Units everywhere: centimetres, degrees (heading 0 = +y, clockwise positive,
[0, 360)), seconds of the executive clock, motor speeds in degrees per second
of the motor shaft. Points are `(x_cm, y_cm)` in the field frame unless a
docstring says tiles.

Routines: the localizers drive the robot through several control cycles. They
hand back a *routine*, a generator a behaviour advances once per tick with
`next()`; it yields while the work goes on, returns its result
(`StopIteration.value`) when done, and raises `LocalizationError` when it
cannot finish. Closing it (`gen.close()`) runs its clean-up.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar, Generator, Optional

from .errors import IStallionError
from .frame import SensorFrame
from .geometry import Pose
from .modules import Module

Point = tuple[float, float]
Routine = Generator[None, None, Any]


class LocalizationError(IStallionError):
    """A localization routine cannot finish; the message says why."""


# -- services (updated every control cycle) --------------------------------------

class Odometer(Module, ABC):
    """The pose estimate from the drive-wheel tachometers (a service).

    `pose` is what the robot believes; localizers and the corrector replace it
    with `set_pose`. `travel_cm` is the signed distance the axle centre has
    travelled since the run started (forward positive), for consumers that
    measure progress.
    """

    ROLE: ClassVar[str] = "odometer"
    SERVICE: ClassVar[bool] = True

    @property
    @abstractmethod
    def pose(self) -> Pose:
        """The current estimate, field frame."""

    @abstractmethod
    def set_pose(self, pose: Pose) -> None:
        """Replace the estimate (a localization, a correction, a known start)."""

    @property
    @abstractmethod
    def travel_cm(self) -> float:
        """Signed centre travel since the run started, cm."""


class OdometryCorrector(Module, ABC):
    """Corrects the odometer from gridlines while the robot drives (a service).

    Behaviours that move the robot in ways the corrector must not read (a
    localization turning on a crossing) pause it under their own name and
    resume it when they end; it is active only when no one holds it paused.
    """

    ROLE: ClassVar[str] = "odometry_corrector"
    SERVICE: ClassVar[bool] = True

    @property
    @abstractmethod
    def active(self) -> bool:
        """True when enabled and not paused by anyone."""

    @abstractmethod
    def pause(self, owner: str) -> None:
        """Stop correcting until `owner` resumes (owners nest)."""

    @abstractmethod
    def resume(self, owner: str) -> None:
        """Release `owner`'s pause."""

    def uncorrected(self, pose: Pose) -> Pose:
        """`pose` (an estimate of now) with this corrector's corrections undone: what the
        odometer alone would hold, since the pose was last set from outside (a
        localization, `set_pose`). A corrector that has not corrected returns `pose`."""
        return pose


class UltrasonicFilter(Module, ABC):
    """The filtered front ultrasonic distance (a service).

    `distance_cm` is None until the filter has a value. `count` goes up by
    one with every new filtered value, so a consumer can wait for a fresh one;
    `window` is how many raw readings one value spans (a consumer that moved
    waits `window` values to flush old readings).
    """

    ROLE: ClassVar[str] = "ultrasonic_filter"
    SERVICE: ClassVar[bool] = True

    @property
    @abstractmethod
    def distance_cm(self) -> Optional[float]:
        """The latest filtered distance, cm (255 or more: no echo)."""

    @property
    @abstractmethod
    def count(self) -> int:
        """Filtered values produced so far."""

    @property
    @abstractmethod
    def window(self) -> int:
        """Raw readings behind one filtered value."""


@dataclass(frozen=True)
class LineCrossing:
    """One colour sensor's complete pass over a gridline: entry and exit at the
    level midway between floor and line (executive clock, s)."""

    t_enter: float
    t_exit: float
    darkest: float          # the lowest reading seen on the line

    @property
    def t_centre(self) -> float:
        return 0.5 * (self.t_enter + self.t_exit)

    @property
    def duration(self) -> float:
        return self.t_exit - self.t_enter


class ColourFilter(Module, ABC):
    """The two filtered colour sensors, `left` and `right` (a service).

    Reflected light: floor about 50, gridline about 15. Besides the values it
    detects gridline crossings, numbered in order (`line_count`), so a
    consumer remembers a serial and asks for the crossings since.
    """

    ROLE: ClassVar[str] = "colour_filter"
    SERVICE: ClassVar[bool] = True
    SIDES: ClassVar[tuple[str, str]] = ("left", "right")

    @abstractmethod
    def value(self, side: str) -> Optional[float]:
        """The latest filtered reading of one sensor, or None before the first."""

    @abstractmethod
    def on_line(self, side: str) -> bool:
        """True while that sensor is over a line."""

    @property
    @abstractmethod
    def count(self) -> int:
        """Filtered values produced so far (per sensor pair)."""

    @property
    @abstractmethod
    def window(self) -> int:
        """Raw readings behind one filtered value."""

    @property
    @abstractmethod
    def line_count(self) -> int:
        """Serial of the latest crossing (0 before any)."""

    @abstractmethod
    def crossings_since(self, serial: int) -> list[tuple[int, str, LineCrossing]]:
        """Crossings after `serial`, oldest first: (serial, side, crossing)."""


# -- motion -----------------------------------------------------------------------------

class Motion(ABC):
    """A controller the navigator hands out: stepped once per tick."""

    @abstractmethod
    def step(self, pose: Pose) -> tuple[float, float, bool]:
        """Wheel speeds (left, right °/s) for this tick, and whether it is done."""


class Leg(Motion):
    """A straight drive to a point (the navigator turns first when it must)."""

    @property
    @abstractmethod
    def driving(self) -> bool:
        """True once the initial turn is over and the robot drives."""

    @abstractmethod
    def remaining_cm(self, pose: Pose) -> float:
        """Distance left to the leg's end, cm."""


class Navigator(Module, ABC):
    """Drives to a point and turns to a heading (closed loop on the odometer)."""

    ROLE: ClassVar[str] = "navigator"

    @abstractmethod
    def leg(self, start: Point, target: Point) -> Leg:
        """A controller for one straight leg from start to target (cm)."""

    @abstractmethod
    def turn(self, heading_deg: float) -> Motion:
        """A controller that turns on the spot to a heading."""


class Pathfinder(Module, ABC):
    """Turns a target into waypoints across the field.

    `field_tiles` is the field's size (the mission gives it, `set_field`).
    `plan` returns the waypoints (cm) after `start`, ending at `target`, or
    None with the reason in `last_reason`. A pathfinder that plans on an
    occupancy grid exposes it as `grid` (an avoider may add what it detects
    to it); others leave it None. `order` is the axis order of axis-by-axis
    planners ("xy" / "yx"), None for the others; `with_order` gives a planner
    like this one with another order. `tile_step_cm` is the spacing of
    per-tile waypoints where the planner makes them, else None.
    """

    ROLE: ClassVar[str] = "pathfinder"

    @property
    @abstractmethod
    def field_tiles(self) -> tuple[int, int]:
        """The field size in tiles (nx, ny)."""

    @abstractmethod
    def set_field(self, field_tiles: tuple[int, int]) -> None:
        """The field size the mission gives (map information)."""

    @abstractmethod
    def plan(self, start: Point, target: Point) -> Optional[list[Point]]:
        """Waypoints (cm) from start to target, or None (see `last_reason`)."""

    last_reason: str = ""
    grid: Any = None

    @property
    def order(self) -> Optional[str]:
        return None

    @property
    def tile_step_cm(self) -> Optional[float]:
        return None

    def with_order(self, order: str) -> "Pathfinder":
        """This planner with another axis order (planners without one return themselves)."""
        return self

    def set_no_go(self, zones: list) -> None:
        """The no-go zones paths must keep clear of (the blackboard's `no_go`: a mission's, or a
        ground station's fence upload), in the field frame, cm: a list of
        `{"circle": {"center": [x, y], "radius_cm": r}}` or `{"polygon": [[x, y], ...]}` (≥ 3
        vertices); [] for none. A planner that honours them keeps its clearance (half the
        robot's width plus a margin) from each, and `plan` returns None with `last_reason`
        for a target inside one. Raises ValueError, saying which zone, for a malformed one.
        This default ignores them: the navigation behaviours still refuse a path that enters one."""


@dataclass
class Situation:
    """What an avoider knows when the pilot meets an obstacle."""

    pose: Pose
    goal: Point                # where the detour must lead (cm)
    distance_cm: float         # the filtered ultrasonic distance to the obstacle
    pathfinder: Pathfinder     # the robot's pathfinder
    sensor_offset_cm: float    # the ultrasonic sensor ahead of the axle centre


class Maneuver(ABC):
    """A reactive detour (follow the obstacle's edge), stepped once per tick."""

    gave_up: bool = False      # set when the maneuver cannot get round

    @abstractmethod
    def step(self, pose: Pose, reading: Optional[float]) -> tuple[float, float, bool]:
        """Wheel speeds (°/s) from the pose and the raw ultrasonic reading, and done."""


@dataclass
class Detour:
    """An avoider's answer: new waypoints, a maneuver, or why there is no way."""

    path: Optional[list[Point]] = None   # waypoints (cm) ending at the goal
    maneuver: Optional[Maneuver] = None
    reason: str = ""                     # why there is no way round (both None)

    @property
    def possible(self) -> bool:
        return self.path is not None or self.maneuver is not None


class ObstacleAvoider(Module, ABC):
    """Plans round an obstacle the pilot detected."""

    ROLE: ClassVar[str] = "obstacle_avoider"

    @abstractmethod
    def detour(self, situation: Situation) -> Detour:
        """A way round, or a Detour with only a reason."""


class Trip(ABC):
    """A pilot's journey along a plan, stepped once per tick.

    `status` is RUNNING until the trip ends in SUCCESS or FAILURE (`reason`
    says why); `goal` is the waypoint being driven to (cm), None between legs.
    """

    status: Any
    reason: str = ""

    @property
    @abstractmethod
    def goal(self) -> Optional[Point]:
        """The current waypoint, cm."""

    @abstractmethod
    def step(self, pose: Pose, frame: SensorFrame, now: float) -> tuple[float, float]:
        """Wheel speeds (°/s) for this tick."""


class Pilot(Module, ABC):
    """Follows a plan leg by leg, watching the ultrasonic for obstacles."""

    ROLE: ClassVar[str] = "pilot"

    @abstractmethod
    def trip(self, plan: list[tuple[Point, bool]], avoid: bool = True) -> Trip:
        """A trip along `plan`: (waypoint cm, True when it is a goal the trip must
        reach rather than pass); `avoid` False fails at an obstacle instead."""


# -- localization -------------------------------------------------------------------------

class UltrasonicLocalizer(Module, ABC):
    """Heading and rough position from the two corner walls (falling or
    rising edge of the ultrasonic as the robot turns)."""

    ROLE: ClassVar[str] = "ultrasonic_localizer"

    @property
    @abstractmethod
    def timeout_s(self) -> float:
        """How long its routines may take together, s."""

    @abstractmethod
    def heading_routine(self, robot, edge: str = "falling", corner: int = 0) -> Routine:
        """Sweep both ways and correct the odometer's heading for the corner."""

    @abstractmethod
    def position_routine(self, robot, corner: int = 0, field_size=(12, 12)) -> Routine:
        """Measure the distances to both walls and set the rough position."""


class LightLocalizer(Module, ABC):
    """Position and heading from a full turn over a gridline crossing."""

    ROLE: ClassVar[str] = "light_localizer"

    @property
    @abstractmethod
    def timeout_s(self) -> float:
        """How long its routine may take, s."""

    @abstractmethod
    def localize_routine(self, robot, crossing_cm: Point, move: bool = True) -> Routine:
        """Drive to the crossing (unless `move` is False), turn, set the odometer;
        the routine's result is the new Pose."""


# -- the launcher --------------------------------------------------------------------------

class Magazine(ABC):
    """The balls the launcher still holds."""

    @property
    @abstractmethod
    def count(self) -> int:
        """Balls left."""

    @property
    def empty(self) -> bool:
        return self.count <= 0

    @abstractmethod
    def take(self) -> int:
        """One ball has been fired: returns the balls left (raises when empty)."""


class ShotRun(ABC):
    """One load-and-fire sequence, stepped once per control cycle."""

    @property
    @abstractmethod
    def done(self) -> bool:
        """True when the sequence finished (or failed)."""

    @abstractmethod
    def step(self, tacho: dict, now: float) -> tuple[dict, bool, str]:
        """Launcher motor speeds (°/s by motor name), finished, and an error text
        ('' while all is well)."""

    @property
    def note(self) -> str:
        """What the shot is doing out of the ordinary (e.g. retrying a jammed step); '' if nothing."""
        return ""


class BallLauncher(Module, ABC):
    """Loads and fires balls; counts what is left in its magazine.

    Fire through `salvo(count)`: both the `fire` behaviour and a ground
    station's fire command do, so one piece of code loads, cocks, fires and
    counts the magazine.
    """

    ROLE: ClassVar[str] = "ball_launcher"

    @property
    @abstractmethod
    def magazine(self) -> Magazine:
        """The balls left."""

    @abstractmethod
    def load_magazine(self, count: int) -> None:
        """The robot carries this many balls (map information)."""

    @property
    @abstractmethod
    def range_cm(self) -> float:
        """How far a ball flies, cm."""

    @abstractmethod
    def aim_heading(self, pose: Pose, target_cm: Point) -> float:
        """The heading (deg) the robot must face to hit the target."""

    @abstractmethod
    def shot(self, tacho: dict, now: float) -> ShotRun:
        """Start one load-and-fire sequence from the launcher motors' tachometers."""

    def salvo(self, count: int, balls: Optional[int] = None) -> "Salvo":
        """Fire `count` balls (-1: every ball); `balls`, when given, is how many
        the robot carries (the blackboard's map information) and reloads the magazine."""
        if balls is not None:
            self.load_magazine(balls)
        return Salvo(self, self.magazine.count if count < 0 else count)


class Salvo:
    """Fires `count` balls, one shot after another, stepped once per cycle.

    `step` returns the launcher motors' speeds and, on the cycle a shot
    completes, the balls left (else None). `error` is set when a shot fails;
    `empty` says the magazine ran out before `count` were fired.
    """

    def __init__(self, launcher: BallLauncher, count: int):
        self.launcher = launcher
        self.count = count
        self.fired = 0
        self.error = ""
        self._shot: Optional[ShotRun] = None

    @property
    def done(self) -> bool:
        return self.fired >= self.count

    @property
    def empty(self) -> bool:
        """No shot under way and no ball left for the next one."""
        return self._shot is None and self.launcher.magazine.empty

    def step(self, tacho: dict, now: float) -> tuple[dict, Optional[int]]:
        if self._shot is None:
            self._shot = self.launcher.shot(tacho, now)
        speeds, done, error = self._shot.step(tacho, now)
        if error:
            self._shot, self.error = None, error
            return speeds, None
        if not done:
            return speeds, None
        self._shot = None
        self.fired += 1
        return speeds, self.launcher.magazine.take()

    @property
    def note(self) -> str:
        """The shot under way's note (ShotRun.note); '' between shots."""
        return self._shot.note if self._shot is not None else ""

    def abandon(self) -> None:
        """Give the shot under way up (the caller stops the launcher motors)."""
        self._shot = None


# -- the link ----------------------------------------------------------------------------

class Link(Module, ABC):
    """A ground-station link (a service).

    It lands the ground station's parameters on the blackboard, turns its
    commands into `robot.pause()` / `resume()` / `emergency_stop()` /
    `request_stop()`, and reports the pose. What behaviours ask of it:
    whether the ground station said start, which mission item is current,
    and jumps the ground station asked for.
    """

    ROLE: ClassVar[str] = "link"
    SERVICE: ClassVar[bool] = True

    def begin(self, blackboard: dict) -> None:
        """The run's initial blackboard values, in the mission's key order,
        before the first cycle (a link makes its parameters from them)."""

    @abstractmethod
    def deliver(self, instructions) -> None:
        """Send an instructions file through the link as a ground station
        would (`istallion sim --instructions` with a link in the config)."""

    @abstractmethod
    def started(self) -> bool:
        """True once the ground station has said start."""

    def note_waiting(self) -> None:
        """A behaviour is waiting for the start (the link may say so)."""

    def take_jump(self) -> Optional[int]:
        """A mission item the ground station asked to jump to, once; else None."""
        return None

    def impair(self, lost: bool, delay_s: float) -> None:
        """A link fault (executive/faults.py), from now on: while `lost` nothing arrives and
        nothing is sent; with `delay_s` both ways arrive that late; (False, 0) ends it.
        A link that cannot be impaired ignores it."""

    def jump_pending(self) -> bool:
        """True while a jump is asked for and not yet taken."""
        return False

    def set_current(self, seq: int) -> None:
        """The mission item now being carried out."""

    def item_reached(self, seq: int) -> None:
        """A mission item is done."""


# -- drivers ------------------------------------------------------------------------------

class Driver(Module, ABC):
    """What every driver does: the robot's motors and sensors.

    Motors are `left`, `right` (drive) and `m1`, `m2` (launcher: m1 loads
    counter-clockwise and fires clockwise, m2 cocks). Speeds are °/s of the
    motor shaft; positive turns the wheel forward (for m1: clockwise).
    Drivers know nothing of behaviours.
    """

    ROLE: ClassVar[str] = "driver"

    def start(self) -> None:
        """Open the devices; raise DriverError naming the port on a problem."""

    @abstractmethod
    def read(self) -> SensorFrame:
        """Latest sensor values and tachometer counts."""

    @abstractmethod
    def command(self, speeds: dict[str, float]) -> None:
        """Set motor speeds (°/s); a motor not named keeps its last command."""

    @abstractmethod
    def stop_all(self) -> None:
        """Stop every motor now. Safe to call at any time, repeatedly."""

    def drain_events(self) -> list[dict]:
        """Events since the last call (for the trace), e.g. a stalled motor."""
        return []

    def stats(self) -> dict:
        """Counts for the summary."""
        return {}


class SimulatedDriver(Driver):
    """A simulator: it owns the clock (the loop advances it) and knows the truth."""

    # settings a sweep trial sets (e.g. a random layout), applied under the user's --set
    SWEEP_SETTINGS: ClassVar[dict] = {}

    @abstractmethod
    def advance(self, dt: float) -> None:
        """Step the world by dt seconds."""

    @abstractmethod
    def true_pose(self) -> Pose:
        """Ground truth."""

    def map_hints(self) -> dict:
        """Blackboard values the world knows (start corner, field size, …)."""
        return {}

    def start_pose(self) -> Optional[Pose]:
        """Where the world says the robot starts, when it fixes that (a field's
        `start: {pose: …}`: the nominal pose, whatever placement error the world
        then adds), else None. The loop starts the odometer there, so a mission
        that does not localize still knows where it is."""
        return None

    def layout(self) -> dict:
        """The world's layout as plain data for pictures (a sweep's end poses), in cm:
        {"size_cm": [w, h], "obstacles": [{"circle": [x, y, r]} | {"polygon": [[x, y], ...]}],
        "targets": [[x, y, r]], ...}; {} when unknown. Not in the trace."""
        return {}

    def write_outputs(self, out_dir: str, history: dict) -> list[str]:
        """Write the simulator's own outputs (a picture); returns their paths."""
        return []

    def simulated_world(self) -> Any:
        """The world a hardware driver can run against (`--fake-sysfs`), or None."""
        return None


class RunsOnSimulatedWorld(ABC):
    """A hardware driver that can run against a simulator's world instead of
    its devices (`istallion sim --fake-sysfs`): the world arrives before
    start(), and advance(dt) moves it."""

    @abstractmethod
    def attach_simulated_world(self, world: Any) -> None:
        """Use this world's motors and sensors behind the real device classes."""

    @abstractmethod
    def advance(self, dt: float) -> None:
        """Move the attached world by dt seconds."""


# role name -> its class, in the order configs and listings show them
ROLE_CLASSES: dict[str, type] = {c.ROLE: c for c in (
    Driver, Link, Odometer, OdometryCorrector, UltrasonicFilter, ColourFilter, Navigator,
    Pathfinder, Pilot, ObstacleAvoider, UltrasonicLocalizer, LightLocalizer, BallLauncher)}

# role -> what it is for (listings)
ROLES: dict[str, str] = {
    "driver": "the robot's hardware or the simulator: motors and sensors",
    "link": "the ground-station link (MAVLink)",
    "odometer": "pose estimate from wheel travel (service)",
    "odometry_corrector": "corrects the odometer from gridlines while driving (service)",
    "ultrasonic_filter": "filters the ultrasonic distance (service)",
    "colour_filter": "filters the two colour sensors (service)",
    "navigator": "drives to a point / turns to a heading",
    "pathfinder": "turns a target into a list of waypoints",
    "pilot": "follows a path, watching for obstacles",
    "obstacle_avoider": "plans around a detected obstacle",
    "ultrasonic_localizer": "heading (and rough position) from the walls",
    "light_localizer": "position and heading from a gridline crossing",
    "ball_launcher": "cock, load and fire",
}
assert set(ROLES) == set(ROLE_CLASSES)

# The order services run in within one cycle: filters before the odometer's
# consumers, the corrector after the odometer it corrects.
SERVICE_ORDER = ("ultrasonic_filter", "colour_filter", "odometer", "odometry_corrector", "link")


def missing_members(cls: type) -> list[str]:
    """The abstract members an implementation leaves out, sorted."""
    return sorted(getattr(cls, "__abstractmethods__", ()))

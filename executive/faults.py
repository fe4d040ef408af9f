"""Fault injection: faults declared in YAML strike a run at the driver boundary (docs/missions.md,
"Fault injection"), so the same file works on the simulator and on a robot's driver.

    faults:
      - kind: ultrasonic_dropout          # what fails (KINDS below, each with its own settings)
        start: {at_s: [20, 60]}           # a time (a number, or [low, high] drawn per run), a node
        duration_s: [1, 3]                #   ({node: NAME, after_s: 1}) or a rate ({rate_per_s: 0.05})
        probability: 1.0                  # the chance a run has this fault at all

The sensor frame is changed after the driver reads it and the motor commands before the
driver gets them; each strike is a `fault` event in the trace (and `fault_end`). Every draw
comes from a generator of the faults' own, seeded from the run's seed: a run with faults is
reproducible, and one without them is exactly the run it was."""
from __future__ import annotations

import random
from dataclasses import dataclass, field

from .errors import SourceError, SourceErrors, sorted_errors
from .frame import SensorFrame
from .includes import not_a_mapping, unknown_top_keys
from .ports import Setting, check_mapping, did_you_mean
from .yamlsrc import Where, load_file, plain, where_item, where_key, where_value

WHEELS = ("left", "right", "both")
# kind: (its settings, what it does)
KINDS = {
    "ultrasonic_dropout": ((), "no echo: the ultrasonic reads 255 cm"),
    "ultrasonic_stuck": ((), "the ultrasonic repeats the reading it had when the fault struck"),
    "ultrasonic_spike": ((Setting("chance", "float", 0.3, description="chance a reading is a spike", min=0.0,
                                  max=1.0),
                          Setting("min_cm", "float", 3.0, "cm", "smallest spike", min=0.0),
                          Setting("max_cm", "float", 255.0, "cm", "largest spike", min=0.0)),
                         "readings replaced at random by values from min_cm to max_cm"),
    "colour_miss": ((Setting("sensor", "str", "both", choices=WHEELS, description="which colour sensor"),
                     Setting("floor", "float", 50.0, description="the floor's reflected light it reads instead")),
                    "a colour sensor misses the lines: it never reads darker than the floor"),
    "wheel_slip": ((Setting("wheel", "str", "both", choices=WHEELS, description="which wheel slips"),
                    Setting("fraction", "float", 0.3, description="how far the tachometer runs ahead of "
                            "the ground (0.3: 30 % more)", min=0.0, max=10.0)),
                   "a wheel slips: its tachometer counts more than the robot moves"),
    "motor_stall": ((Setting("motor", "str", "left", choices=("left", "right", "m1", "m2"),
                             description="which motor"),), "a motor stalls: it does not turn whatever it is told"),
    "motor_weak": ((Setting("motor", "str", "left", choices=("left", "right", "m1", "m2"),
                            description="which motor"),
                    Setting("factor", "float", 0.5, description="the share of the commanded speed it gives",
                            min=0.0, max=1.0)), "a motor is weak: it turns at a fraction of its command"),
    "launcher_jam": ((), "the launcher jams: its motors (m1, m2) do not turn"),
    "sensor_delay": ((Setting("delay_s", "float", 0.2, "s", "how old every reading is", min=0.0, max=10.0),),
                     "the driver answers late (a slow brick agent): every reading is delay_s old"),
    "link_loss": ((), "the ground-station link is lost: nothing arrives, nothing is sent (a robot with a link)"),
    "link_delay": ((Setting("delay_s", "float", 0.5, "s", "how late every message arrives", min=0.0, max=30.0),),
                   "the ground-station link is slow: both ways, every message is delay_s late"),
}
LINK_KINDS = ("link_loss", "link_delay")
TOP = ("faults", "description")
FAULT_KEYS = ("name", "kind", "start", "duration_s", "probability")
START_KEYS = ("at_s", "node", "after_s", "rate_per_s")
NO_ECHO_CM = 255.0


@dataclass(frozen=True)
class Range:
    """A number, or [low, high] drawn uniformly for each run."""

    low: float
    high: float

    def draw(self, rng: random.Random) -> float:
        return self.low if self.low == self.high else rng.uniform(self.low, self.high)


@dataclass(frozen=True)
class FaultSpec:
    """One fault of a file, checked."""

    name: str
    kind: str
    settings: dict
    duration: Range
    probability: float
    at: Range | None = None
    node: str | None = None
    after: float = 0.0
    rate_per_s: float | None = None
    node_where: Where | None = None  # where the file names the node
    where: Where | None = None       # where the fault is in its file


# -- the file -------------------------------------------------------------------------

def load_faults(path: str) -> list[FaultSpec]:
    """A faults file, checked; raises SourceErrors with every problem."""
    try:
        doc = load_file(path)
    except SourceError as exc:
        raise SourceErrors([exc]) from None
    if not isinstance(doc, dict):
        raise SourceErrors([Where(path).error(f"a faults file is a mapping with 'faults' ({not_a_mapping(doc)})")])
    errors = unknown_top_keys(doc, path, TOP)
    items = doc.get("faults")
    if not isinstance(items, list) or not items:
        errors.append((where_value(doc, "faults", path) if "faults" in doc else Where(path)).error(
            "'faults' is a list of faults: - {kind, start, duration_s, ...}"))
        items = []
    specs = [s for k, item in enumerate(items) if (s := _fault(item, where_item(items, k, path), path, errors))]
    names = [s.name for s in specs]
    for k, s in enumerate(specs):
        if s.name in names[:k]:
            errors.append(where_item(items, k, path).error(f"two faults are named '{s.name}': give each a name"))
    if errors:
        raise SourceErrors(sorted_errors(errors))
    return specs


def _fault(item, w: Where, path: str, errors: list) -> FaultSpec | None:
    if not isinstance(item, dict):
        errors.append(w.error("a fault is a mapping: {kind, start, duration_s, ...}"))
        return None
    kind = plain(item.get("kind"))
    if kind not in KINDS:
        at = where_value(item, "kind", path) if "kind" in item else w
        errors.append(at.error(f"unknown fault kind {kind!r}{did_you_mean(str(kind), KINDS)} "
                               f"(known: {', '.join(KINDS)})" if kind is not None else
                               f"a fault needs 'kind' (one of {', '.join(KINDS)})"))
        return None
    ports = (Setting("name", "str", kind), Setting("kind", "str"), Setting("start", "any"),
             Setting("duration_s", "any", 1.0), Setting("probability", "float", 1.0, min=0.0, max=1.0)) + KINDS[kind][0]
    checked = check_mapping(item, ports, path, f"fault '{kind}'", where=w)
    errors.extend(checked.errors)
    # the start and the duration are checked even after a bad setting: every problem at once
    duration = _range(item, "duration_s", path, errors)
    start = _start(item.get("start"), where_value(item, "start", path), path, errors)
    if checked.errors or duration is None or start is None:
        return None
    v = checked.values
    settings = {p.name: v[p.name] for p in KINDS[kind][0]}
    return FaultSpec(v["name"], kind, settings, duration, v["probability"], where=w, **start)


def _range(body: dict, key: str, path: str, errors: list, default: float = 1.0) -> Range | None:
    raw = plain(body.get(key, default))
    ok = _number(raw) and raw >= 0
    if ok:
        return Range(float(raw), float(raw))
    if isinstance(raw, list) and len(raw) == 2 and all(_number(x) and x >= 0 for x in raw) and raw[0] <= raw[1]:
        return Range(float(raw[0]), float(raw[1]))
    errors.append(where_value(body, key, path).error(f"'{key}' is a number ≥ 0 or [low, high] with "
                                                     f"0 ≤ low ≤ high, got {raw!r}"))
    return None


def _number(x) -> bool:
    import math

    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _start(body, w: Where, path: str, errors: list) -> dict | None:
    """{at, node, after, rate_per_s} from `start:`, exactly one of at_s, node, rate_per_s."""
    if not isinstance(body, dict):
        errors.append(w.error("'start' is {at_s: T} or {node: NAME, after_s: T} or {rate_per_s: R}"))
        return None
    for key in body:
        if key not in START_KEYS:
            errors.append(where_key(body, key, path).error(
                f"unknown key '{key}' in start{did_you_mean(str(key), START_KEYS)} (known: {', '.join(START_KEYS)})"))
    given = [k for k in ("at_s", "node", "rate_per_s") if k in body]
    if len(given) != 1:
        errors.append(w.error(f"'start' has exactly one of at_s, node, rate_per_s; got {', '.join(given) or 'none'}"))
        return None
    if given[0] == "at_s":
        at = _range(body, "at_s", path, errors)
        return {"at": at} if at is not None else None
    if given[0] == "node":
        node = plain(body["node"])
        after = plain(body.get("after_s", 0.0))
        if not isinstance(node, str) or not node or not (_number(after) and after >= 0):
            errors.append(w.error("start: 'node' is a node's name and 'after_s' a number ≥ 0"))
            return None
        return {"node": node, "after": float(after), "node_where": where_value(body, "node", path)}
    rate = plain(body["rate_per_s"])
    if not (_number(rate) and 0 < rate <= 100):
        errors.append(where_value(body, "rate_per_s", path).error(f"'rate_per_s' is a number in (0, 100], got {rate!r}"))
        return None
    return {"rate_per_s": float(rate)}


def check_nodes(specs: list[FaultSpec], node_names: list[str], path: str, has_link: bool = True) -> None:
    """Node-started faults must name a node of the mission; link faults need a robot with a link."""
    no_link = [s for s in specs if s.kind in LINK_KINDS and not has_link]
    if no_link:
        raise SourceErrors([s.where.error(f"fault '{s.name}' acts on the ground-station link, and the robot "
                                          "has none (a config with a link: missions/robots/sim-link.yaml)")
                            for s in no_link])
    bad = [s for s in specs if s.node is not None and s.node not in node_names]
    if bad:
        raise SourceErrors([(s.node_where or Where(path)).error(
            f"fault '{s.name}' starts at node '{s.node}', which the mission does not have"
            f"{did_you_mean(s.node, node_names)}") for s in bad])


# -- one run ------------------------------------------------------------------------

@dataclass
class _Active:
    spec: FaultSpec
    until: float
    held: object = None  # what a stuck sensor repeats


@dataclass
class FaultPlan:
    """The faults of one run: drawn from their distributions with the run's seed, then
    applied each cycle (`read`, `commands`); `struck` lists every strike."""

    specs: list[FaultSpec]
    seed: int
    emit: object = None  # robot.event
    struck: list = field(default_factory=list)

    def __post_init__(self):
        self.rng = random.Random(f"faults:{self.seed}")
        self.present = [s for s in self.specs if self.rng.random() < s.probability]
        self.times = {s.name: s.at.draw(self.rng) for s in self.present if s.at is not None}
        self.active: list[_Active] = []
        self.node_started: dict[str, float] = {}
        self.slip = {"left": 0.0, "right": 0.0}
        self.last_tacho: dict = {}
        self.frames: list = []
        self.nodes: dict = {}
        self.link, self.link_state = None, (False, 0.0)

    def watch(self, root, link=None) -> None:
        """The mission's nodes, for faults that start at one; the robot's link (a Link, or
        None), for link faults."""
        wanted = {s.node for s in self.present if s.node is not None}
        self.nodes = {n.name: n for n in root.iterate() if n.name in wanted}
        self.link = link
        self.link_state = (False, 0.0)

    def _due(self, now: float, dt: float) -> list[FaultSpec]:
        running = {a.spec.name for a in self.active}
        due = []
        for s in self.present:
            if s.name in running:
                continue
            if s.at is not None:
                if s.name in self.times and now >= self.times[s.name]:
                    del self.times[s.name]  # a timed fault strikes once
                    due.append(s)
            elif s.node is not None:
                if s.name not in self.node_started and _running(self.nodes.get(s.node)):
                    self.node_started[s.name] = now + s.after
                at = self.node_started.get(s.name)
                if at is not None and now >= at:
                    self.node_started[s.name] = None  # once, the first time the node runs
                    due.append(s)
            elif self.rng.random() < s.rate_per_s * dt:
                due.append(s)
        return due

    def step(self, now: float, dt: float) -> None:
        """Start the faults due, end the ones over (each said in the trace)."""
        for a in [a for a in self.active if now >= a.until]:
            self.active.remove(a)
            self._event("fault_end", name=a.spec.name, fault=a.spec.kind)
        for s in self._due(now, dt):
            duration = s.duration.draw(self.rng)
            self.active.append(_Active(s, now + duration))
            self.struck.append({"name": s.name, "kind": s.kind, "t": round(now, 6), "duration_s": round(duration, 6)})
            self._event("fault", name=s.name, fault=s.kind, until=round(now + duration, 6), **s.settings)
        self._impair_link()

    def _impair_link(self) -> None:
        links = [a.spec for a in self.active if a.spec.kind in LINK_KINDS]
        state = (any(s.kind == "link_loss" for s in links),
                 max((s.settings["delay_s"] for s in links if s.kind == "link_delay"), default=0.0))
        if state != self.link_state and self.link is not None:
            self.link.impair(*state)
        self.link_state = state

    def _event(self, kind: str, **data) -> None:
        if self.emit is not None:
            self.emit(kind, **data)

    def read(self, frame: SensorFrame, now: float, dt: float) -> SensorFrame:
        """This cycle's frame as the faults make it (a copy: the driver's own frame is left
        alone), after starting the faults due and ending the ones over."""
        slipping = self._slipping()  # the wheels that slipped while they turned to this reading
        self.step(now, dt)
        frame = _with(self._delayed(frame, now))
        self._slip(frame, slipping)
        for a in self.active:
            frame = _sensor_fault(a, frame, self.rng)
        return frame

    def _delayed(self, frame: SensorFrame, now: float) -> SensorFrame:
        """The newest frame at least delay_s old (the frames since are kept for later)."""
        delay = max((a.spec.settings["delay_s"] for a in self.active if a.spec.kind == "sensor_delay"), default=0.0)
        self.frames.append((now, frame))
        while len(self.frames) > 1 and self.frames[1][0] <= now - delay + 1e-9:
            self.frames.pop(0)
        return self.frames[0][1]

    def _slipping(self) -> dict:
        slipping = {}
        for a in self.active:
            if a.spec.kind == "wheel_slip":
                wheel = a.spec.settings["wheel"]
                for w in (("left", "right") if wheel == "both" else (wheel,)):
                    slipping[w] = a.spec.settings["fraction"]
        return slipping

    def _slip(self, frame: SensorFrame, slipping: dict) -> None:
        """Slipping wheels' tachometers gain `fraction` of what they turn, for good."""
        for wheel in ("left", "right"):
            raw = frame.tacho_deg.get(wheel)
            if raw is None:
                continue
            self.slip[wheel] += (raw - self.last_tacho.get(wheel, raw)) * slipping.get(wheel, 0.0)
            self.last_tacho[wheel] = raw
        if any(self.slip.values()):
            frame.tacho_deg = {**frame.tacho_deg, **{w: int(round(frame.tacho_deg[w] + self.slip[w]))
                                                     for w in ("left", "right") if w in frame.tacho_deg}}

    def commands(self, wanted: dict) -> dict:
        """The motor commands as the faults let them through."""
        if not self.active:
            return wanted
        out = dict(wanted)
        for a in self.active:
            kind, st = a.spec.kind, a.spec.settings
            if kind == "motor_stall" and st["motor"] in out:
                out[st["motor"]] = 0.0
            elif kind == "motor_weak" and st["motor"] in out:
                out[st["motor"]] = out[st["motor"]] * st["factor"]
            elif kind == "launcher_jam":
                out.update({m: 0.0 for m in ("m1", "m2") if m in out})
        return out


def _running(node) -> bool:
    from py_trees.common import Status

    return node is not None and node.status == Status.RUNNING


def _sensor_fault(a: _Active, frame: SensorFrame, rng: random.Random) -> SensorFrame:
    kind, st = a.spec.kind, a.spec.settings
    if kind == "ultrasonic_dropout":
        return _with(frame, ultrasonic_cm=NO_ECHO_CM)
    if kind == "ultrasonic_stuck":
        if a.held is None:
            a.held = frame.ultrasonic_cm
        return _with(frame, ultrasonic_cm=a.held)
    if kind == "ultrasonic_spike" and rng.random() < st["chance"]:
        return _with(frame, ultrasonic_cm=round(rng.uniform(st["min_cm"], st["max_cm"]), 1))
    if kind == "colour_miss":
        sensors = ("left", "right") if st["sensor"] == "both" else (st["sensor"],)
        return _with(frame, colour={k: (max(v, st["floor"]) if k in sensors else v) for k, v in frame.colour.items()})
    return frame


def _with(frame: SensorFrame, **changes) -> SensorFrame:
    from dataclasses import replace

    return replace(frame, **changes)


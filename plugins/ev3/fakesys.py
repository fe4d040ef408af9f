"""A fake ev3dev sysfs tree that the real ev3dev2 classes can drive.

`FakeSysfs(root, layout, world)` writes root/tacho-motor/motorN and
root/lego-sensor/sensorN like the ev3dev kernel does (attribute files with
the group permission bits ev3dev2 uses to pick read / write / read-write).
`sync(world, dt)` plays the kernel's part: it reads what ev3dev2 wrote
(speed_sp, command, stop_action, polarity, position, mode), applies it to a
world, steps the world, and writes back position, speed, state and sensor
values. Point ev3dev2 at it with `ev3dev2.Device.DEVICE_ROOT_PATH = root`
(and FAKE_SYS set before ev3dev2 is first imported).

ev3dev2 keeps every attribute file open, seeks to 0 and writes without
truncating, so on a plain file a shorter value leaves the tail of a longer
one ("100" over "1050" reads "1000"). Kernel attributes do not have that
problem; regular files need a layout that keeps writes decodable:

* read-only files hold a value padded to a fixed width, rewritten in place
  (never truncated, so a reader never sees an empty file);
* read-write files start with a blank region of PAD spaces, then the value:
  `"<PAD spaces><value padded>\\n"`. ev3dev2 reads the stripped value; its
  writes land in the blank region, which `sync` decodes and blanks again,
  moving the value after it. Until the next sync, ev3dev2 reading back its
  own write sees both words (a kernel would show the new value at once), so
  a sensor's values follow a mode change at the next tick; the device layer
  does not depend on reading back its own writes.
* write-only `command` files are blanked after each sync; two commands
  between syncs leave "stop" over "run-forever" as "stopforever", which
  decodes to the last one written because no command is a prefix of another.

Not modelled: ramps, regulation dynamics, run-timed/run-to-*/run-direct
(recorded in `errors` and treated as stop), ambient light and raw colour
modes (read 0). All stop actions stop the world's motor at once.

The world is what a simulator's driver offers (`simulated_world()`), seen
through `SimulatedWorld`: the sim plugin's World has it, and so has
fake_world.FakeWorld.
"""
from __future__ import annotations

import os
import weakref
from dataclasses import dataclass, field
from typing import Protocol

from .brick_agent import (COLOUR, DEFAULT_PORTS, LARGE_MOTOR, MEDIUM_MOTOR, MOTOR_ROLES,
                          ULTRASONIC)

PAD = 32     # blank lead of a read-write file: where ev3dev2's writes land
WIDTH = 24   # every value is padded to this width so rewrites keep the file size

MAX_SPEED = {LARGE_MOTOR: 1050, MEDIUM_MOTOR: 1560}   # counts/s, ev3dev's values
COUNT_PER_ROT = 360
MOTOR_COMMANDS = ("run-forever", "run-to-abs-pos", "run-to-rel-pos", "run-timed",
                  "run-direct", "stop", "reset")
STOP_ACTIONS = ("coast", "brake", "hold")

US_MODES = ("US-DIST-CM", "US-DIST-IN", "US-LISTEN", "US-SI-CM", "US-SI-IN", "US-DC-CM", "US-DC-IN")
COLOUR_MODES = ("COL-REFLECT", "COL-AMBIENT", "COL-COLOR", "REF-RAW", "RGB-RAW", "COL-CAL")
US_RAW_MAX = 2550      # value0 in US-DIST-CM: tenths of a centimetre (255.0 cm)

# Which world channel each device role shows.
SOURCES = MOTOR_ROLES + ("ultrasonic", "colour_left", "colour_right")
DRIVER_FOR_ROLE = {"left": LARGE_MOTOR, "right": LARGE_MOTOR, "m1": MEDIUM_MOTOR,
                   "m2": MEDIUM_MOTOR, "ultrasonic": ULTRASONIC, "colour_left": COLOUR,
                   "colour_right": COLOUR}


class SimulatedWorld(Protocol):
    """What the fake tree and the ev3 driver use of a simulated world; motor
    is left/right/m1/m2, side is left/right."""

    time: float     # the world's clock, s

    def set_motor_speed(self, motor: str, dps: float) -> None:
        """Command a motor's shaft speed, °/s."""

    def step(self, dt: float) -> None:
        """Advance the world by dt seconds."""

    def tacho_deg(self, motor: str) -> int:
        """Whole degrees the motor's shaft has turned."""

    def ultrasonic_cm(self) -> int:
        """The front ultrasonic's distance, cm."""

    def colour(self, side: str) -> float:
        """A colour sensor's reflected light, 0-100."""


def _clamp(value: float, low: int, high: int) -> int:
    return int(max(low, min(high, round(value))))


def _us_values(mode: str, world: SimulatedWorld) -> list[int]:
    cm = world.ultrasonic_cm()
    if mode in ("US-DIST-CM", "US-SI-CM", "US-DC-CM"):
        return [_clamp(cm * 10, 0, US_RAW_MAX)]
    if mode in ("US-DIST-IN", "US-SI-IN", "US-DC-IN"):
        return [_clamp(cm * 10 / 2.54, 0, 1003)]
    return [0]  # US-LISTEN: no other sensor heard


def _colour_values(mode: str, world: SimulatedWorld, side: str) -> list[int]:
    reflect = world.colour(side)
    if mode == "COL-REFLECT":
        return [_clamp(reflect, 0, 100)]
    if mode == "COL-COLOR":
        return [1 if reflect < 30 else 6]  # black line on a white-ish floor
    return [0] * MODE_SHAPE[mode][0]


# mode -> (num_values, decimals, units)
MODE_SHAPE = {
    "US-DIST-CM": (1, 1, "cm"), "US-SI-CM": (1, 1, "cm"), "US-DC-CM": (1, 1, "cm"),
    "US-DIST-IN": (1, 1, "in"), "US-SI-IN": (1, 1, "in"), "US-DC-IN": (1, 1, "in"),
    "US-LISTEN": (1, 0, ""),
    "COL-REFLECT": (1, 0, "pct"), "COL-AMBIENT": (1, 0, "pct"), "COL-COLOR": (1, 0, "col"),
    "REF-RAW": (2, 0, ""), "RGB-RAW": (3, 0, ""), "COL-CAL": (4, 0, ""),
}


@dataclass(frozen=True)
class FakeDevice:
    """What is plugged into a port: its driver and the world channel it shows."""

    driver_name: str
    source: str   # left/right/m1/m2, ultrasonic, colour_left, colour_right

    def __post_init__(self):
        if self.driver_name not in MAX_SPEED and self.driver_name not in (ULTRASONIC, COLOUR):
            raise ValueError(f"unsupported fake device driver {self.driver_name!r}")
        if self.source not in SOURCES:
            raise ValueError(f"unknown world channel {self.source!r} (known: {', '.join(SOURCES)})")
        is_motor = self.driver_name in MAX_SPEED
        if is_motor != (self.source in MOTOR_ROLES):
            raise ValueError(f"a {self.driver_name} cannot show {self.source!r}")


def layout_for_ports(ports: dict[str, str] | None = None) -> dict[str, FakeDevice]:
    """The fake tree for a port map (role -> port, as the ev3 driver uses):
    the right device at every fitted port."""
    ports = DEFAULT_PORTS if ports is None else ports
    return {port: FakeDevice(DRIVER_FOR_ROLE[role], role) for role, port in ports.items() if port}


DEFAULT_LAYOUT = layout_for_ports()


# ---------------------------------------------------------------------------
# attribute files

def _ro_text(value) -> bytes:
    text = str(value)
    if len(text) > WIDTH:
        raise ValueError(f"value {text!r} longer than the fake's width {WIDTH}")
    return (text.ljust(WIDTH) + "\n").encode()


def _rw_text(value) -> bytes:
    return b" " * PAD + _ro_text(value)


class _Files:
    """Open attribute files, kept open like ev3dev2 keeps its own (a tick
    is then a few preads and pwrites, not opens)."""

    def __init__(self):
        self._fds: dict[str, int] = {}
        self._written: dict[str, bytes] = {}

    def _fd(self, path: str) -> int:
        fd = self._fds.get(path)
        if fd is None:
            fd = self._fds[path] = os.open(path, os.O_RDWR)
        return fd

    def read(self, path: str) -> str:
        return os.pread(self._fd(path), 4096, 0).decode()

    def write(self, path: str, data: bytes, always: bool = False) -> None:
        """Overwrite from offset 0 on the same inode, so ev3dev2's open
        handles see it; never truncated first, so no reader sees it empty."""
        if not always and self._written.get(path) == data:
            return
        fd = self._fd(path)
        os.pwrite(fd, data, 0)
        if os.fstat(fd).st_size > len(data):
            os.ftruncate(fd, len(data))
        self._written[path] = data

    def close(self) -> None:
        for fd in self._fds.values():
            os.close(fd)
        self._fds.clear()


def decode_command(content: str) -> str | None:
    """The last command written to a command file (see the module docstring)."""
    text = content.strip()
    if not text:
        return None
    for command in MOTOR_COMMANDS:
        if text.startswith(command):
            return command
    return text


def pending_commands(root: str) -> dict[str, str | None]:
    """Per motor port, the command ev3dev2 wrote into a tree since its last
    tick (what the kernel would act on next), or None. Reads the files only,
    so it works on a tree whose FakeSysfs is gone (a killed simulation)."""
    out = {}
    motors = os.path.join(root, "tacho-motor")
    for name in sorted(os.listdir(motors)):
        with open(os.path.join(motors, name, "address")) as f:
            port = f.read().strip().split(":")[-1]
        with open(os.path.join(motors, name, "command")) as f:
            out[port] = decode_command(f.read())
    return out


@dataclass
class _Motor:
    port: str
    device: FakeDevice
    path: str
    max_speed: int
    running: bool = False
    latched_sp: int = 0          # speed_sp at the last run-forever (counts/s)
    speed_sp: int = 0
    stop_action: str = "coast"
    polarity: int = 1            # -1 when "inversed"
    offset: int = 0              # position = polarity * world counts + offset
    last_position: int | None = None
    speed: int = 0


@dataclass
class _Sensor:
    port: str
    device: FakeDevice
    path: str
    mode: str
    modes: tuple
    published_mode: str | None = None


@dataclass
class FakeSysfs:
    """An ev3dev-like tree at `root` (use it as ev3dev2's DEVICE_ROOT_PATH).

    layout: port ("outA".., "in1"..) -> FakeDevice; a port left out is empty.
    With `world` given, its state is published at once, so the first
    position ev3dev2 reads is the world's.
    """

    root: str
    layout: dict = field(default_factory=lambda: dict(DEFAULT_LAYOUT))
    world: SimulatedWorld | None = None
    errors: list = field(default_factory=list)   # what a real kernel would have refused

    def __post_init__(self):
        self.root = os.path.abspath(self.root)
        self.layout = dict(self.layout)
        self._files = _Files()
        weakref.finalize(self, self._files.close)
        self.motors: dict[str, _Motor] = {}
        self.sensors: dict[str, _Sensor] = {}
        os.makedirs(os.path.join(self.root, "tacho-motor"), exist_ok=True)
        os.makedirs(os.path.join(self.root, "lego-sensor"), exist_ok=True)
        for port, device in self.layout.items():
            if not isinstance(device, FakeDevice):
                device = FakeDevice(*device)
                self.layout[port] = device
            if device.driver_name in MAX_SPEED:
                self._make_motor(port, device)
            else:
                self._make_sensor(port, device)
        if self.world is not None:
            self.publish(self.world, 0.0)

    # -- building the tree ---------------------------------------------------
    def _next_dir(self, cls: str, stem: str) -> str:
        n = 0
        while os.path.exists(os.path.join(self.root, cls, f"{stem}{n}")):
            n += 1
        path = os.path.join(self.root, cls, f"{stem}{n}")
        os.makedirs(path)
        return path

    @staticmethod
    def _file(path: str, name: str, data: bytes, mode: int) -> None:
        full = os.path.join(path, name)
        os.makedirs(os.path.dirname(full), exist_ok=True)
        with open(full, "wb") as f:
            f.write(data)
        os.chmod(full, mode)

    # ev3dev2 opens by group bits: r only -> "r", w only -> "w", both -> "r+".
    # The owner may always read, so sync can read what ev3dev2 wrote.
    def _static(self, path, name, value):
        self._file(path, name, (str(value) + "\n").encode(), 0o444)

    def _ro(self, path, name, value):
        self._file(path, name, _ro_text(value), 0o644)

    def _rw(self, path, name, value):
        self._file(path, name, _rw_text(value), 0o664)

    def _wo(self, path, name):
        self._file(path, name, b"", 0o620)

    def _make_motor(self, port: str, device: FakeDevice) -> None:
        path = self._next_dir("tacho-motor", "motor")
        max_speed = MAX_SPEED[device.driver_name]
        for name, value in (("address", f"ev3-ports:{port}"), ("driver_name", device.driver_name),
                            ("commands", " ".join(MOTOR_COMMANDS)), ("count_per_rot", COUNT_PER_ROT),
                            ("max_speed", max_speed), ("stop_actions", " ".join(STOP_ACTIONS))):
            self._static(path, name, value)
        for name in ("duty_cycle", "speed", "state"):
            self._ro(path, name, "0" if name != "state" else "")
        for name, value in (("duty_cycle_sp", 0), ("polarity", "normal"), ("position", 0),
                            ("position_sp", 0), ("speed_sp", 0), ("ramp_up_sp", 0),
                            ("ramp_down_sp", 0), ("stop_action", "coast"), ("time_sp", 0),
                            ("hold_pid/Kp", 1500), ("hold_pid/Ki", 0), ("hold_pid/Kd", 0),
                            ("speed_pid/Kp", 1000), ("speed_pid/Ki", 60), ("speed_pid/Kd", 0)):
            self._rw(path, name, value)
        self._wo(path, "command")
        self.motors[port] = _Motor(port, device, path, max_speed)

    def _make_sensor(self, port: str, device: FakeDevice) -> None:
        path = self._next_dir("lego-sensor", "sensor")
        modes = US_MODES if device.driver_name == ULTRASONIC else COLOUR_MODES
        mode = modes[0]
        for name, value in (("address", f"ev3-ports:{port}"), ("driver_name", device.driver_name),
                            ("modes", " ".join(modes)), ("commands", ""), ("fw_version", "")):
            self._static(path, name, value)
        num, decimals, units = MODE_SHAPE[mode]
        for name, value in (("num_values", num), ("decimals", decimals), ("units", units),
                            ("bin_data_format", "s16" if device.driver_name == ULTRASONIC else "s8")):
            self._ro(path, name, value)
        for n in range(8):
            self._ro(path, f"value{n}", 0)
        self._rw(path, "mode", mode)
        self._rw(path, "poll_ms", 50 if device.driver_name == ULTRASONIC else 10)
        self._wo(path, "command")
        self.sensors[port] = _Sensor(port, device, path, mode, modes)

    # -- helpers for tests and tools ------------------------------------------
    def attr(self, port: str, name: str) -> str:
        """An attribute's value as ev3dev2 would read it (stripped)."""
        dev = self.motors.get(port) or self.sensors.get(port)
        return self._files.read(os.path.join(dev.path, name)).strip()

    def set_mode(self, port: str, mode: str) -> None:
        """Leave a sensor in another mode, as a previous program might."""
        sensor = self.sensors[port]
        if mode not in sensor.modes:
            raise ValueError(f"{sensor.device.driver_name} has no mode {mode!r}")
        sensor.mode = mode
        self._files.write(os.path.join(sensor.path, "mode"), _rw_text(mode), always=True)

    def close(self) -> None:
        """Close the attribute files this object keeps open (the tree stays)."""
        self._files.close()

    # -- the kernel's part ----------------------------------------------------
    def _take_write(self, path: str, name: str) -> str | None:
        """What ev3dev2 wrote into a read-write file since the last sync, or None."""
        content = self._files.read(os.path.join(path, name))
        if not content or content[:1].isspace():
            return None
        return content.split()[0]

    def _settle_rw(self, path: str, name: str, value, always: bool = True) -> None:
        self._files.write(os.path.join(path, name), _rw_text(value), always=always)

    def _error(self, text: str) -> None:
        self.errors.append(text)

    def apply(self, world: SimulatedWorld) -> None:
        """Take every write ev3dev2 made and set the world's motor speeds."""
        for m in self.motors.values():
            self._apply_motor(m)
            dps = m.polarity * m.latched_sp * 360.0 / COUNT_PER_ROT if m.running else 0.0
            world.set_motor_speed(m.device.source, dps)
        for s in self.sensors.values():
            written = self._take_write(s.path, "mode")
            if written is not None:
                if written in s.modes:
                    s.mode = written
                else:
                    self._error(f"{s.port}: invalid mode {written!r}")
                self._settle_rw(s.path, "mode", s.mode)
            written = self._take_write(s.path, "poll_ms")
            if written is not None:
                self._settle_rw(s.path, "poll_ms", written)

    def _apply_motor(self, m: _Motor) -> None:
        """Take one motor's writes, in the kernel's order: settings, then the command."""
        for name in ("duty_cycle_sp", "position_sp", "ramp_up_sp", "ramp_down_sp", "time_sp",
                     "hold_pid/Kp", "hold_pid/Ki", "hold_pid/Kd",
                     "speed_pid/Kp", "speed_pid/Ki", "speed_pid/Kd"):
            written = self._take_write(m.path, name)
            if written is not None:
                self._settle_rw(m.path, name, written)
        self._take_speed_and_stop_action(m)
        self._take_polarity_and_position(m)
        self._take_command(m)

    def _take_speed_and_stop_action(self, m: _Motor) -> None:
        written = self._take_write(m.path, "speed_sp")
        if written is not None:
            try:
                value = int(written)
                if abs(value) > m.max_speed:
                    raise ValueError
                m.speed_sp = value
            except ValueError:
                self._error(f"{m.port}: speed_sp {written!r} out of range ±{m.max_speed}")
            self._settle_rw(m.path, "speed_sp", m.speed_sp)
        written = self._take_write(m.path, "stop_action")
        if written is not None:
            if written in STOP_ACTIONS:
                m.stop_action = written
            else:
                self._error(f"{m.port}: invalid stop_action {written!r}")
            self._settle_rw(m.path, "stop_action", m.stop_action)

    def _take_polarity_and_position(self, m: _Motor) -> None:
        written = self._take_write(m.path, "polarity")
        if written is not None:
            if written in ("normal", "inversed"):
                new = 1 if written == "normal" else -1
                if new != m.polarity and m.last_position is not None:
                    # keep position continuous: the same world counts, the new sign
                    counts = (m.last_position - m.offset) * m.polarity
                    m.offset = m.last_position - new * counts
                m.polarity = new
            else:
                self._error(f"{m.port}: invalid polarity {written!r}")
            self._settle_rw(m.path, "polarity", "normal" if m.polarity == 1 else "inversed")
        written = self._take_write(m.path, "position")
        if written is not None:
            try:
                self._set_position(m, int(written))
            except ValueError:
                self._error(f"{m.port}: invalid position {written!r}")

    def _take_command(self, m: _Motor) -> None:
        command_path = os.path.join(m.path, "command")
        content = self._files.read(command_path)
        command = decode_command(content)
        if command is None:
            return
        self._files.write(command_path, b" " * len(content.encode()), always=True)
        if command == "run-forever":
            m.running, m.latched_sp = True, m.speed_sp
        elif command == "stop":
            m.running = False
        elif command == "reset":
            m.running, m.speed_sp, m.latched_sp = False, 0, 0
            m.stop_action, m.polarity = "coast", 1
            self._settle_rw(m.path, "speed_sp", 0)
            self._settle_rw(m.path, "stop_action", "coast")
            self._settle_rw(m.path, "polarity", "normal")
            self._set_position(m, 0)
        else:
            m.running = False
            self._error(f"{m.port}: command {command!r} is not modelled; motor stopped")

    def _set_position(self, m: _Motor, position: int) -> None:
        current = m.last_position if m.last_position is not None else m.offset
        m.offset += position - current
        m.last_position = position
        self._settle_rw(m.path, "position", position)

    def publish(self, world: SimulatedWorld, dt: float) -> None:
        """Write the world's tachometers, motor state and sensor values."""
        for m in self.motors.values():
            counts = world.tacho_deg(m.device.source) * COUNT_PER_ROT // 360
            position = m.polarity * counts + m.offset
            if m.last_position is not None and dt > 0:
                m.speed = round((position - m.last_position) / dt)
            elif m.last_position is None:
                m.speed = 0
            m.last_position = position
            self._settle_rw(m.path, "position", position, always=False)
            self._files.write(os.path.join(m.path, "speed"), _ro_text(m.speed))
            self._files.write(os.path.join(m.path, "duty_cycle"),
                            _ro_text(_clamp(100 * m.speed / m.max_speed, -100, 100)))
            state = "running" if m.running else ("holding" if m.stop_action == "hold" else "")
            self._files.write(os.path.join(m.path, "state"), _ro_text(state))
        for s in self.sensors.values():
            if s.device.driver_name == ULTRASONIC:
                values = _us_values(s.mode, world)
            else:
                values = _colour_values(s.mode, world, s.device.source[len("colour_"):])
            if s.published_mode != s.mode:
                num, decimals, units = MODE_SHAPE[s.mode]
                for name, value in (("num_values", num), ("decimals", decimals), ("units", units)):
                    self._files.write(os.path.join(s.path, name), _ro_text(value))
                s.published_mode = s.mode
            for n, value in enumerate(values):
                self._files.write(os.path.join(s.path, f"value{n}"), _ro_text(value))

    def sync(self, world: SimulatedWorld, dt: float) -> None:
        """One kernel tick: take ev3dev2's writes, step the world by dt, publish."""
        self.apply(world)
        world.step(dt)
        self.publish(world, dt)

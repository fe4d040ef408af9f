"""The EV3 driver: the executive's motors and sensors on a LEGO EV3 brick.

Two connections, the same device code (brick_agent.Ev3Devices, real ev3dev2
classes) on the brick side:

* `local`: the executive runs on the brick (a modern Python there) and
  calls the device layer directly. `command()` writes the speeds at once,
  `read()` samples every device. With `fake_sysfs` set, ev3dev2 is pointed at
  a fake tree (plugins/ev3/fakesys.py) instead of /sys/class.
* `agent`: the executive runs on a computer and talks to brick_agent.py on
  the brick over TCP. `command()` only buffers; `read()` is the cycle's one
  round trip: it sends every motor's speed and gets back every tachometer
  and sensor value, sampled on the brick right after the speeds were
  applied. So one control cycle (read, tick, command) is exactly one round
  trip, and a command reaches the motors at the next cycle's read.

Under `istallion sim --fake-sysfs` the engine hands the driver the
simulator's world (`attach_simulated_world`) before `start()`: the driver
builds a fake ev3dev sysfs tree (fakesys.py) that the world writes, points
the device layer at it (local) or starts brick_agent.py on 127.0.0.1 against
it (agent), and `advance(dt)` plays the kernel's tick (apply the motors'
writes, step the world, publish positions and sensor values).

Tachometers read whole degrees since `start()` (the first reading is the
zero). Speeds are deg/s of the motor shaft, positive forward (m1: clockwise);
motors mounted the other way round go in `reversed_motors`.
"""
from __future__ import annotations

import os
import select
import shutil
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import time

from executive import (MOTORS, Driver, DriverError, PortError, RunsOnSimulatedWorld, SensorFrame, Setting,
                       validate_values)

from .brick_agent import (DEFAULT_PORT, MOTOR_ROLES, ROLES, DeviceError, Ev3Devices, LineBuffer,
                          ProtocolError, encode_message)
from .fakesys import DRIVER_FOR_ROLE, FakeDevice, FakeSysfs, SimulatedWorld, layout_for_ports

MOTOR_PORTS = ("outA", "outB", "outC", "outD", "")
SENSOR_PORTS = ("in1", "in2", "in3", "in4", "")
# driver setting (the EV3 port of a device) -> device role of the brick-side layer
DEVICE_SETTINGS = {"left_motor": "left", "right_motor": "right", "m1": "m1", "m2": "m2",
                 "ultrasonic": "ultrasonic", "colour_left": "colour_left",
                 "colour_right": "colour_right"}
START_HINT = "start it on the brick: python3 brick_agent.py --port {port} --watchdog 0.5"
AGENT_SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "brick_agent.py")
SIM_AGENT_WATCHDOG_S = 0.5   # as on a brick
TEMP_PREFIX = "istallion-ev3-"   # + pid + "-": a temporary tree, removed at close (or by the next run)


def _device_setting(name, default, choices, what):
    return Setting(name, "str", default, "", f"EV3 port of the {what} (\"\" = not fitted)",
                choices=choices)


class Ev3Driver(Driver, RunsOnSimulatedWorld):
    """A hardware driver; under `istallion sim --fake-sysfs` the engine runs it
    against the simulator's world (executive.OnSimulatedWorld)."""

    NAME = "ev3"
    DESCRIPTION = ("a LEGO EV3 through ev3dev2: on the brick (connection: local) or "
                   "through brick_agent.py over TCP (connection: agent)")
    SETTINGS = (
        Setting("connection", "str", "agent", "", "local: ev3dev2 in this process; agent: "
             "brick_agent.py over TCP", choices=("local", "agent")),
        Setting("agent_host", "str", "ev3dev.local", "", "host name or address of the brick agent"),
        Setting("agent_port", "int", DEFAULT_PORT, "", "TCP port of the brick agent", min=1,
             max=65535),
        Setting("connect_timeout_s", "float", 5.0, "s", "how long to wait for the agent at start",
             min=0.01),
        Setting("reply_timeout_s", "float", 1.0, "s", "how long one cycle may wait for the agent's "
             "reply before the driver gives up", min=0.001),
        Setting("stop_action", "str", "brake", "", "how a motor stops at speed 0 and on stop_all",
             choices=("brake", "hold", "coast")),
        _device_setting("left_motor", "outA", MOTOR_PORTS, "left drive motor (large)"),
        _device_setting("right_motor", "outD", MOTOR_PORTS, "right drive motor (large)"),
        _device_setting("m1", "outB", MOTOR_PORTS, "launcher loading/firing motor (medium)"),
        _device_setting("m2", "outC", MOTOR_PORTS, "launcher cocking motor (medium)"),
        _device_setting("ultrasonic", "in1", SENSOR_PORTS, "front ultrasonic sensor"),
        _device_setting("colour_left", "in2", SENSOR_PORTS, "left colour sensor"),
        _device_setting("colour_right", "in3", SENSOR_PORTS, "right colour sensor"),
        Setting("reversed_motors", "list", [], "", "motors mounted so that positive speed turns "
             "them backwards (left, right, m1, m2): command and tachometer are negated"),
        Setting("fake_sysfs", "str", "", "", "local only: path of a fake ev3dev sysfs tree of your own "
             "to use instead of /sys/class (tests; istallion sim --fake-sysfs builds its own, see "
             "sim_tree)"),
        # -- only under `istallion sim --fake-sysfs` (ignored on a robot) --
        Setting("sim_agent", "str", "spawn", "", "istallion sim --fake-sysfs with connection agent: "
             "spawn starts brick_agent.py on 127.0.0.1 against the simulated tree; connect uses an "
             "agent already running at agent_host:agent_port with --fake-sysfs on sim_tree",
             choices=("spawn", "connect")),
        Setting("sim_tree", "str", "", "", "istallion sim --fake-sysfs: directory (new or empty) where "
             "the simulated sysfs tree is built and kept; \"\" = a temporary one, removed at the end"),
        Setting("sim_wiring", "dict", {}, "", "istallion sim --fake-sysfs: what the simulated brick has "
             "at a port where it differs from the port map, port -> device role, e.g. "
             "{in1: colour_left} (\"\" = nothing plugged in); to try the start-up check"),
    )

    def __init__(self, **settings):
        try:
            settings = validate_values(self.SETTINGS, settings, "driver ev3")
        except PortError as exc:
            raise DriverError(str(exc)) from None
        bad = [m for m in settings["reversed_motors"] if m not in MOTOR_ROLES]
        if bad:
            raise DriverError(f"driver ev3: reversed_motors may only name {', '.join(MOTOR_ROLES)}; "
                              f"got {', '.join(map(str, bad))}")
        if settings["fake_sysfs"] and settings["connection"] != "local":
            raise DriverError("driver ev3: fake_sysfs applies to connection: local; for the agent "
                              "start brick_agent.py with --fake-sysfs PATH")
        _check_wiring(settings["sim_wiring"])
        super().__init__(**settings)
        self.ports = {role: settings[name] for name, role in DEVICE_SETTINGS.items()}   # role -> EV3 port
        # against a simulated world (istallion sim --fake-sysfs)
        self._world: SimulatedWorld | None = None
        self._fake: FakeSysfs | None = None
        self._temp_dir: str | None = None            # ours to remove at close
        self._agent_proc: subprocess.Popen | None = None
        self._agent_log = None                       # the spawned agent's stderr
        self._devices: Ev3Devices | None = None
        self._link: _AgentLink | None = None
        self._speeds: dict[str, float] = {}      # the last speed commanded per motor
        self._frame = SensorFrame()
        self.watchdog_stops = 0
        self.agent_info: dict = {}

    @property
    def where(self) -> str:
        if self._link is not None:
            return f"{self._link.host}:{self._link.port}"
        s = self.settings
        return f"{s['agent_host']}:{s['agent_port']}"

    @property
    def sim_tree(self) -> str | None:
        """Root of the simulated sysfs tree, when running against a simulated world."""
        return self._fake.root if self._fake is not None else None

    # -- against a simulated world -------------------------------------------------
    def attach_simulated_world(self, world: SimulatedWorld) -> None:
        """Build the fake sysfs tree the world writes; start() then opens it
        (local) or serves it through a brick agent on loopback (agent)."""
        if world is None:
            raise DriverError("driver ev3: the simulator offered no world to run against")
        s = self.settings
        if s["fake_sysfs"]:
            raise DriverError("driver ev3: fake_sysfs names a tree of your own; under istallion sim "
                              "--fake-sysfs the simulator builds the tree (see sim_tree)")
        if self._fake is not None:
            raise DriverError("driver ev3: already attached to a simulated world")
        root = s["sim_tree"]
        if s["connection"] == "agent" and s["sim_agent"] == "connect" and not root:
            raise DriverError("driver ev3: sim_agent: connect needs sim_tree, the directory your "
                              "agent serves (brick_agent.py --fake-sysfs DIR)")
        if root:
            if os.path.exists(root) and (not os.path.isdir(root) or os.listdir(root)):
                raise DriverError(f"driver ev3: sim_tree {root!r} must be a new or empty directory")
        else:
            _remove_dead_trees()
            self._temp_dir = tempfile.mkdtemp(prefix=f"{TEMP_PREFIX}{os.getpid()}-")
            root = os.path.join(self._temp_dir, "sys-class")
        self._fake = FakeSysfs(root, self._sim_layout(), world=world)
        self._world = world

    def _sim_layout(self) -> dict:
        """The devices at the simulated brick's ports: the port map, changed by sim_wiring."""
        layout = layout_for_ports(self.ports)
        for port, role in self.settings["sim_wiring"].items():
            if role:
                layout[port] = FakeDevice(DRIVER_FOR_ROLE[role], role)
            else:
                layout.pop(port, None)
        return layout

    def advance(self, dt: float) -> None:
        """The kernel's tick on the simulated tree: apply what ev3dev2 wrote,
        step the world by dt, publish. On a real brick time just passes."""
        if self._fake is not None:
            self._fake.sync(self._world, dt)

    def _spawn_agent(self) -> int:
        """Start brick_agent.py on 127.0.0.1 against the simulated tree; its port."""
        s = self.settings
        self._agent_log = tempfile.TemporaryFile()
        # its own session: a Ctrl-C reaches the executive, which stops the agent at close()
        self._agent_proc = subprocess.Popen(
            [sys.executable, AGENT_SCRIPT, "--host", "127.0.0.1", "--port", "0",
             "--watchdog", str(SIM_AGENT_WATCHDOG_S), "--fake-sysfs", self._fake.root],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=self._agent_log,
            start_new_session=True, preexec_fn=_die_with_parent)
        out = self._agent_proc.stdout
        ready = select.select([out], [], [], max(s["connect_timeout_s"], 5.0))[0]
        line = out.readline().decode(errors="replace") if ready else ""
        prefix = "brick agent listening on 127.0.0.1:"
        if not line.startswith(prefix):
            said = self._agent_said()
            raise DriverError("driver ev3: the brick agent for the simulated tree did not start"
                              + (f" ({said})" if said else ""))
        return int(line[len(prefix):].split()[0])

    def _agent_said(self) -> str:
        """The spawned agent's last line on stderr (why it stopped)."""
        if self._agent_log is None:
            return ""
        if self._agent_proc is not None and self._agent_proc.poll() is None:
            time.sleep(0.05)
        self._agent_log.seek(0)
        lines = self._agent_log.read().decode(errors="replace").strip().splitlines()
        return lines[-1] if lines else ""

    def _stop_spawned_agent(self) -> None:
        proc = self._agent_proc
        if proc is None:
            return
        self._agent_proc = None
        try:
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)   # it stops every motor and exits
                proc.wait(5)
        except subprocess.TimeoutExpired:
            pass
        finally:   # also on a Ctrl-C while it takes its time: no agent is left behind
            if proc.poll() is None:
                proc.kill()
                proc.wait(5)
            proc.stdout.close()
            if self._agent_log is not None:
                self._agent_log.close()
                self._agent_log = None

    # -- Driver ---------------------------------------------------------------
    def start(self) -> None:
        s = self.settings
        if s["connection"] == "local":
            root = self.sim_tree or s["fake_sysfs"] or None
            if root and not os.path.isdir(root):
                raise DriverError(f"driver ev3: fake_sysfs {root!r} is not a directory")
            devices = Ev3Devices(self.ports, s["stop_action"], s["reversed_motors"], root)
            try:
                devices.open()
            except DeviceError as exc:
                hint = ""
                if not root and not os.path.isdir("/sys/class/tacho-motor"):
                    hint = " (this computer has no ev3dev devices: use connection: agent)"
                raise DriverError(f"EV3: {exc}{hint}") from None
            self._devices = devices
            self._frame = self._to_frame(devices.sample())
            return
        host, port = s["agent_host"], s["agent_port"]
        if self._fake is not None and s["sim_agent"] == "spawn":
            host, port = "127.0.0.1", self._spawn_agent()
        link = _AgentLink(host, port, s["connect_timeout_s"], s["reply_timeout_s"])
        link.connect()
        self._link = link
        reply = self._request({"op": "hello", "ports": self.ports, "stop_action": s["stop_action"],
                               "reversed": list(s["reversed_motors"])})
        self.agent_info = {k: reply.get(k) for k in ("agent", "python", "watchdog_s", "devices")}
        self._frame = self._to_frame(reply["reading"])

    def read(self) -> SensorFrame:
        if self._devices is not None:
            self._frame = self._to_frame(self._guard(self._devices.sample))
        elif self._link is not None:
            reply = self._request({"op": "cycle", "speeds": dict(self._speeds)})
            self._frame = self._to_frame(reply["reading"])
        else:
            raise DriverError("driver ev3: read() before start()")
        return self._frame

    def command(self, speeds: dict[str, float]) -> None:
        unknown = [m for m in speeds if m not in MOTORS]
        if unknown:
            raise DriverError(f"driver ev3: unknown motor(s) {', '.join(unknown)} "
                              f"(known: {', '.join(MOTORS)})")
        self._speeds.update({m: float(v) for m, v in speeds.items()})
        if self._devices is not None:
            self._guard(self._devices.apply, speeds)

    def stop_all(self) -> None:
        self._speeds = {m: 0.0 for m in self._speeds}
        if self._devices is not None:
            self._devices.stop_all()
        if self._link is not None and self._link.connected:
            try:
                self._request({"op": "stop"})
            except DriverError:
                pass  # the agent stops the motors itself when the link is gone

    def close(self) -> None:
        """Stop, let go of the devices and the agent, remove the temporary tree:
        each step also when one before it raised or was interrupted (Ctrl-C)."""
        _every_step(self.stop_all, self._close_devices, self._close_link, self._stop_spawned_agent,
                    self._remove_sim_tree)

    def _close_devices(self) -> None:
        if self._devices is not None:
            devices, self._devices = self._devices, None
            devices.close()

    def _close_link(self) -> None:
        if self._link is not None:
            link, self._link = self._link, None
            link.close()

    def _remove_sim_tree(self) -> None:
        fake, self._fake = self._fake, None
        temp_dir, self._temp_dir = self._temp_dir, None
        _every_step(fake.close if fake is not None else None,
                    (lambda: shutil.rmtree(temp_dir, ignore_errors=True)) if temp_dir else None)

    def stats(self) -> dict:
        out = {"agent_watchdog_stops": self.watchdog_stops} if self._link is not None else {}
        if self._fake is not None:
            # writes a real kernel would have refused (bad modes, unmodelled commands)
            out["fake_sysfs_errors"] = len(self._fake.errors)
        return out

    # -- helpers --------------------------------------------------------------
    def _guard(self, fn, *args):
        try:
            return fn(*args)
        except DeviceError as exc:
            self._devices.stop_all()
            raise DriverError(f"EV3: {exc}") from None

    def _request(self, message: dict) -> dict:
        try:
            reply = self._link.request(message)
        except (OSError, ProtocolError) as exc:
            self._link.close()
            raise DriverError(f"lost the brick agent at {self.where}: {exc}") from None
        self.watchdog_stops = reply.get("watchdog_stops", self.watchdog_stops)
        if not reply.get("ok"):
            if "seq" not in reply:   # the agent ended the connection (busy, a bad line)
                self._link.close()
            raise DriverError(f"brick agent at {self.where}: {reply.get('error', 'no reason given')}")
        return reply

    def _to_frame(self, reading: dict) -> SensorFrame:
        # the brick's clock; against a simulated world the brick lives on the world's
        t = reading["t"] if self._world is None else self._world.time
        return SensorFrame(t=float(t),
                           tacho_deg={m: int(v) for m, v in reading["tacho"].items()},
                           ultrasonic_cm=reading.get("ultrasonic_cm"),
                           colour={side: float(v) for side, v in reading["colour"].items()})


def _check_wiring(wiring: dict) -> None:
    """sim_wiring: port -> device role ("" = empty); motors on out ports, sensors on in ports."""
    problems = []
    for port, role in wiring.items():
        if port not in MOTOR_PORTS[:-1] + SENSOR_PORTS[:-1]:
            problems.append(f"{port!r} is not a port (outA..outD, in1..in4)")
        elif role != "" and role not in ROLES:
            problems.append(f"{port}: {role!r} is not a device role ({', '.join(ROLES)}, or \"\")")
        elif role and (role in MOTOR_ROLES) != (port in MOTOR_PORTS):
            kind = "motor" if role in MOTOR_ROLES else "sensor"
            problems.append(f"{port}: the {role} device is a {kind} and does not fit this port")
    if problems:
        raise DriverError("driver ev3: sim_wiring: " + "; ".join(problems))


def _every_step(*steps) -> None:
    """Run every step (None: skipped), also after one raised or was interrupted;
    then raise the first problem."""
    first = None
    for step in steps:
        try:
            if step is not None:
                step()
        except BaseException as exc:   # a Ctrl-C too: the later steps still run
            first = first or exc
    if first is not None:
        raise first


def _remove_dead_trees() -> None:
    """Remove the temporary trees of simulations that died without closing (SIGKILL):
    ours (this user's), named after a process that no longer exists."""
    top = tempfile.gettempdir()
    try:
        names = os.listdir(top)
    except OSError:
        return
    for name in names:
        pid = name[len(TEMP_PREFIX):].split("-")[0]
        if not name.startswith(TEMP_PREFIX) or not pid.isdigit():
            continue
        path = os.path.join(top, name)
        try:
            info = os.lstat(path)
            os.kill(int(pid), 0)
            continue                       # its simulation is still running
        except ProcessLookupError:
            if stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid():
                shutil.rmtree(path, ignore_errors=True)
        except (OSError, OverflowError):
            continue                       # not ours to judge (another user's process, gone already)


def _die_with_parent() -> None:
    """In a spawned agent: get SIGTERM when the executive dies (Linux), so a
    killed simulation leaves no agent behind; the agent stops its motors on it."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)   # PR_SET_PDEATHSIG
        except Exception:
            pass


class _AgentLink:
    """One TCP connection to the brick agent: request in, reply out."""

    def __init__(self, host: str, port: int, connect_timeout_s: float, reply_timeout_s: float):
        self.host, self.port = host, port
        self.connect_timeout_s, self.reply_timeout_s = connect_timeout_s, reply_timeout_s
        self.sock: socket.socket | None = None
        self._buffer = LineBuffer()
        self._seq = 0

    @property
    def connected(self) -> bool:
        return self.sock is not None

    def connect(self) -> None:
        try:
            self.sock = socket.create_connection((self.host, self.port), self.connect_timeout_s)
        except OSError as exc:
            raise DriverError(f"cannot reach the brick agent at {self.host}:{self.port} ({exc}); "
                              + START_HINT.format(port=self.port)) from None
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def request(self, message: dict) -> dict:
        if self.sock is None:
            raise ConnectionError("not connected")
        self._seq += 1
        message = dict(message, seq=self._seq)
        self.sock.sendall(encode_message(message))
        deadline = time.monotonic() + self.reply_timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"no reply within {self.reply_timeout_s} s")
            self.sock.settimeout(left)
            try:
                data = self.sock.recv(65536)
            except socket.timeout:
                raise TimeoutError(f"no reply within {self.reply_timeout_s} s") from None
            if not data:
                raise ConnectionError("the agent closed the connection")
            for reply in self._buffer.feed(data):
                # an error without seq ends the connection (refused: busy; a bad line)
                if reply.get("seq") == self._seq or ("seq" not in reply and not reply.get("ok")):
                    return reply

    def close(self) -> None:
        if self.sock is not None:
            try:
                self.sock.close()
            finally:
                self.sock = None

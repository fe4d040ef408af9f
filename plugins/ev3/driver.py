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

Tachometers read whole degrees since `start()` (the first reading is the
zero). Speeds are deg/s of the motor shaft, positive forward (m1: clockwise);
motors mounted the other way round go in `reversed_motors`.
"""
from __future__ import annotations

import os
import socket
import time

from executive import MOTORS, Driver
from executive import DriverError
from executive import Port, PortError, validate_values
from executive import SensorFrame

from .brick_agent import (DEFAULT_PORT, MOTOR_ROLES, DeviceError, Ev3Devices, LineBuffer,
                          ProtocolError, encode_message)

MOTOR_PORTS = ("outA", "outB", "outC", "outD", "")
SENSOR_PORTS = ("in1", "in2", "in3", "in4", "")
# driver setting -> device role of the brick-side layer
PORT_SETTINGS = {"left_motor": "left", "right_motor": "right", "m1": "m1", "m2": "m2",
                 "ultrasonic": "ultrasonic", "colour_left": "colour_left",
                 "colour_right": "colour_right"}
START_HINT = "start it on the brick: python3 brick_agent.py --port {port} --watchdog 0.5"


def _port(name, default, choices, what):
    return Port(name, "str", default, "", f"EV3 port of the {what} (\"\" = not fitted)",
                choices=choices, allow_ref=False)


class Ev3Driver(Driver):
    NAME = "ev3"
    DESCRIPTION = ("a LEGO EV3 through ev3dev2: on the brick (connection: local) or "
                   "through brick_agent.py over TCP (connection: agent)")
    PORTS = (
        Port("connection", "str", "agent", "", "local: ev3dev2 in this process; agent: "
             "brick_agent.py over TCP", choices=("local", "agent"), allow_ref=False),
        Port("agent_host", "str", "ev3dev.local", "", "host name or address of the brick agent",
             allow_ref=False),
        Port("agent_port", "int", DEFAULT_PORT, "", "TCP port of the brick agent", min=1,
             max=65535, allow_ref=False),
        Port("connect_timeout_s", "float", 5.0, "s", "how long to wait for the agent at start",
             min=0.01, allow_ref=False),
        Port("reply_timeout_s", "float", 1.0, "s", "how long one cycle may wait for the agent's "
             "reply before the driver gives up", min=0.001, allow_ref=False),
        Port("stop_action", "str", "brake", "", "how a motor stops at speed 0 and on stop_all",
             choices=("brake", "hold", "coast"), allow_ref=False),
        _port("left_motor", "outA", MOTOR_PORTS, "left drive motor (large)"),
        _port("right_motor", "outD", MOTOR_PORTS, "right drive motor (large)"),
        _port("m1", "outB", MOTOR_PORTS, "launcher loading/firing motor (medium)"),
        _port("m2", "outC", MOTOR_PORTS, "launcher cocking motor (medium)"),
        _port("ultrasonic", "in1", SENSOR_PORTS, "front ultrasonic sensor"),
        _port("colour_left", "in2", SENSOR_PORTS, "left colour sensor"),
        _port("colour_right", "in3", SENSOR_PORTS, "right colour sensor"),
        Port("reversed_motors", "list", [], "", "motors mounted so that positive speed turns "
             "them backwards (left, right, m1, m2): command and tachometer are negated",
             allow_ref=False),
        Port("fake_sysfs", "str", "", "", "local only: path of a fake ev3dev sysfs tree to use "
             "instead of /sys/class (tests, simulation)", allow_ref=False),
    )

    def __init__(self, **settings):
        try:
            settings = validate_values(self.PORTS, settings, "driver ev3")
        except PortError as exc:
            raise DriverError(str(exc)) from None
        bad = [m for m in settings["reversed_motors"] if m not in MOTOR_ROLES]
        if bad:
            raise DriverError(f"driver ev3: reversed_motors may only name {', '.join(MOTOR_ROLES)}; "
                              f"got {', '.join(map(str, bad))}")
        if settings["fake_sysfs"] and settings["connection"] != "local":
            raise DriverError("driver ev3: fake_sysfs applies to connection: local; for the agent "
                              "start brick_agent.py with --fake-sysfs PATH")
        super().__init__(**settings)
        self.ports = {role: settings[name] for name, role in PORT_SETTINGS.items()}
        self._devices: Ev3Devices | None = None
        self._link: _AgentLink | None = None
        self._speeds: dict[str, float] = {}      # the last speed commanded per motor
        self._frame = SensorFrame()
        self.watchdog_stops = 0
        self.agent_info: dict = {}

    @property
    def where(self) -> str:
        s = self.settings
        return f"{s['agent_host']}:{s['agent_port']}"

    # -- Driver ---------------------------------------------------------------
    def start(self) -> None:
        s = self.settings
        if s["connection"] == "local":
            root = s["fake_sysfs"] or None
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
        link = _AgentLink(s["agent_host"], s["agent_port"], s["connect_timeout_s"],
                          s["reply_timeout_s"])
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
        self.stop_all()
        if self._devices is not None:
            self._devices.close()
            self._devices = None
        if self._link is not None:
            self._link.close()
            self._link = None

    def stats(self) -> dict:
        return {"agent_watchdog_stops": self.watchdog_stops} if self._link is not None else {}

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
            raise DriverError(f"brick agent at {self.where}: {reply.get('error', 'no reason given')}")
        return reply

    @staticmethod
    def _to_frame(reading: dict) -> SensorFrame:
        return SensorFrame(t=float(reading["t"]),
                           tacho_deg={m: int(v) for m, v in reading["tacho"].items()},
                           ultrasonic_cm=reading.get("ultrasonic_cm"),
                           colour={side: float(v) for side, v in reading["colour"].items()})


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
                if reply.get("seq") == self._seq:
                    return reply

    def close(self) -> None:
        if self.sock is not None:
            try:
                self.sock.close()
            finally:
                self.sock = None

#!/usr/bin/env python3
"""iStallion brick agent: the EV3's motors and sensors over one TCP socket.

Runs on stock ev3dev (stretch: Python 3.5.3, python3-ev3dev2 2.1.0) with the
standard library and ev3dev2 only. It is one file so it is one file to copy:

    scp brick_agent.py robot@ev3dev.local:
    ssh -t robot@ev3dev.local python3 brick_agent.py --port 8765 --watchdog 0.5

This file holds three things, used by both connections of the ev3 driver:

* the device layer (`Ev3Devices`): opens the configured ports through the
  real ev3dev2 classes, checks what is plugged in, sets sensor modes, and
  runs one control cycle (`cycle(speeds) -> reading`). The executive's
  `local` connection imports it directly; the agent serves it over TCP.
* the wire protocol: newline-delimited JSON, one request and one reply per
  control cycle (`encode_message`, `LineBuffer`).
* the server (`AgentServer`, `main`): one client at a time, and every motor
  stops when the client disconnects, when no request arrives for the watchdog
  time, and when the agent exits (SIGTERM, SIGINT, SIGHUP, atexit).

The driving client keeps the brick while it sends: a new connection is
refused (one error line, then closed) unless the driving client has been
silent for the watchdog time or is gone; then the new one takes over and the
old one's motors stop. Sends never wait: a client that leaves more than
MAX_UNSENT_BYTES of replies unread has its requests left unread (so the
watchdog stops the motors), and one whose replies find no room for the
watchdog time is dropped. A request line longer than MAX_LINE_BYTES (or one
that is not a JSON object) gets an error line; the connection is closed and
the motors stop.

Requests (one JSON object per line, "seq" is echoed in the reply):
    {"op": "hello", "ports": {"left": "outA", ...}, "stop_action": "brake",
     "reversed": ["left"]}                      open devices, zero tachos
    {"op": "cycle", "seq": 7, "speeds": {"left": 180.0, "m1": 0}}
                                                apply speeds (deg/s), read all
    {"op": "stop"}                               stop every motor, read all
    {"op": "ping"}
Replies: {"ok": true, "seq": 7, "reading": {"t": s, "tacho": {"left": deg},
          "ultrasonic_cm": 25.5, "colour": {"left": 48.0, "right": 51.0}},
          "watchdog_stops": 0}
      or {"ok": false, "seq": 7, "error": "port in1: expected ..."}
An error without "seq" ends the connection: a refused client ("busy: ..."),
a line that is too long or not JSON.
"""
# Python 3.5: no f-strings, no variable annotations, json.loads needs str.
import argparse
import atexit
import contextlib
import json
import math
import os
import select
import signal
import socket
import sys
import time

PROTOCOL_VERSION = 1
AGENT_VERSION = "1.0"
DEFAULT_PORT = 8765
DEFAULT_WATCHDOG_S = 0.5
MAX_LINE_BYTES = 65536      # longest request line, without its newline
MAX_UNSENT_BYTES = 16384    # replies a client leaves unread before its requests wait
SEND_BUFFER_BYTES = 16384   # the kernel's send buffer per client: ~80 replies, so a client
                            # that reads nothing is found out at once, not after megabytes
RECEIVE_BYTES = 16384       # read per call: a batch of requests is a bounded batch of replies

MOTOR_ROLES = ("left", "right", "m1", "m2")
SENSOR_ROLES = ("ultrasonic", "colour_left", "colour_right")
ROLES = MOTOR_ROLES + SENSOR_ROLES

# The default robot (docs/conventions.md) on the brick's ports.
DEFAULT_PORTS = {"left": "outA", "right": "outD", "m1": "outB", "m2": "outC",
                 "ultrasonic": "in1", "colour_left": "in2", "colour_right": "in3"}

LARGE_MOTOR = "lego-ev3-l-motor"
MEDIUM_MOTOR = "lego-ev3-m-motor"
ULTRASONIC = "lego-ev3-us"
COLOUR = "lego-ev3-color"

# role -> (sysfs class, driver_name, what a person calls it)
EXPECTED = {
    "left": ("tacho-motor", LARGE_MOTOR, "a large motor"),
    "right": ("tacho-motor", LARGE_MOTOR, "a large motor"),
    "m1": ("tacho-motor", MEDIUM_MOTOR, "a medium motor"),
    "m2": ("tacho-motor", MEDIUM_MOTOR, "a medium motor"),
    "ultrasonic": ("lego-sensor", ULTRASONIC, "an ultrasonic sensor"),
    "colour_left": ("lego-sensor", COLOUR, "a colour sensor"),
    "colour_right": ("lego-sensor", COLOUR, "a colour sensor"),
}
SENSOR_MODES = {"ultrasonic": "US-DIST-CM", "colour_left": "COL-REFLECT",
                "colour_right": "COL-REFLECT"}
STOP_ACTIONS = ("brake", "hold", "coast")
# Every class a device at a port could show up in, to say what is there.
DEVICE_CLASSES = ("tacho-motor", "lego-sensor", "dc-motor", "servo-motor")


class DeviceError(Exception):
    """A port holds the wrong device, nothing, or lost its device."""


class ProtocolError(Exception):
    """A message that is not a JSON object on one line."""


# ---------------------------------------------------------------------------
# ev3dev2 import and root path

_ev3dev2 = None


def _import_ev3dev2(sysfs_root):
    """Import ev3dev2 late: FAKE_SYS must be set before its first import."""
    global _ev3dev2
    if _ev3dev2 is None:
        if sysfs_root and "ev3dev2" not in sys.modules:
            os.environ.setdefault("FAKE_SYS", "1")
            # a PC has no evdev; the buttons are not used, so say nothing about them
            import logging
            logging.getLogger("ev3dev2.button").setLevel(logging.ERROR)
        import ev3dev2
        import ev3dev2.motor
        import ev3dev2.sensor.lego
        _ev3dev2 = ev3dev2
    return _ev3dev2


@contextlib.contextmanager
def _device_root(ev3dev2, sysfs_root):
    """Point ev3dev2 at sysfs_root while devices are looked up.

    ev3dev2 reads Device.DEVICE_ROOT_PATH only when it looks a device up;
    an opened device keeps its absolute path, so trees can differ per
    Ev3Devices (per test) in one process.
    """
    if not sysfs_root:
        yield
        return
    saved = ev3dev2.Device.DEVICE_ROOT_PATH
    ev3dev2.Device.DEVICE_ROOT_PATH = os.path.abspath(sysfs_root)
    try:
        yield
    finally:
        ev3dev2.Device.DEVICE_ROOT_PATH = saved


def _finite(value, what):
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise DeviceError("{}: speed must be a number, got {!r}".format(what, value))
    if not math.isfinite(number):
        raise DeviceError("{}: speed must be finite, got {}".format(what, value))
    return number


# ---------------------------------------------------------------------------
# Device layer


class Ev3Devices(object):
    """The robot's devices on one brick, through the real ev3dev2 classes.

    ports: role -> port ("outA".."outD", "in1".."in4"); a role mapped to ""
    or None is not fitted. Motor speeds are degrees per second of the shaft,
    positive = forward (clockwise for m1) unless the role is in
    reversed_motors, which flips both the command and the tachometer.
    """

    def __init__(self, ports=None, stop_action="brake", reversed_motors=(), sysfs_root=None):
        self.ports = dict(DEFAULT_PORTS if ports is None else ports)
        unknown = sorted(set(self.ports) - set(ROLES))
        if unknown:
            raise DeviceError("unknown device role(s) {} (known: {})".format(
                ", ".join(unknown), ", ".join(ROLES)))
        if stop_action not in STOP_ACTIONS:
            raise DeviceError("stop_action must be one of {}, got {!r}".format(
                ", ".join(STOP_ACTIONS), stop_action))
        bad = sorted(set(reversed_motors) - set(MOTOR_ROLES))
        if bad:
            raise DeviceError("reversed motors must be among {}, got {}".format(
                ", ".join(MOTOR_ROLES), ", ".join(bad)))
        self.stop_action = stop_action
        self.sign = dict((m, -1 if m in reversed_motors else 1) for m in MOTOR_ROLES)
        self.sysfs_root = sysfs_root
        self.motors = {}        # role -> ev3dev2 motor
        self.sensors = {}       # role -> ev3dev2 sensor
        self.found = {}         # role -> driver_name
        self._count_per_rot = {}
        self._max_counts = {}
        self._zero = {}         # role -> position (counts) at open
        self._last_counts = {}  # role -> speed_sp last applied; 0 = stopped
        self._t0 = None

    # -- opening -------------------------------------------------------------
    def fitted(self):
        return [(role, self.ports[role]) for role in ROLES if self.ports.get(role)]

    def open(self):
        """Find and check every configured device; raise DeviceError naming
        each port with a problem and what was found there."""
        ev3dev2 = _import_ev3dev2(self.sysfs_root)
        errors = []
        by_port = {}
        for role, port in self.fitted():
            if port in by_port:
                errors.append("port {}: configured for both {} and {}".format(port, by_port[port], role))
            by_port[port] = role
        if errors:
            raise DeviceError("; ".join(errors))
        with _device_root(ev3dev2, self.sysfs_root):
            for role, port in self.fitted():
                cls, driver, what = EXPECTED[role]
                there = self._what_is_at(ev3dev2, port)
                if driver not in there:
                    found = ", ".join(there) if there else "nothing"
                    errors.append("port {}: expected {} ({}) for {}, found {}".format(
                        port, what, driver, role, found))
                    continue
                try:
                    self._open_one(ev3dev2, role, port)
                except Exception as exc:  # ev3dev2 raises several kinds
                    errors.append("port {}: could not open {} for {}: {}".format(port, what, role, exc))
        if errors:
            self.close()
            raise DeviceError("; ".join(errors))
        self._t0 = time.monotonic()
        for role, motor in self.motors.items():
            self._zero[role] = motor.position

    @staticmethod
    def _what_is_at(ev3dev2, port):
        """driver_names of every device whose address names this port."""
        found = []
        for cls in DEVICE_CLASSES:
            class_path = os.path.join(ev3dev2.Device.DEVICE_ROOT_PATH, cls)
            for name in ev3dev2.list_device_names(class_path, "*", address=port):
                device = ev3dev2.Device(cls, name, name_exact=True)
                try:
                    found.append(device.get_attr_string(None, "driver_name")[1])
                except Exception:
                    found.append("an unreadable {} device".format(cls))
        return found

    def _open_one(self, ev3dev2, role, port):
        lego = ev3dev2.sensor.lego
        motor_cls = {LARGE_MOTOR: ev3dev2.motor.LargeMotor, MEDIUM_MOTOR: ev3dev2.motor.MediumMotor}
        cls, driver, what = EXPECTED[role]
        if cls == "tacho-motor":
            motor = motor_cls[driver](address=port)
            if self.stop_action not in motor.stop_actions:
                raise DeviceError("stop action {} not supported (has {})".format(
                    self.stop_action, ", ".join(motor.stop_actions)))
            motor.stop_action = self.stop_action
            motor.stop()
            self.motors[role] = motor
            self._count_per_rot[role] = motor.count_per_rot
            self._max_counts[role] = motor.max_speed
            self._last_counts[role] = 0
        else:
            sensor = (lego.UltrasonicSensor if driver == ULTRASONIC else lego.ColorSensor)(address=port)
            mode = SENSOR_MODES[role]
            if mode not in sensor.modes:
                raise DeviceError("mode {} not offered (has {})".format(mode, ", ".join(sensor.modes)))
            if sensor.mode != mode:
                sensor.mode = mode
            self.sensors[role] = sensor
        self.found[role] = driver

    # -- one control cycle ---------------------------------------------------
    def counts_for(self, role, dps):
        """speed_sp (tacho counts/s) for a shaft speed in deg/s, clamped to max_speed."""
        cpr = self._count_per_rot[role]
        counts = int(round(self.sign[role] * dps * cpr / 360.0))
        limit = self._max_counts[role]
        return max(-limit, min(limit, counts))

    def apply(self, speeds):
        """Set motor speeds (deg/s); a motor not named keeps its last speed.

        Only changes are written; a non-zero speed is speed_sp followed by
        run-forever (ev3dev latches speed_sp at the command), zero is stop
        with the configured stop_action.
        """
        for role, dps in speeds.items():
            if role not in MOTOR_ROLES:
                raise DeviceError("unknown motor {!r} (known: {})".format(role, ", ".join(MOTOR_ROLES)))
            if role not in self.motors:
                continue  # not fitted on this robot
            counts = self.counts_for(role, _finite(dps, "motor " + role))
            if counts == self._last_counts[role]:
                continue
            motor = self.motors[role]
            try:
                if counts == 0:
                    motor.stop()
                else:
                    motor.run_forever(speed_sp=counts)
            except Exception as exc:
                raise DeviceError("port {} ({}): {}".format(self.ports[role], role, exc))
            self._last_counts[role] = counts

    def sample(self):
        """Every tachometer (whole degrees since open) and sensor value."""
        tacho = {}
        colour = {}
        ultrasonic = None
        role = None
        try:
            for role, motor in self.motors.items():
                counts = self.sign[role] * (motor.position - self._zero[role])
                cpr = self._count_per_rot[role]
                tacho[role] = counts if cpr == 360 else int(round(counts * 360.0 / cpr))
            for role, sensor in self.sensors.items():
                if role == "ultrasonic":
                    ultrasonic = float(sensor.distance_centimeters)
                else:
                    colour[role[len("colour_"):]] = float(sensor.reflected_light_intensity)
        except Exception as exc:
            raise DeviceError("port {} ({}): {}".format(self.ports.get(role), role, exc))
        return {"t": round(time.monotonic() - self._t0, 6), "tacho": tacho,
                "ultrasonic_cm": ultrasonic, "colour": colour}

    def cycle(self, speeds):
        """One control cycle: apply every speed, then read everything."""
        self.apply(speeds)
        return self.sample()

    def any_running(self):
        return any(counts != 0 for counts in self._last_counts.values())

    def stop_all(self):
        """Stop every opened motor; never raises, safe to repeat."""
        problems = []
        for role, motor in self.motors.items():
            try:
                motor.stop()
            except Exception as exc:
                problems.append("{}: {}".format(role, exc))
            self._last_counts[role] = 0
        return problems

    def close(self):
        self.stop_all()
        self.motors = {}
        self.sensors = {}


def stop_every_motor(sysfs_root=None):
    """Stop every tacho motor on the brick, configured or not (start-up, exit)."""
    try:
        ev3dev2 = _import_ev3dev2(sysfs_root)
        with _device_root(ev3dev2, sysfs_root):
            motors = list(ev3dev2.motor.list_motors())
    except Exception:
        return
    for motor in motors:
        try:
            motor.stop()
        except Exception:
            pass


# ---------------------------------------------------------------------------
# Wire protocol


def encode_message(message):
    """One message: compact JSON and a newline."""
    return (json.dumps(message, separators=(",", ":")) + "\n").encode("utf-8")


class LineBuffer(object):
    """Bytes from a stream in, whole JSON messages out.

    A line (without its newline) may be at most MAX_LINE_BYTES long: a longer
    one, complete or not, raises ProtocolError and the buffer starts empty.
    """

    def __init__(self):
        self._pending = b""

    def feed(self, data):
        self._pending += data
        messages = []
        while True:
            end = self._pending.find(b"\n")
            if end < 0:
                break
            line, self._pending = self._pending[:end], self._pending[end + 1:]
            if len(line) > MAX_LINE_BYTES:
                self._too_long()
            if line.strip():
                messages.append(decode_line(line))
        if len(self._pending) > MAX_LINE_BYTES:
            self._too_long()
        return messages

    def _too_long(self):
        self._pending = b""
        raise ProtocolError("a message longer than {} bytes".format(MAX_LINE_BYTES))


def decode_line(line):
    try:
        message = json.loads(line.decode("utf-8"))
    except ValueError as exc:
        raise ProtocolError("not JSON: {}".format(exc))
    if not isinstance(message, dict):
        raise ProtocolError("a message must be a JSON object")
    return message


# ---------------------------------------------------------------------------
# Server


def _log(text):
    sys.stderr.write("brick agent: {}\n".format(text))
    sys.stderr.flush()


class _Session(object):
    """The driving client: its socket (non-blocking), what it sent, what it has
    not read yet."""

    def __init__(self, sock, peer):
        self.sock = sock
        self.peer = peer
        self.buffer = LineBuffer()
        self.devices = None
        self.last_request = time.monotonic()
        self.tripped = False   # the watchdog stopped the motors since the last request
        self.unsent = b""       # replies the client has not taken yet
        self.stalled_since = None   # when sending last made no progress

    def backed_up(self):
        """Too many replies unread: the agent stops reading this client's requests."""
        return len(self.unsent) > MAX_UNSENT_BYTES

    def send(self, data=b""):
        """Send what the socket takes now, never waiting; raises OSError if the link is lost."""
        self.unsent += data
        if not self.unsent:
            return
        try:
            sent = self.sock.send(self.unsent)
        except (BlockingIOError, InterruptedError):
            sent = 0
        self.unsent = self.unsent[sent:]
        if not self.unsent or sent:
            self.stalled_since = None if not self.unsent else time.monotonic()
        elif self.stalled_since is None:
            self.stalled_since = time.monotonic()

    def stop(self):
        if self.devices is not None:
            for problem in self.devices.stop_all():
                _log("could not stop {}".format(problem))

    def close(self, last_words=None):
        """Stop the motors, say last_words if the socket takes them now, close."""
        self.stop()
        if self.devices is not None:
            self.devices.close()
            self.devices = None
        _close_socket(self.sock, None if last_words is None else self.unsent + last_words)


def _close_socket(sock, last_words=None):
    """Close a client's socket; last_words first if they fit without waiting,
    and what the client already sent is read away so they are not lost to a reset."""
    try:
        if last_words is not None:
            sock.setblocking(False)
            sock.send(last_words)
            for _ in range(16):
                if not sock.recv(65536):
                    break
    except OSError:
        pass
    try:
        sock.shutdown(socket.SHUT_RDWR)
    except OSError:
        pass
    try:
        sock.close()
    except OSError:
        pass


class AgentServer(object):
    """Serves Ev3Devices to one client at a time; see the module docstring."""

    def __init__(self, host="0.0.0.0", port=DEFAULT_PORT, watchdog_s=DEFAULT_WATCHDOG_S, sysfs_root=None):
        self.watchdog_s = watchdog_s
        self.sysfs_root = sysfs_root
        self.watchdog_stops = 0
        self.refused = 0
        self._refusal_logged = 0.0
        self.session = None
        self.signals = None
        self.listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.listener.bind((host, port))
        self.listener.listen(8)
        self.address = self.listener.getsockname()

    def serve_forever(self, signals=None):
        """Serve until a signal arrives (see _Signals); the motors stop on the way out."""
        self.signals = signals
        try:
            while signals is None or signals.received is None:
                self.serve_once()
        finally:
            self.shutdown()

    def _deadline(self, session, max_wait):
        """How long select may wait: until the watchdog or the send timeout is due."""
        timeout = max_wait
        due = []
        if session is not None and session.devices is not None and not session.tripped:
            due.append(session.last_request + self.watchdog_s)
        if session is not None and session.stalled_since is not None:
            due.append(session.stalled_since + self.watchdog_s)
        for t in due:
            left = max(0.0, t - time.monotonic())
            timeout = left if timeout is None else min(timeout, left)
        return timeout

    def serve_once(self, max_wait=None):
        """Wait for one event (a client, a request, a reply to send on, the
        watchdog) and handle it. Nothing here waits on a client: sends only
        take what the socket takes at once (see _Session.send)."""
        session = self.session
        readable = [self.listener]
        writable = []
        if session is not None:
            if not session.backed_up():
                readable.append(session.sock)
            if session.unsent:
                writable.append(session.sock)
        if self.signals is not None:
            readable.append(self.signals.wake_fd)
        ready, can_send, _ = select.select(readable, writable, [], self._deadline(session, max_wait))
        if self.signals is not None and self.signals.wake_fd in ready:
            self.signals.drain()
            if self.signals.received is not None:
                return  # serve_forever leaves and stops the motors
        if session is not None and session.sock in can_send:
            self._send(session)
        if session is not None and session is self.session and session.sock in ready:
            self._receive(session)
        if self.listener in ready:
            self._accept()
        self._check_timeouts()

    def _check_timeouts(self):
        """A client whose replies found no room for the watchdog time is dropped;
        a client silent for the watchdog time has its motors stopped."""
        session = self.session
        if session is None:
            return
        now = time.monotonic()
        if session.stalled_since is not None and now - session.stalled_since >= self.watchdog_s:
            self._drop(session, "reads no replies (none taken for {:.2f} s)".format(self.watchdog_s))
            return
        if (session.devices is not None and not session.tripped
                and now - session.last_request >= self.watchdog_s):
            session.tripped = True
            was_running = session.devices.any_running()
            session.stop()  # always: stopping a stopped motor costs nothing
            if was_running:
                self.watchdog_stops += 1
                _log("watchdog: no request for {:.2f} s, motors stopped".format(self.watchdog_s))

    def _accept(self):
        """The take-over rule: a new client gets the brick when there is no
        client, or the one there has been silent for the watchdog time (its
        motors are stopped and it is dropped); otherwise it is refused."""
        try:
            sock, peer = self.listener.accept()
        except OSError:
            return
        sock.setblocking(False)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER_BYTES)
        old = self.session
        if old is not None:
            silent = time.monotonic() - old.last_request
            if silent < self.watchdog_s:
                self._refuse(sock, peer, old, silent)
                return
            _log("client {} replaces {} (silent for {:.2f} s); motors stopped".format(peer, old.peer, silent))
            old.close()
        else:
            _log("client {} connected".format(peer))
        self.session = _Session(sock, peer)

    def _refuse(self, sock, peer, driving, silent):
        self.refused += 1
        error = ("busy: client {}:{} is driving (last request {:.2f} s ago); a new client gets in "
                 "once it disconnects or is silent for {:.2f} s").format(
                     driving.peer[0], driving.peer[1], silent, self.watchdog_s)
        _close_socket(sock, encode_message({"ok": False, "error": error}))
        now = time.monotonic()
        if now - self._refusal_logged >= 1.0:   # a flood of connections is not a flood of lines
            self._refusal_logged = now
            _log("refused client {}: {} (refused so far: {})".format(peer, error, self.refused))

    def _drop(self, session, why, last_words=None):
        _log("client {} {}; motors stopped".format(session.peer, why))
        session.close(last_words)
        if self.session is session:
            self.session = None

    def _send(self, session):
        try:
            session.send()
            return True
        except OSError as exc:
            self._drop(session, "lost ({})".format(exc))
            return False

    def _receive(self, session):
        try:
            data = session.sock.recv(RECEIVE_BYTES)
        except (BlockingIOError, InterruptedError):
            return
        except OSError as exc:
            self._drop(session, "lost ({})".format(exc))
            return
        if not data:
            self._drop(session, "disconnected")
            return
        try:
            messages = session.buffer.feed(data)
        except ProtocolError as exc:
            reply = {"ok": False, "error": "{}; closing the connection".format(exc),
                     "watchdog_stops": self.watchdog_stops}
            self._drop(session, "sent {}".format(exc), encode_message(reply))
            return
        out = []
        for message in messages:
            session.last_request = time.monotonic()
            session.tripped = False
            reply = self._handle(session, message)
            if "seq" in message:
                reply["seq"] = message["seq"]
            reply["watchdog_stops"] = self.watchdog_stops
            out.append(encode_message(reply))
        try:
            session.send(b"".join(out))
        except OSError as exc:
            self._drop(session, "lost ({})".format(exc))

    def _handle(self, session, message):
        op = message.get("op")
        try:
            if op == "hello":
                if session.devices is not None:
                    session.devices.close()
                    session.devices = None
                devices = Ev3Devices(ports=message.get("ports"),
                                     stop_action=message.get("stop_action", "brake"),
                                     reversed_motors=message.get("reversed", ()),
                                     sysfs_root=self.sysfs_root)
                devices.open()
                session.devices = devices
                return {"ok": True, "protocol": PROTOCOL_VERSION, "agent": AGENT_VERSION,
                        "python": "{}.{}.{}".format(*sys.version_info[:3]),
                        "watchdog_s": self.watchdog_s, "devices": devices.found,
                        "reading": devices.sample()}
            if op == "ping":
                return {"ok": True}
            if op not in ("cycle", "stop"):
                return {"ok": False, "error": "unknown op {!r} (known: hello, cycle, stop, ping)".format(op)}
            if session.devices is None:
                return {"ok": False, "error": "send hello before {}".format(op)}
            if op == "stop":
                session.stop()
                return {"ok": True, "reading": session.devices.sample()}
            speeds = message.get("speeds") or {}
            if not isinstance(speeds, dict):
                raise DeviceError("speeds must be a mapping of motor to deg/s")
            return {"ok": True, "reading": session.devices.cycle(speeds)}
        except DeviceError as exc:
            session.stop()
            return {"ok": False, "error": str(exc)}
        except Exception as exc:  # keep serving, but never leave motors running
            session.stop()
            _log("unexpected error on {}: {!r}".format(op, exc))
            return {"ok": False, "error": "agent error on {}: {!r}".format(op, exc)}

    def shutdown(self):
        if self.session is not None:
            self._drop(self.session, "closed by agent shutdown")
        try:
            self.listener.close()
        except OSError:
            pass
        stop_every_motor(self.sysfs_root)


class _Shutdown(BaseException):
    pass


class _Signals(object):
    """SIGTERM, SIGINT, SIGHUP as an exit request the server cannot miss.

    The handler raises _Shutdown to break out of whatever is running, but an
    exception raised from a handler can be lost: one that fires while a file
    object is being finalized (ev3dev2's attribute files, when devices are
    released) is silently dropped by io. So the handler also records the
    signal, and signal.set_wakeup_fd puts a byte on a pipe that the server's
    select() watches: the loop ends on the record either way.
    """

    def __init__(self):
        self.received = None
        self.wake_fd, self._write_fd = os.pipe()
        os.set_blocking(self.wake_fd, False)
        os.set_blocking(self._write_fd, False)
        signal.set_wakeup_fd(self._write_fd)

    def handler(self, signum, frame):
        if self.received is not None:
            return  # already on the way out: let the shutdown finish
        self.received = signum
        raise _Shutdown(signum)

    def drain(self):
        try:
            while os.read(self.wake_fd, 512):
                pass
        except OSError:
            pass


def main(argv=None):
    parser = argparse.ArgumentParser(description="iStallion EV3 brick agent")
    parser.add_argument("--host", default="0.0.0.0", help="address to listen on (default all)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help="TCP port (0 = any free port)")
    parser.add_argument("--watchdog", type=float, default=DEFAULT_WATCHDOG_S,
                        help="stop the motors after this many seconds without a request")
    parser.add_argument("--fake-sysfs", default=None, help="an ev3dev-like tree to use instead of /sys/class")
    args = parser.parse_args(argv)
    if not args.watchdog > 0:
        parser.error("--watchdog must be > 0")
    if not 0 <= args.port <= 65535:   # else bind() raises OverflowError: a traceback
        parser.error("--port must be 0 to 65535, got {}".format(args.port))
    if args.fake_sysfs is not None and not os.path.isdir(args.fake_sysfs):   # else it served no devices
        parser.error("--fake-sysfs {}: no such folder".format(args.fake_sysfs))
    root = args.fake_sysfs
    atexit.register(stop_every_motor, root)
    signals = _Signals()
    for signum in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):   # the agent runs on Linux (ev3dev)
        # under nohup SIGHUP arrives ignored: keep it so, the agent outlives the ssh session
        if signal.getsignal(signum) != signal.SIG_IGN:
            signal.signal(signum, signals.handler)
    try:
        stop_every_motor(root)  # whatever a previous program left running
        try:
            server = AgentServer(args.host, args.port, args.watchdog, root)
        except OSError as exc:
            _log("cannot listen on {}:{}: {}".format(args.host, args.port, exc))
            return 2
        print("brick agent listening on {}:{} (watchdog {:.2f} s)".format(
            server.address[0], server.address[1], args.watchdog))
        sys.stdout.flush()
        server.serve_forever(signals)
    except (_Shutdown, KeyboardInterrupt):
        pass
    if signals.received is not None:
        _log("signal {}: motors stopped, exiting".format(signals.received))
    return 0


if __name__ == "__main__":
    sys.exit(main())

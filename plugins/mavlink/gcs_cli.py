"""`istallion gcs`: a small ground station for an iStallion robot, plain MAVLink 2.

    istallion gcs [--url udpout:ROBOT:14550] COMMAND ...
      send FILE        set the parameters and upload the items of an instructions file
      run FILE         send FILE, start the mission and watch it to its end
      start | pause | continue | stop | estop
      fire [N]         fire N balls now (default 1)
      watch            one live line of status (the robot's time, state, item, pose, balls) and the
                       robot's messages until the mission ends; the last line is its end state
      params | get NAME | set NAME VALUE | mission

Exit codes: 0 done / accepted, 1 refused, failed, or no answer, 2 bad input.
"""
from __future__ import annotations

import argparse
import math
import sys
import time

from executive import SourceErrors, did_you_mean, load_instructions

from .gcs_client import GCSError, GCSTimeout, GroundStation, item_record
from .keys import DEFAULT_KEY_ENV, SigningKeyError, load_signing_key
from .params import decode_param_value
from .telemetry import ENDED_STATES
from .urls import url_problem

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
DEFAULT_URL = "udpout:127.0.0.1:14550"


class BadInput(Exception):
    """A problem with the user's input: one line, exit 2."""


# ---- instructions files ------------------------------------------------------------

def read_instructions(path: str) -> tuple[dict, list]:
    """(parameters, items) of an instructions file: the format of `--instructions`,
    read and checked by the executive's own loader."""
    try:
        ins = load_instructions(path)
    except SourceErrors as exc:
        raise BadInput(str(exc.errors[0]) if exc.errors else str(exc)) from None
    try:
        return dict(ins.parameters), [item_record(dict(it)) for it in ins.items]
    except (TypeError, ValueError) as exc:
        raise BadInput(f"{path}: {exc}") from None


# ---- watching ------------------------------------------------------------------------

def status_line(telemetry: dict, params: dict, elapsed: float) -> str:
    """[time] state, item, pose, balls.  The time is the robot's (its run time, simulated in
    a simulation) once it has sent a pose, else the time this ground station has watched."""
    if telemetry.get("time_s") is not None:
        elapsed = telemetry["time_s"]
    pose = telemetry["pose"]
    where = "pose unknown"
    if pose is not None:
        theta = pose["theta_deg"]
        where = f"x {pose['x_cm']:6.1f} y {pose['y_cm']:6.1f} cm" + (f"  θ {theta:5.1f}°" if theta is not None else "")
    item = ""
    if telemetry["mission_total"]:
        item = f"  item {telemetry['mission_current'] + 1}/{telemetry['mission_total']}"
    balls = f"  balls {int(params['BALLS'])}" if "BALLS" in params else ""
    return f"[{elapsed:6.1f} s] {telemetry['state'] or '?':<8}{item}  {where}{balls}"


def watch(gcs: GroundStation, out, silence_s: float = 5.0, until_end: bool = True) -> int:
    """Print the status line (live on a terminal) and every STATUSTEXT until the mission ends."""
    live = hasattr(out, "isatty") and out.isatty()
    t0 = last_heard = time.monotonic()
    next_line = 0.0
    printed = 0
    params: dict = {}
    state = None
    while True:
        for m in gcs.poll():
            last_heard = time.monotonic()
            if m.get_type() == "PARAM_VALUE":
                params[m.param_id] = decode_param_value(m.param_value, m.param_type)
        tel = gcs.telemetry()
        state = tel["state"]
        now = time.monotonic()
        for severity, text in gcs.statustexts[printed:]:
            out.write(("\r\033[K" if live else "") + f"  {_SEVERITY_NAMES.get(severity, severity)}: {text}\n")
        printed = len(gcs.statustexts)
        if live or now >= next_line:
            line = status_line(tel, params, now - t0)
            out.write("\r\033[K" + line if live else line + "\n")
            next_line = now + 1.0
        out.flush()
        if until_end and state in ENDED_STATES:     # the end state, with its final pose
            line = status_line(tel, params, now - t0)
            out.write(("\r\033[K" + line + "\n" if live else line + "\n") + f"mission {state}\n")
            out.flush()
            return EXIT_OK if state == "done" else EXIT_FAILED
        if now - last_heard > silence_s:
            out.write(("\n" if live else "") + f"no word from the vehicle for {silence_s:g} s "
                      f"(last state: {state or 'unknown'})\n")
            return EXIT_FAILED
        time.sleep(0.05)


_SEVERITY_NAMES = {0: "emergency", 1: "alert", 2: "critical", 3: "error", 4: "warning", 5: "notice",
                   6: "info", 7: "debug"}


# ---- the command line ------------------------------------------------------------------

def _seconds(text: str) -> float:
    """A wait in seconds: a finite number above 0 (nan would wait forever)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"seconds, a number above 0, got {text!r}")
    return value


def _whole_number(lo: int, hi: int, what: str):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = lo - 1
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{what}, a whole number {lo} to {hi}, got {text!r}")
        return value
    return parse


def build_parser() -> argparse.ArgumentParser:
    def connection(p, suppress: bool):
        d = (lambda v: argparse.SUPPRESS) if suppress else (lambda v: v)
        p.add_argument("--url", default=d(DEFAULT_URL), help=f"the robot's link (default {DEFAULT_URL}; "
                       "the robot listens with udpin:0.0.0.0:14550)")
        p.add_argument("--key-env", default=d(DEFAULT_KEY_ENV), dest="key_env",
                       help=f"environment variable with the signing key (default {DEFAULT_KEY_ENV})")
        p.add_argument("--key-file", default=d(None), dest="key_file", help="file with the signing key")
        p.add_argument("--system", type=_whole_number(1, 255, "a MAVLink system id"), default=d(1),
                       help="the robot's MAVLink system id (default 1)")
        p.add_argument("--timeout", type=_seconds, default=d(10.0),
                       help="seconds to wait for the robot's first HEARTBEAT (default 10)")

    p = argparse.ArgumentParser(prog="istallion gcs", description="A small MAVLink 2 ground station for an "
                                "iStallion robot: send instructions, start, pause, stop, watch.")
    connection(p, False)
    sub = p.add_subparsers(dest="action", required=True, metavar="COMMAND")
    common = argparse.ArgumentParser(add_help=False)
    connection(common, True)

    def add(name, help_text):
        return sub.add_parser(name, help=help_text, parents=[common])

    add("send", "set the parameters and upload the items of an instructions file").add_argument("file")
    r = add("run", "send an instructions file, start, and watch the mission to its end")
    r.add_argument("file")
    add("start", "start the mission (MISSION_START)")
    add("pause", "hold still (DO_PAUSE_CONTINUE 0)")
    add("continue", "carry on after a pause (DO_PAUSE_CONTINUE 1)")
    add("stop", "end the run: motors stopped, the run ends (disarm)")
    add("estop", "emergency stop (DO_FLIGHTTERMINATION): motors stopped at once, the run fails")
    f = add("fire", "fire balls now (MAV_CMD_USER_1)")
    f.add_argument("count", nargs="?", type=_whole_number(1, 255, "balls to fire"), default=1)
    w = add("watch", "a live line of status and the robot's messages until the mission ends")
    w.add_argument("--forever", action="store_true", help="keep watching after the mission ended")
    add("params", "list the parameters")
    g = add("get", "read one parameter")
    g.add_argument("name")
    s = add("set", "set one parameter (the robot echoes what it kept)")
    s.add_argument("name")
    s.add_argument("value", type=float)
    add("mission", "download and list the mission items")
    return p


def _run(args, out) -> int:
    try:
        key = load_signing_key(args.key_env or None, args.key_file)
    except SigningKeyError as exc:
        raise BadInput(str(exc)) from None
    instructions = read_instructions(args.file) if args.action in ("send", "run") else None
    problem = url_problem(args.url)
    if problem:
        raise BadInput(f"--url {args.url}: {problem}")
    try:
        gcs = GroundStation(args.url, signing_key=key, target_system=args.system)
    except Exception as exc:          # pymavlink: a bad URL, a port in use
        raise BadInput(f"cannot open {args.url}: {exc}") from None
    try:
        try:
            gcs.connect(timeout=args.timeout)
        except GCSError:
            print(f"istallion gcs: no HEARTBEAT from system {args.system} on {args.url} in "
                  f"{args.timeout:g} s", file=sys.stderr)
            return EXIT_FAILED
        return _act(gcs, args, instructions, out)
    except GCSError as exc:
        print(f"istallion gcs: {refusal(args.action, exc)}", file=sys.stderr)
        return EXIT_FAILED
    except ValueError as exc:          # an instructions value no parameter can carry
        raise BadInput(str(exc)) from None
    finally:
        gcs.close()


def refusal(action: str, exc: GCSError) -> str:
    """What went wrong, with the vehicle's reason when it gave one (its STATUSTEXT)."""
    reason = exc.reason
    if not reason:
        return f"{action}: {exc}"
    return reason + (f" ({exc.result_name})" if exc.result_name else "")


def _act(gcs, args, instructions, out) -> int:
    """One action on a connected ground station; its exit code."""
    a = args.action
    if a in ("send", "run"):
        params, items = instructions
        done = gcs.send_instructions(params, items)
        sets = ", ".join(f"{pid}={value:g}" for pid, value in done)
        out.write(f"sent {args.file}: {len(done)} parameters{' (' + sets + ')' if sets else ''}, "
                  f"{len(items)} mission items\n")
        if a == "send":
            return EXIT_OK
        gcs.start()
        out.write("mission started\n")
        return watch(gcs, out)
    if a == "watch":
        return watch(gcs, out, until_end=not args.forever)
    if a in QUERIES:
        QUERIES[a](gcs, args, out)
        return EXIT_OK
    COMMANDS[a](gcs, args)
    out.write(f"{a}: accepted\n")
    return EXIT_OK


def _params(gcs, args, out) -> None:
    for name, value in gcs.fetch_params().items():
        out.write(f"{name:<16} {value:g}\n")


def _mission(gcs, args, out) -> None:
    items = gcs.download_mission()
    if not items:   # a silent exit 0 read as a hang or a lost answer
        out.write("no mission items\n")
    for seq, item in enumerate(items):
        what = (f"waypoint ({item['point'][0]:g}, {item['point'][1]:g}) tiles"
                if item["kind"] == "waypoint" else f"fire {item['count']}")
        out.write(f"{seq:3d} {what}\n")


def _one_param(gcs, args, out) -> None:
    """get / set NAME: the value the robot answered. A vehicle ignores a name it does not have
    (the MAVLink parameter protocol), so on no answer its list says whether that was why."""
    name = args.name.upper()
    try:
        value = gcs.get_param(name) if args.action == "get" else gcs.set_param(name, args.value)
    except GCSTimeout:
        try:
            names = list(gcs.fetch_params())
        except GCSError:
            names = None
        if names and name not in names:
            raise BadInput(f"{args.action}: the robot has no parameter {name}{did_you_mean(name, names)} "
                           f"('istallion gcs params' lists them)") from None
        raise
    out.write(f"{name} {value:g}\n")


# actions that print what the robot answered
QUERIES = {
    "params": _params,
    "get": _one_param,
    "set": _one_param,
    "mission": _mission,
}
# commands: "accepted" once the robot ACKed them
COMMANDS = {
    "start": lambda gcs, args: gcs.start(),
    "pause": lambda gcs, args: gcs.pause(),
    "continue": lambda gcs, args: gcs.resume(),
    "stop": lambda gcs, args: gcs.stop(),
    "estop": lambda gcs, args: gcs.estop(),
    "fire": lambda gcs, args: gcs.fire(args.count),
}


def main(argv: list[str], out=None) -> int:
    out = out or sys.stdout
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:         # argparse printed its usage line
        return EXIT_OK if exc.code == 0 else EXIT_BAD_INPUT
    try:
        return _run(args, out)
    except BadInput as exc:
        print(f"istallion gcs: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        out.write("\n")
        return EXIT_FAILED


main.help = "a small MAVLink ground station: send instructions, start, pause, stop, watch"

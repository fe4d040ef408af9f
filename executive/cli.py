"""The `istallion` command line (README: "The command line"). Each command
lives in its own module: cli_files (validate, show, plugins), cli_run (sim,
run), cli_sweep (sweep); plugins add their own (`istallion gcs`)."""
from __future__ import annotations

import argparse
import os
import signal
import sys
from importlib import metadata

from .cli_coverage import coverage_parser
from .cli_files import cmd_plugins, cmd_show, cmd_validate, validate_options
from .cli_run import _run_options, cmd_run, cmd_sim
from .cli_sweep import _sweep_parser
from .errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERNAL, EXIT_OK, IStallionError, SourceErrors, Stopped
from .registry import default_registry


def _print_errors(exc: IStallionError) -> None:
    for line in str(exc).splitlines() or [type(exc).__name__]:
        print(line, file=sys.stderr)


BUILTIN_COMMANDS = ("validate", "show", "plugins", "sim", "sweep", "run", "coverage")


def build_parser(registry) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="istallion", description="Behaviour-tree mission executive for "
                                "small differential-drive robots.")
    p.add_argument("--version", action="version", version=f"istallion {_version()}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    v = sub.add_parser("validate", help="check missions, robot configs, fields and instructions, "
                       "alone or together")
    validate_options(v, registry)
    v.set_defaults(func=cmd_validate)

    s = sub.add_parser("show", help="draw a mission tree: node types and parameters "
                       "(with --trace: the statuses at a tick)")
    s.add_argument("mission")
    s.add_argument("--format", choices=("ascii", "dot", "svg", "png"), default="ascii",
                   help="ascii (default), dot (Graphviz source), svg or png (need Graphviz's dot)")
    s.add_argument("--output", "-o", help="the file to write (svg/png: default MISSION.svg/.png; ascii and "
                   "dot: default stdout)")
    s.add_argument("--trace", metavar="TRACE", help="a trace of this mission: each node's status and "
                   "latest feedback at tick --tick")
    s.add_argument("--tick", type=int, metavar="N", help="with --trace: the tick (default the last; 0: "
                   "before the first)")
    s.add_argument("--substitute", metavar="RULES", help="the mission with these substitution rules applied "
                   "(as sim --substitute ran it)")
    s.set_defaults(func=cmd_show)

    pl = sub.add_parser("plugins", help="list behaviours and module implementations")
    pl.add_argument("--json", action="store_true")
    pl.set_defaults(func=cmd_plugins)

    sm = sub.add_parser("sim", help="run a mission in the simulator")
    _run_options(sm, True)
    sm.set_defaults(func=cmd_sim)
    _sweep_parser(sub)
    r = sub.add_parser("run", help="run a mission on a robot (wall clock)")
    _run_options(r, False)
    r.add_argument("--allow-unsigned-fire", action="store_true",
                   help="allow the fire command on a link without signing")
    r.set_defaults(func=cmd_run)
    coverage_parser(sub)
    # plugin commands are listed in the help; main() hands them their own argv
    for name, run in sorted(plugin_commands(registry).items()):
        sub.add_parser(name, help=getattr(run, "help", f"{name} (plugin command)"), add_help=False)
    return p


def _version() -> str:
    try:
        return metadata.version("istallion")
    except metadata.PackageNotFoundError:  # run from a checkout that was never installed
        return "unknown (not installed)"


def plugin_commands(registry) -> dict:
    """The plugins' commands; one named like a built-in command never replaces it."""
    return {n: run for n, run in registry.commands.items() if n not in BUILTIN_COMMANDS}


def main(argv: list[str] | None = None) -> int:
    """The command line; Ctrl-C or SIGTERM at any moment (plugins loading too) is one
    line and exit 1, never a traceback."""
    old = _set_handler(signal.SIGTERM, _raise_stopped)
    try:
        return _main(argv)
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM (Stopped)
        held = _set_handler(signal.SIGINT, signal.SIG_IGN)  # a second one must not break the line
        _set_handler(signal.SIGTERM, signal.SIG_IGN)
        print(f"istallion: {str(exc) or 'interrupted'}", file=sys.stderr)
        _set_handler(signal.SIGINT, held)
        return EXIT_FAILED
    finally:
        _set_handler(signal.SIGTERM, old)


def _raise_stopped(signum, frame):
    raise Stopped("stopped by SIGTERM")


def _set_handler(signum, handler):
    """Set a signal's handler; the old one (None off the main thread, where it stays)."""
    try:
        return signal.signal(signum, handler) if handler is not None else None
    except (ValueError, TypeError):
        return None


def _main(argv: list[str] | None) -> int:
    try:
        registry = default_registry()
    except IStallionError as exc:
        _print_errors(exc)
        return EXIT_BAD_INPUT
    for line in registry.broken:
        print(f"istallion: warning: {line}", file=sys.stderr)
    for name in sorted(set(registry.commands) & set(BUILTIN_COMMANDS)):
        print(f"istallion: warning: plugin '{registry.origins.get('c:' + name)}' defines a command "
              f"'{name}', which is built in; ignored", file=sys.stderr)
    argv = sys.argv[1:] if argv is None else list(argv)
    commands = plugin_commands(registry)
    if argv and argv[0] in commands:  # a plugin's command parses its own options
        return commands[argv[0]](argv[1:])
    parser = build_parser(registry)
    args = parser.parse_args(argv)
    try:
        return args.func(args, registry)
    except SourceErrors as exc:
        _print_errors(exc)
        return EXIT_BAD_INPUT
    except IStallionError as exc:
        print(f"istallion: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # never a traceback for the user; say what and where
        tb = exc.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        where = f" ({os.path.basename(tb.tb_frame.f_code.co_filename)}:{tb.tb_lineno})" if tb else ""
        print(f"istallion: internal error: {type(exc).__name__}: {exc}{where}", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover - python -m executive.cli
    sys.exit(main())

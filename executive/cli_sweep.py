"""`istallion sweep`: many simulated trials in parallel."""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import shlex
import sys
import time

from .cli_run import DEFAULT_ROBOT, _load_run_inputs, check_out, default_robot
from .errors import EXIT_FAILED, EXIT_OK, IStallionError
from .ports import INT_LIMIT
from .roles import SimulatedDriver

MAX_TRIALS = 100_000   # about 17 hours of the competition on 2 jobs


def cmd_sweep(args, registry) -> int:
    from .sweep import SweepStop

    # from here to sweep.json written, a Ctrl-C or SIGTERM stops the sweep, never cuts the writing short
    with SweepStop() as stop:
        return _sweep(args, registry, stop)


def _sweep(args, registry, stop) -> int:
    from .sweep import TrialSpec, internal_error, prepare_plot, prune_traces, run_sweep, summarize, sweep_running_flag

    _check_numbers(args)
    _check_sets(args)
    args.instructions = None
    mission, config, overrides, _, _ = _load_run_inputs(args, registry, need_sim=True)
    robot = args.robot or default_robot()
    sweep_settings = _sweep_settings(args, config.modules["driver"].cls)
    # the sweep's own settings first, the user's (--field, --set) over them: the user wins
    trial_overrides = {role: dict(v) for role, v in overrides.items()}
    trial_overrides["driver"] = {**sweep_settings, **overrides.get("driver", {})}
    trial_overrides["driver"].pop("seed", None)
    field = trial_overrides["driver"].pop("field", None)
    out = args.out or os.path.join("out", "sweep_" + os.path.splitext(os.path.basename(args.mission))[0])
    command = _reproduce_command(args, robot, sweep_settings, overrides.get("driver", {}))
    specs = [TrialSpec(os.path.abspath(args.mission), os.path.abspath(robot), args.seed + i, trial_overrides,
                       _abspath(field), trace_dir=os.path.abspath(out), keep_traces=args.keep_traces,
                       max_error_cm=args.max_error_cm, min_hits=args.min_hits,
                       substitute=_abspath(args.substitute), substitute_as=args.substitute,
                       faults=_abspath(args.faults),
                       running_flag=sweep_running_flag(os.path.abspath(out))) for i in range(args.n)]
    check_out(out)  # a folder that cannot take sweep.json: one line, exit 2, before any trial runs
    prune_traces(out, [])  # an older sweep's traces in this folder would be taken for this one's
    t0 = time.perf_counter()
    records: list = []
    bug = None
    flag = specs[0].running_flag
    open(flag, "w").close()
    try:
        # the picture's imports on the core the first idle worker frees, not after the last trial
        run_sweep(specs, args.jobs, scheduler=args.scheduler, progress=not args.quiet, records=records, stop=stop,
                  on_idle=prepare_plot)
    except KeyboardInterrupt:  # outside a trial: keep what finished
        if not stop.stop:
            stop.note("SIGINT")
    except IStallionError:  # bad input (a scheduler that cannot be reached): nothing ran
        raise
    except Exception as exc:  # a bug in a trial: the sweep stops, what finished is still written
        bug = exc
        if not stop.stop:
            stop.note(internal_error(exc))
    finally:   # first: a trial a cluster still runs, or starts now, writes nothing from here on
        with contextlib.suppress(FileNotFoundError):
            os.remove(flag)
    prune_traces(out, records)  # what an interrupted trial left half-written
    s = summarize(mission.name, records, time.perf_counter() - t0, args.jobs, command)
    s.update(seed=args.seed, command=command, cwd=os.getcwd(), min_success=args.min_success,
             scheduler=args.scheduler, **stop.summary(specs, records))
    code = _report(s, args, out, records)
    if bug is not None:
        raise bug  # the command line's one line for an internal error, exit 3
    return code


def _report(s: dict, args, out: str, records: list) -> int:
    """sweep.json and the table; the exit code."""
    from .sweep import print_table, write_sweep

    if s["interrupted"]:
        print(f"istallion: interrupted after {len(records)} of {s['trials_planned']} trials "
              f"({s['interrupted_by']}; {len(s['interrupted_seeds'])} stopped part-way, "
              f"{len(s['not_run_seeds'])} not run); writing those", file=sys.stderr)
    paths = write_sweep(s, out) if records or s["interrupted"] else []
    if records:
        print_table(s)
    if paths:
        print(f"wrote {', '.join(paths)}")
    if s["interrupted"]:
        return EXIT_FAILED
    if not records or len([r for r in records if r["success"]]) < args.min_success * len(records):
        sys.stdout.flush()  # after the table, also when both go to one file
        print(f"istallion: success rate {100 * s['success_rate']:.1f} % is below --min-success "
              f"{100 * args.min_success:g} %", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _abspath(field: str | None) -> str | None:
    """A field as the workers (maybe on other machines) find it; a name the driver looks up
    itself (in the repository) stays as it is."""
    return os.path.abspath(field) if field and os.path.exists(field) else field


def _check_numbers(args) -> None:
    if args.n < 1:
        raise IStallionError("-n must be at least 1")
    if args.n > MAX_TRIALS:  # every trial's spec is built up front: a typo of -n must not eat the memory
        raise IStallionError(f"-n must be at most {MAX_TRIALS:,}, got {args.n}")
    if args.seed < 0 or args.seed + args.n - 1 >= INT_LIMIT:  # what the simulator's int seed setting takes
        raise IStallionError(f"--seed: the trials' seeds {args.seed}..{args.seed + args.n - 1} must be "
                             f"0 to {INT_LIMIT - 1}")
    if args.jobs < 1:
        raise IStallionError("--jobs must be at least 1")
    if args.min_hits is not None and args.min_hits < 0:
        raise IStallionError(f"--min-hits must be 0 or more, got {args.min_hits}")
    if args.max_error_cm is not None and not 0.0 <= args.max_error_cm < float("inf"):  # also refuses nan
        raise IStallionError(f"--max-error-cm is a distance in cm, 0 or more, got {args.max_error_cm:g}")
    if not 0.0 <= args.min_success <= 1.0:  # also refuses nan
        raise IStallionError(f"--min-success is a fraction between 0 and 1 (e.g. 0.95 for 95 %), "
                             f"got {args.min_success:g}")


def _check_sets(args) -> None:
    """A trial's seed is the sweep's to give (--seed + i): a --set of it would not reproduce."""
    for item in args.set or []:
        if item.split("=", 1)[0].strip() == "driver.seed":
            raise IStallionError(f"--set {item}: trial i of a sweep has the seed --seed + i; give --seed instead")


def _sweep_settings(args, driver) -> dict:
    """What a randomized trial changes (the driver's SWEEP_SETTINGS), when the trials are
    randomized: with --randomize, or by default when no --field is given."""
    randomize = args.randomize if args.randomize is not None else not args.field
    if not randomize:
        return {}
    settings = dict(driver.SWEEP_SETTINGS) if issubclass(driver, SimulatedDriver) else {}
    if not settings and args.randomize:
        raise IStallionError(f"--randomize: the '{driver.NAME}' driver has no randomized trials "
                             f"(its SWEEP_SETTINGS are empty)")
    return settings


def _reproduce_command(args, robot: str, sweep_settings: dict, user_driver: dict) -> str:
    """The `istallion sim` command that reruns a trial (with --seed added), quoted for a shell:
    the sweep's own settings the user did not set, then the user's --field and --set as given."""
    words = ["istallion", "sim", args.mission, "--robot", robot]
    if args.field:
        words += ["--field", args.field]
    if args.substitute:
        words += ["--substitute", args.substitute]
    if args.faults:
        words += ["--faults", args.faults]
    for key, value in sweep_settings.items():
        if key not in user_driver:
            words += ["--set", f"driver.{key}={json.dumps(value)}"]
    for item in args.set or []:
        words += ["--set", item]
    return shlex.join(words)


def _sweep_parser(sub) -> None:
    sw = sub.add_parser(
        "sweep", help="N simulated trials in parallel (random layouts, or a given field)",
        description="Run N simulated trials of a mission in parallel; trial i has seed SEED+i. "
                    "Exits 1 when the success rate is below --min-success (or the sweep was interrupted), "
                    "2 on bad input.")
    sw.add_argument("mission")
    sw.add_argument("-n", type=int, default=20, help="number of trials (default 20)")
    sw.add_argument("--jobs", "-j", type=int, default=os.cpu_count() or 1, help="worker processes")
    sw.add_argument("--seed", type=int, default=1, help="seed of the first trial (trial i: seed+i)")
    sw.add_argument("--robot", help=f"robot config (default {DEFAULT_ROBOT})")
    sw.add_argument("--field", help="field file: every trial runs on its layout (obstacles, targets, start "
                    "rule), varying only what the field leaves random (start pose, noise)")
    sw.add_argument("--randomize", action=argparse.BooleanOptionalAction, default=None,
                    help="each trial draws a random layout from its seed (on the field's size); the default "
                         "without --field; --no-randomize without --field: every trial on the robot config's field")
    sw.add_argument("--out", help="output folder (default out/sweep_MISSION)")
    sw.add_argument("--substitute", metavar="RULES", help="substitution rules for every trial: replace nodes "
                    "with test nodes or other nodes (docs/missions.md)")
    sw.add_argument("--faults", metavar="FAULTS", help="faults to inject, drawn for each trial from their "
                    "distributions; sweep.json breaks success down by fault (docs/missions.md)")
    sw.add_argument("--set", action="append", metavar="ROLE.KEY=VALUE",
                    help="a module setting for every trial; it wins over the sweep's own (driver.randomize)")
    sw.add_argument("--scheduler", help="run on a Dask cluster at this address (the dask extra)")
    sw.add_argument("--max-error-cm", type=float, default=None, dest="max_error_cm",
                    help="a trial whose final estimate is further than this from the truth fails: the "
                         "pose_error objective's bound (default: the mission's, else 5)")
    sw.add_argument("--min-hits", type=int, default=None, dest="min_hits",
                    help="a trial with fewer hits on the target fails: the hits objective's bound "
                         "(default: the mission's, else none)")
    sw.add_argument("--min-success", type=float, default=0.95, dest="min_success", metavar="FRACTION",
                    help="exit 1 when fewer trials than this fraction succeed (default 0.95)")
    sw.add_argument("--keep-traces", action="store_true", dest="keep_traces",
                    help="keep every trial's trace in OUT/trials/SEED/trace.jsonl (by default only the "
                         "failed trials' ones); `istallion monitor OUT` opens them")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    sw.set_defaults(func=cmd_sweep)



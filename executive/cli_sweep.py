"""`istallion sweep`: many simulated trials in parallel."""
from __future__ import annotations

import json
import os
import sys
import time

from .cli_run import DEFAULT_ROBOT, _load_run_inputs, default_robot
from .errors import EXIT_FAILED, EXIT_OK, IStallionError
from .roles import SimulatedDriver


def cmd_sweep(args, registry) -> int:
    from .sweep import TrialSpec, print_table, run_sweep, summarize, write_sweep

    if args.n < 1:
        raise IStallionError("-n must be at least 1")
    if args.jobs < 1:
        raise IStallionError("--jobs must be at least 1")
    args.instructions = None
    mission, config, overrides, _, _ = _load_run_inputs(args, registry, need_sim=True)
    robot = args.robot or default_robot()
    driver = config.modules["driver"].cls
    sweep_settings = dict(driver.SWEEP_SETTINGS) if issubclass(driver, SimulatedDriver) else {}
    trial_overrides = {role: dict(v) for role, v in overrides.items()}
    trial_overrides.setdefault("driver", {}).update(sweep_settings)
    trial_overrides["driver"].pop("seed", None)
    field = trial_overrides["driver"].pop("field", None)
    out = args.out or os.path.join("out", "sweep_" + os.path.splitext(os.path.basename(args.mission))[0])
    sets = "".join(f" --set driver.{k}={json.dumps(v)}" for k, v in sweep_settings.items())
    sets += "".join(f" --set {x}" for x in (args.set or []))
    command = f"istallion sim {args.mission} --robot {robot}" + (f" --field {field}" if field else "") + sets
    specs = [TrialSpec(os.path.abspath(args.mission), os.path.abspath(robot), args.seed + i, trial_overrides,
                       os.path.abspath(field) if field else None, max_error_cm=args.max_error_cm,
                       min_hits=args.min_hits) for i in range(args.n)]
    t0 = time.perf_counter()
    records: list = []
    interrupted = False
    try:
        run_sweep(specs, args.jobs, scheduler=args.scheduler, progress=not args.quiet, records=records)
    except KeyboardInterrupt:  # keep what finished
        interrupted = True
    s = summarize(mission.name, records, time.perf_counter() - t0, args.jobs, command)
    s["seed"] = args.seed
    s["command"] = command
    if interrupted:
        s["interrupted"] = True
        print(f"istallion: interrupted after {len(records)} of {len(specs)} trials; writing those",
              file=sys.stderr)
    paths = write_sweep(s, out) if records else []
    if records:
        print_table(s)
        print(f"wrote {', '.join(paths)}")
    return EXIT_FAILED if interrupted else EXIT_OK


def _sweep_parser(sub) -> None:
    sw = sub.add_parser("sweep", help="N randomized simulated trials in parallel")
    sw.add_argument("mission")
    sw.add_argument("-n", type=int, default=20, help="number of trials (default 20)")
    sw.add_argument("--jobs", "-j", type=int, default=os.cpu_count() or 1, help="worker processes")
    sw.add_argument("--seed", type=int, default=1, help="seed of the first trial (trial i: seed+i)")
    sw.add_argument("--robot", help=f"robot config (default {DEFAULT_ROBOT})")
    sw.add_argument("--field", help="field file (default: each trial's randomized layout)")
    sw.add_argument("--out", help="output folder (default out/sweep_MISSION)")
    sw.add_argument("--set", action="append", metavar="ROLE.KEY=VALUE", help="a module setting for every trial")
    sw.add_argument("--scheduler", help="run on a Dask cluster at this address (the dask extra)")
    sw.add_argument("--max-error-cm", type=float, default=5.0, dest="max_error_cm",
                    help="a trial whose final estimate is further than this from the truth fails (default 5)")
    sw.add_argument("--min-hits", type=int, default=0, dest="min_hits",
                    help="a trial with fewer hits on the target fails (default 0)")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    sw.set_defaults(func=cmd_sweep)



"""Midpoint vs end-of-step odometry on the same UMBmark runs (benchmarks/umbmark.py).

The moves are open-loop on the tachometers, so the odometer does not change
the motion: with the same seed both odometers see exactly the same run.
The corrector is off (the odometer alone is measured), the systematic errors
of umbmark.py are injected. Each odometer runs at the control rate and at a
coarse rate (fewer, longer integration steps), where the end-of-step rule's
first-order error would show.

    .venv/bin/python benchmarks/odometer_compare.py [--runs 5] [--seed 1] [--jobs 2]

Prints a table; the last line is one JSON object with E_max,syst per odometer
and rate and the largest end-pose difference between the two rules.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import re
import sys
import tempfile
from multiprocessing import Pool

HERE = os.path.dirname(os.path.abspath(__file__))
_spec = importlib.util.spec_from_file_location("umbmark_bench", os.path.join(HERE, "umbmark.py"))
umbmark = importlib.util.module_from_spec(_spec)
sys.modules["umbmark_bench"] = umbmark   # so the worker processes can find its functions
_spec.loader.exec_module(umbmark)

ODOMETERS = ("midpoint", "end_of_step")
RATES_HZ = (0.0, 5.0)   # 0: every control cycle (50 Hz)


def robot_config(folder: str, odometer: str, rate_hz: float) -> str:
    """The default robot config with another odometer (and rate), written to folder."""
    with open(umbmark.ROBOT, encoding="utf-8") as fh:
        text = fh.read()
    line = f"  odometer: {{use: {odometer}" + (f", rate_hz: {rate_hz:g}" if rate_hz else "") + "}"
    text, n = re.subn(r"^  odometer:.*$", line, text, flags=re.M)
    if n != 1:
        raise SystemExit(f"{umbmark.ROBOT}: no single 'odometer:' line to replace")
    path = os.path.join(folder, f"robot_{odometer}_{rate_hz:g}.yaml")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    results = {}
    with tempfile.TemporaryDirectory(prefix="odocmp_") as folder, Pool(args.jobs) as pool:
        paths = umbmark.write_inputs(folder)
        for rate in RATES_HZ:
            for odo in ODOMETERS:
                robot = robot_config(folder, odo, rate)
                results[(odo, rate)] = umbmark.run_set(pool, args.runs, args.seed,
                                                       {"odometry_corrector": {"enabled": False}}, paths, robot)
    print(f"UMBmark runs ({args.runs} each way), corrector off, systematic errors "
          + ", ".join(f"{k} {v}" for k, v in umbmark.SYSTEMATIC.items()))
    print(f"{'odometer':>12} {'rate':>7} {'E_max,syst cm':>14} {'c.g. cw cm':>20} {'c.g. ccw cm':>20}")
    out = {}
    for (odo, rate), records in results.items():
        emax, cw, ccw = umbmark.summarise(records)
        label = f"{odo}_{'cycle' if not rate else f'{rate:g}hz'}"
        out[label + "_emax_cm"] = round(emax, 4) if emax is not None else None
        rate_s = "50 Hz" if not rate else f"{rate:g} Hz"
        print(f"{odo:>12} {rate_s:>7} {emax:14.3f} ({cw[0]:8.3f}, {cw[1]:8.3f}) ({ccw[0]:8.3f}, {ccw[1]:8.3f})")
    for rate in RATES_HZ:
        a, b = results[("midpoint", rate)], results[("end_of_step", rate)]
        diffs = [math.hypot(x["ex"] - y["ex"], x["ey"] - y["ey"]) for x, y in zip(a, b) if x["ok"] and y["ok"]]
        key = f"max_rule_difference_{'cycle' if not rate else f'{rate:g}hz'}_cm"
        out[key] = round(max(diffs), 4) if diffs else None
        print(f"largest difference between the rules' return errors at "
              f"{'50 Hz' if not rate else f'{rate:g} Hz'}: {out[key]} cm")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

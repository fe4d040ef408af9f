"""For the benchmarks that compare sweeps: one `istallion sweep` run in this process, through
the command line's own code, and its sweep.json (not a benchmark: `make bench` skips it)."""
from __future__ import annotations

import contextlib
import io
import json
import os


def sweep_json(args: list[str], out: str) -> dict:
    """`istallion sweep ARGS --out OUT -q --min-success 0`, its table kept off stdout; its
    sweep.json. Bad input or a bug (exit 2, 3) stops the benchmark."""
    from executive.cli import main

    args = ["sweep", *args, "--out", out, "-q", "--min-success", "0"]
    with contextlib.redirect_stdout(io.StringIO()):
        code = main(args)
    if code not in (0, 1):
        raise SystemExit(f"istallion {' '.join(args)} exited {code}")
    with open(os.path.join(out, "sweep.json"), encoding="utf-8") as fh:
        return json.load(fh)

"""Fuzz `istallion validate` with mutations of the shipped files (issue 13, "Files").

Each case takes a shipped mission, robot config, field or instructions file,
applies one to four mutations (insert a hostile token, delete, duplicate or
swap spans and lines, nest a value deeply, splice in an alias bomb, ...) and
validates the result in this process; the first `--sim` missions that
validate are also run (`sim --max-time 5`). A case must end with exit 0, 1 or
2, a refusal's every line in the `FILE:LINE:COL: message` form, within a time
bound: anything else (exit 3, a traceback, more than TIMEOUT_S) is a failure.
Prints a table by outcome, the failures, then one JSON object on the last line
(cases, by outcome, slowest case, peak memory). Exit 1 when a case failed.

    .venv/bin/python benchmarks/fuzz_files.py [--cases 4000] [--seed 1] [--timeout 10] [--sim 20]

tests/test_fuzz_files.py drives the same mutations with hypothesis (a few
hundred seeded cases, in `make test`); `make fuzz` runs this long one.
"""
from __future__ import annotations

import argparse
import contextlib
import glob
import io
import json
import os
import random
import re
import resource
import signal
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)

SOURCES = sorted(glob.glob(os.path.join(REPO, "missions", "*.yaml"))
                 + glob.glob(os.path.join(REPO, "missions", "*", "*.yaml")))
BOMB = "".join(f"b{i}: &b{i} [" + ", ".join([f"*b{i - 1}" if i else "x"] * 9) + "]\n" for i in range(9))
TOKENS = (
    "!!int ", "!!float ", "!!bool ", "!!set ", "!!str ", "!!binary ", "!foo ", "&a ", "*a", "*zz", "<<: *a\n",
    "[", "]", "{", "}", ": ", "- ", "\n", "\n  ", "\n    - ", "? ", ",", "|", ">", "%YAML 1.1\n---\n", "---\n",
    ".nan", ".inf", "-.inf", "1e999", "-0", "0x1F", "0o17", "1:30", "9" * 60, "9" * 5000, "1" * 400, "1_000",
    "\x00", "\t", "\x07", '"\\ud800"', '"\\x00"', "\u2028", "\u2029", "\ufeff", "é", "~", "null", "''", '"',
    "'", "#", "${x}", "${", "${field_size}", "include: /dev/zero\n", "include: missions\n",
    "include: competition.yaml\n", "include: \"a\\0b\"\n", "true", "yes", "on", "no", "-1", "0", "1e308",
    "size_tiles: [100000, 12]", "[" * 200, "{a: " * 100, "x" * 5000, BOMB,
)
OPS = ("insert", "delete", "duplicate", "swap_lines", "replace_value", "nest", "raw_byte")
TIMEOUT_S = 10.0
LINE_RE = re.compile(r"^\S.*:\d+:\d+: \S")


def apply(data: bytes, ops) -> bytes:
    """`data` with each op applied: (op name, where 0..1, a length, a token: str or bytes)."""
    for op, where, length, token in ops:
        raw = token if isinstance(token, bytes) else str(token).encode("utf-8", "surrogatepass")
        at = int(where * len(data))
        if op == "insert":
            data = data[:at] + raw + data[at:]
        elif op == "delete":
            data = data[:at] + data[at + length:]
        elif op == "duplicate":
            data = data[:at] + data[at:at + length] * 2 + data[at + length:]
        elif op == "swap_lines":
            lines = data.split(b"\n")
            i, j = int(where * len(lines)) % len(lines), length % len(lines)
            lines[i], lines[j] = lines[j], lines[i]
            data = b"\n".join(lines)
        elif op == "replace_value":  # the value after the n-th ': '
            spots = [m.end() for m in re.finditer(rb": ", data)]
            if spots:
                start = spots[int(where * len(spots)) % len(spots)]
                end = data.find(b"\n", start)
                data = data[:start] + raw + (data[end:] if end >= 0 else b"")
        elif op == "nest":
            data = data[:at] + b"[" * (length * 20) + raw + b"]" * (length * 20) + data[at:]
        else:  # raw_byte: a byte that is not UTF-8 (or a control byte)
            data = data[:at] + bytes([0x80 + length % 128]) + data[at:]
    return data


def random_ops(rng: random.Random) -> list:
    return [(rng.choice(OPS), rng.random(), rng.randint(1, 64),
             rng.choice(TOKENS) if rng.random() < 0.8 else bytes(rng.randrange(256) for _ in range(rng.randint(1, 4))))
            for _ in range(rng.randint(1, 4))]


class _Timeout(BaseException):
    pass


def _alarm(signum, frame):
    raise _Timeout()


def run_case(data: bytes, name: str, folder: str, timeout_s: float = TIMEOUT_S, command=("validate", "-q")) -> dict:
    """Validate `data` as a file called `name` in `folder` (or run `command` on it): its
    outcome (ok, refused, failed, or the failures: internal, traceback, not one line,
    timeout, crash), exit code, seconds and what it printed."""
    from executive.cli import main

    path = os.path.join(folder, name)
    with open(path, "wb") as fh:
        fh.write(data)
    out, err = io.StringIO(), io.StringIO()
    old = signal.signal(signal.SIGALRM, _alarm)
    outer, _ = signal.setitimer(signal.ITIMER_REAL, timeout_s)  # a timer already set (pytest-timeout's)
    t0 = time.perf_counter()
    code = None
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main([*command[:1], path, *command[1:]])
    except _Timeout:
        outcome = "timeout"
    except BaseException as exc:  # anything escaping main is a failure
        outcome = f"crash {type(exc).__name__}"
    else:
        outcome = _outcome(code, err.getvalue())
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        if outer:  # put the outer timer back, less the time this case took
            signal.setitimer(signal.ITIMER_REAL, max(outer - (time.perf_counter() - t0), 0.001))
    return {"outcome": outcome, "code": code, "seconds": time.perf_counter() - t0, "err": err.getvalue()[:2000]}


def _outcome(code: int, err: str) -> str:
    if "Traceback" in err:
        return "traceback"
    if code == 3 or "internal error" in err:
        return "internal"
    if code not in (0, 1, 2):
        return f"exit {code}"
    if code == 2 and any(not LINE_RE.match(line) for line in err.splitlines()):
        return "not one line"
    return {0: "ok", 1: "failed", 2: "refused"}[code]


GOOD = ("ok", "failed", "refused", "sim ok", "sim failed", "sim refused")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=4000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=TIMEOUT_S, help="seconds a case may take")
    ap.add_argument("--sim", type=int, default=20, help="also `sim` up to this many missions that validate")
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    by, failures, slowest, sims = {}, [], {"seconds": 0.0}, 0
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="istallion-fuzz-") as folder:
        for case in range(args.cases):
            source = rng.choice(SOURCES)
            ops = random_ops(rng)
            with open(source, "rb") as fh:
                data = apply(fh.read(), ops)
            r = run_case(data, os.path.basename(source), folder, args.timeout)
            if r["outcome"] == "ok" and sims < args.sim and os.path.dirname(source) == os.path.join(REPO, "missions"):
                sims += 1  # a mission that validates must also run: `sim` it, briefly
                r = run_case(data, os.path.basename(source), folder, args.timeout + 60,
                             ("sim", "--max-time", "5", "--out", os.path.join(folder, "out")))
                r["outcome"] = "sim " + r["outcome"]
            by[r["outcome"]] = by.get(r["outcome"], 0) + 1
            if r["seconds"] > slowest["seconds"]:
                slowest = {"case": case, "source": os.path.relpath(source, REPO), "seconds": round(r["seconds"], 3),
                           "outcome": r["outcome"]}
            if r["outcome"] not in GOOD:
                failures.append({"case": case, "source": os.path.relpath(source, REPO), "ops": repr(ops)[:300],
                                 **{k: r[k] for k in ("outcome", "code")}, "err": r["err"][:300]})
    took = time.perf_counter() - t0
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{'outcome':<16}{'cases':>8}")
    for outcome, n in sorted(by.items(), key=lambda kv: -kv[1]):
        print(f"{outcome:<16}{n:>8}")
    print(f"{args.cases} cases in {took:.1f} s; slowest {slowest.get('seconds', 0):.2f} s "
          f"({slowest.get('source')}); peak memory {peak_mb:.0f} MB")
    for f in failures[:20]:
        print(f"FAILURE case {f['case']} ({f['source']}): {f['outcome']}: {f['err'][:200]!r}")
    print(json.dumps({"cases": args.cases, "seed": args.seed, "by_outcome": by, "failures": len(failures),
                      "seconds": round(took, 1), "slowest": slowest, "peak_memory_mb": round(peak_mb, 1)}))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

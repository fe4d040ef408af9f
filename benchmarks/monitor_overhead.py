"""The web monitor's cost to the control loop: a 50 Hz wall-clock run, watched live or not.

The competition (seed 1) on the simulated robot of missions/robots/sim.yaml with a
20 ms control period and a tick every cycle (`control: {period_s: 0.02, tick_hz: 50}`),
paced to the wall clock (`Runner(realtime=True)`: what `istallion sim --realtime` runs),
for SECONDS of the competition, twice:

- without: no monitor;
- with: `istallion monitor TRACE --wait --port 0` in a process of its own (as
  `sim --monitor` starts it) serving the run's trace live to two browsers: headless
  Chromium (Debian's `chromium` through Playwright), two contexts opening the page
  and following the newest tick. Without chromium or Playwright: two server-sent
  events clients (aiohttp) on /api/live instead, and the output says so.

The trace has no wall times (its `t` is simulated time), so the run is timed in
process: time.perf_counter() at each tick (the tick period: the gap between two
ticks) and the work of each cycle before the clock's sleep. The ticks until 1 s
after both clients show the run (at least WARMUP_S) are left out, of both runs alike:
the same part of the mission. Targets (issue 12): tick
period p99 within the period's tolerance (PERIOD_TOL) and no more than 5 % above the
run without the monitor. The loop runs as `istallion` runs it: at SCHED_FIFO where the OS allows it
(control.realtime_priority, default 10; `--priority 0` for normal scheduling). Prints a table, then one JSON line:
{"p99_ms_with", "p99_ms_without", "ratio", "period_ms", "p50_ms_with", "p50_ms_without",
 "max_ms_with", "max_ms_without", "busy_p99_ms_with", "busy_p99_ms_without",
 "overruns_with", "overruns_without", "ticks_with", "ticks_without", "clients",
 "pages_followed", "scheduling", "within_targets"}.

    .venv/bin/python benchmarks/monitor_overhead.py [--seconds S]   (default 40)
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

WARMUP_S = 3.0
RATIO_MAX = 1.05
PERIOD_TOL = 1.05      # "within the period": p99 of the tick period at most 5 % over it (sleep jitter)
PAGES = 2
ISTALLION = os.path.join(os.path.dirname(sys.executable), "istallion")


# -- the browsers (a child process: they share no GIL with the control loop) -------------
def _wait_for_trace(url: str, stop) -> bool:
    while not stop.is_set():
        try:
            with urllib.request.urlopen(f"{url}api/info", timeout=2) as resp:
                if not json.load(resp).get("waiting"):
                    return True
        except OSError:
            pass
        time.sleep(0.05)
    return False


def browsers(url: str, stop, out) -> None:
    """Two Chromium contexts on the page, following the live run until `stop`."""
    from playwright.sync_api import sync_playwright

    if not _wait_for_trace(url, stop):
        return
    seen: list[list[int]] = [[] for _ in range(PAGES)]
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=shutil.which("chromium"), headless=True)
        pages = []
        for _ in range(PAGES):
            ctx = browser.new_context(viewport={"width": 1600, "height": 960})
            page = ctx.new_page()
            page.goto(url)
            pages.append(page)
        for page in pages:
            page.wait_for_selector("body[data-ready]", timeout=30000)
        out.put(("ready", time.time()))
        # the tick each page shows, when they are ready and when the run ends: nothing in
        # between, so that this harness does not load the machine the loop runs on
        for when in ("ready", "end"):
            if when == "end":
                stop.wait()
            for i, page in enumerate(pages):
                seen[i].append(int(page.inner_text("[data-role=tick]").strip() or 0))
        browser.close()
    out.put(("seen", seen))


def sse_clients(url: str, stop, out) -> None:
    """The fallback: two server-sent events streams read as a page reads them."""
    import asyncio

    import aiohttp

    if not _wait_for_trace(url, stop):
        return
    counts = [0] * PAGES

    async def client(i: int, session) -> None:
        async with session.get(f"{url}api/live?from=0") as resp:
            async for line in resp.content:
                if line.startswith(b"data:"):
                    counts[i] += 1

    async def main() -> None:
        async with aiohttp.ClientSession(timeout=aiohttp.ClientTimeout(total=None)) as session:
            tasks = [asyncio.create_task(client(i, session)) for i in range(PAGES)]
            out.put(("ready", time.time()))
            while not stop.is_set():
                await asyncio.sleep(0.2)
            for t in tasks:
                t.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)

    asyncio.run(main())
    out.put(("records", counts))


def have_chromium() -> bool:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return False
    return sync_playwright is not None and shutil.which("chromium") is not None


# -- the run --------------------------------------------------------------------------------
def timed_runner():
    from executive.runtime import Runner

    class TimedRunner(Runner):
        """Runner with time.perf_counter() at each tick and around the clock's sleep."""

        def _build(self) -> None:
            super()._build()
            self.tick_times: list[float] = []
            self.busy: list[float] = []
            self._woke = None
            advance = self.clock.advance

            def timed_advance(dt: float) -> None:
                t = time.perf_counter()
                if self._woke is not None:
                    self.busy.append(t - self._woke)
                advance(dt)
                self._woke = time.perf_counter()
            self.clock.advance = timed_advance

        def _tick(self, now: float) -> None:
            self.tick_times.append(time.perf_counter())
            super()._tick(now)

    return TimedRunner


def run(tmp: str, name: str, seconds: float, monitor: bool, use_browser: bool, skip_s: float,
        priority: int | None = None) -> dict:
    """One run; the ticks of its first `skip_s` seconds (or until the clients are ready + 1 s) left out."""
    from executive.config import load_robot_config
    from executive.mission import load_mission
    from executive.registry import default_registry

    registry = default_registry()
    robot_path = os.path.join(tmp, "robot.yaml")
    with open(robot_path, "w", encoding="utf-8") as fh:
        fh.write(f"include: {os.path.join(ROOT, 'missions', 'robots', 'sim.yaml')}\n"
                 "control: {period_s: 0.02, tick_hz: 50"
                 + (f", realtime_priority: {priority}" if priority is not None else "") + "}\n")
    config = load_robot_config(robot_path, registry)
    trace = os.path.join(tmp, f"trace_{name}.jsonl")
    runner = timed_runner()(load_mission(os.path.join(ROOT, "missions", "competition.yaml"), registry),
                            config, trace_path=trace, realtime=True, seed=1, max_time_s=seconds)
    info: dict = {"clients": "none"}
    server = child = None
    if monitor:
        server, url = start_monitor(trace)
        ctx = multiprocessing.get_context("spawn")
        stop, out = ctx.Event(), ctx.Queue()
        target = browsers if use_browser else sse_clients
        info["clients"] = f"{PAGES} Chromium pages" if use_browser else f"{PAGES} SSE clients (aiohttp)"
        child = ctx.Process(target=target, args=(url, stop, out), daemon=True)
        child.start()
    t_start = time.time()
    wall_minus_perf = t_start - time.perf_counter()
    try:
        result = runner.run()
    finally:
        if child is not None:
            stop.set()
            info.update(collect(out, child, t_start))
        if server is not None:
            server.terminate()
            server.wait(10)
    period = config.control.period_s * config.control.tick_every
    if "clients_ready_s" in info:  # measured once both clients follow the run
        ready_perf = t_start + info["clients_ready_s"] - wall_minus_perf
        skip_s = max(skip_s, ready_perf + 1.0 - runner.tick_times[0])
    return {"name": name, "period_ms": period * 1000, "overruns": result.overruns, "scheduling": result.scheduling,
            "status": f"{result.status}: {result.reason}",
            "skip_s": skip_s,
            **figures(runner.tick_times, runner.busy, runner.tick_times[0] + skip_s), **info}


def start_monitor(trace: str):
    proc = subprocess.Popen([ISTALLION, "monitor", trace, "--wait", "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=ROOT)
    line = proc.stdout.readline()
    m = re.search(r"http://\S+/", line)
    if m is None:
        proc.kill()
        raise SystemExit(f"istallion monitor printed no URL: {line!r}")
    return proc, m.group(0)


def collect(out, child, t_start: float) -> dict:
    info: dict = {}
    child.join(60)
    while not out.empty():
        kind, value = out.get()
        if kind == "ready":
            info["clients_ready_s"] = round(value - t_start, 2)
        elif kind == "seen":  # each page's shown tick, once a second: did it follow the run?
            info["pages_followed"] = all(len(s) == 2 and s[-1] > s[0] for s in value)
            info["last_ticks_shown"] = [s[-1] if s else None for s in value]
        elif kind == "records":
            info["pages_followed"] = all(n > 0 for n in value)
            info["sse_records"] = value
    if child.is_alive():
        child.kill()
    return info


def figures(ticks: list, busy: list, t_from: float) -> dict:
    gaps = sorted(b - a for a, b in zip(ticks, ticks[1:]) if a >= t_from)
    work = sorted(busy[len(busy) - len(gaps):])  # a tick every cycle: the cycles of those ticks

    def q(xs, p):
        return xs[min(len(xs) - 1, int(p * len(xs)))] * 1000
    return {"ticks": len(gaps), "p50_ms": q(gaps, 0.5), "p99_ms": q(gaps, 0.99), "max_ms": gaps[-1] * 1000,
            "busy_p50_ms": q(work, 0.5), "busy_p99_ms": q(work, 0.99)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=40.0, help="of the competition per run (default 40)")
    ap.add_argument("--priority", type=int, metavar="N", help="the control loop's control.realtime_priority "
                    "(default the robot config's, 10; 0: normal scheduling, to see what it buys)")
    args = ap.parse_args()
    if args.seconds < 15:
        ap.error(f"--seconds must be at least 15 (the browsers take a few seconds to open), got {args.seconds:g}")
    use_browser = have_chromium()
    if not use_browser:
        print("no chromium or Playwright: two SSE clients (aiohttp) stand for the browsers", file=sys.stderr)
    with tempfile.TemporaryDirectory() as tmp:
        # with first: the run without then leaves out as many seconds (the same part of the mission)
        with_ = run(tmp, "with", args.seconds, True, use_browser, WARMUP_S, args.priority)
        without = run(tmp, "without", args.seconds, False, use_browser, with_["skip_s"], args.priority)
    report(without, with_)
    ratio = with_["p99_ms"] / without["p99_ms"]
    ok = with_["p99_ms"] <= with_["period_ms"] * PERIOD_TOL and ratio <= RATIO_MAX
    print(json.dumps({"p99_ms_with": round(with_["p99_ms"], 3), "p99_ms_without": round(without["p99_ms"], 3),
                      "ratio": round(ratio, 4), "period_ms": with_["period_ms"],
                      "p50_ms_with": round(with_["p50_ms"], 3), "p50_ms_without": round(without["p50_ms"], 3),
                      "max_ms_with": round(with_["max_ms"], 3), "max_ms_without": round(without["max_ms"], 3),
                      "busy_p99_ms_with": round(with_["busy_p99_ms"], 3),
                      "busy_p99_ms_without": round(without["busy_p99_ms"], 3),
                      "overruns_with": with_["overruns"], "overruns_without": without["overruns"],
                      "ticks_with": with_["ticks"], "ticks_without": without["ticks"],
                      "clients": with_["clients"], "pages_followed": with_.get("pages_followed"),
                      "scheduling": with_["scheduling"],
                      "within_targets": ok}))
    return 0 if ok else 1


def report(without: dict, with_: dict) -> None:
    print(f"{'run':<9}{'ticks':>7}{'p50 ms':>9}{'p99 ms':>9}{'max ms':>9}{'busy p50':>10}{'busy p99':>10}"
          f"{'overruns':>10}  clients")
    for r in (without, with_):
        print(f"{r['name']:<9}{r['ticks']:>7}{r['p50_ms']:>9.2f}{r['p99_ms']:>9.2f}{r['max_ms']:>9.2f}"
              f"{r['busy_p50_ms']:>10.2f}{r['busy_p99_ms']:>10.2f}{r['overruns']:>10}  {r['clients']}")
    print(f"tick period: the gap between ticks (target {with_['period_ms']:.0f} ms); busy: a cycle's work before "
          f"the clock's sleep; the first {with_['skip_s']:.1f} s left out (the browsers open the page)")
    print(f"the control loop ran at: {with_['scheduling']} (control.realtime_priority)")
    print(f"run ended: {with_['status']}; clients ready {with_.get('clients_ready_s', '?')} s after the start, "
          f"followed the run: {with_.get('pages_followed')} (ticks shown last: "
          f"{with_.get('last_ticks_shown', with_.get('sse_records'))})")
    ratio = with_["p99_ms"] / without["p99_ms"]
    print(f"p99 with / without: {ratio:.3f} (target ≤ {RATIO_MAX}); p99 with {with_['p99_ms']:.2f} ms "
          f"(target ≤ {with_['period_ms'] * PERIOD_TOL:.1f} ms)")


if __name__ == "__main__":
    sys.exit(main())

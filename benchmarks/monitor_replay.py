"""Web monitor replay: how fast the competition's trace is on screen.

Simulates the competition (seed 1), serves its trace with the monitor
(plugins/monitor) and opens the page in headless Chromium (Debian's
`chromium`, through Playwright) ROUNDS times, each in a fresh browser
context (nothing cached): the time from the start of the navigation to the
first frame painted with the whole run shown (the page's own
`data-ready-ms`: trace fetched, parsed, folded, tree, field, blackboard,
events and timeline drawn); the goal is the median under GOAL_MS (the
maximum is printed too: a busy machine shows in it). Also: the server's load of the trace, the
latency of GET /api/state at random ticks, and the page's time to show
another tick (a scrub). Prints a table, then one JSON line:
{"on_screen_ms_p50", "on_screen_ms_max", "goal_ms", "within_goal", "server_load_ms",
 "api_state_ms_p50", "scrub_ms_mean", "ticks", "lines", "trace_kb"}.
"""
from __future__ import annotations

import json
import os
import random
import shutil
import statistics
import sys
import tempfile
import time
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

from executive.cli import main as istallion  # noqa: E402
from plugins.monitor.server import MonitorServer  # noqa: E402

ROUNDS = 7
GOAL_MS = 1000.0
SCRUB = """async (ticks) => {
  const app = window.istallionMonitor, out = [];
  for (const t of ticks) {
    const t0 = performance.now();
    app.tick = t; app.renderNow();
    await new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));
    out.push(performance.now() - t0);
  }
  return out;
}"""


def simulate(tmp: str) -> str:
    out = os.path.join(tmp, "competition")
    rc = istallion(["sim", os.path.join(ROOT, "missions", "competition.yaml"), "--seed", "1", "--out", out])
    if rc != 0:
        raise SystemExit(f"the competition did not succeed (exit {rc})")
    return os.path.join(out, "trace.jsonl")


def page_figures(url: str, ticks: int) -> tuple[list, list]:
    from playwright.sync_api import sync_playwright

    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        raise SystemExit("no chromium: apt-get install -y chromium (or `make system`)")
    on_screen, scrub = [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, headless=True)
        for _ in range(ROUNDS):
            ctx = browser.new_context(viewport={"width": 1600, "height": 960})
            page = ctx.new_page()
            page.goto(url)
            page.wait_for_selector("body[data-ready]", timeout=20000)
            on_screen.append(float(page.get_attribute("body", "data-ready-ms")))
            print(f"  round {len(on_screen)}: {on_screen[-1]:.0f} ms", file=sys.stderr)
            if not scrub:
                rng = random.Random(1)
                scrub = page.evaluate(SCRUB, [rng.randrange(ticks + 1) for _ in range(40)])
            ctx.close()
        browser.close()
    return on_screen, scrub


def api_latency(url: str, ticks: int) -> list:
    rng = random.Random(2)
    out = []
    for _ in range(100):
        t0 = time.perf_counter()
        with urllib.request.urlopen(f"{url}api/state?tick={rng.randrange(ticks + 1)}", timeout=10) as resp:
            resp.read()
        out.append((time.perf_counter() - t0) * 1000)
    return out


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        trace = simulate(tmp)
        size_kb = os.path.getsize(trace) / 1024
        t0 = time.perf_counter()
        server = MonitorServer(trace, port=0)
        load_ms = (time.perf_counter() - t0) * 1000
        url = server.start()
        try:
            model = server.target.follower.model
            ticks, lines = model.tick_count, len(model.lines)
            api = api_latency(url, ticks)
            on_screen, scrub = page_figures(url, ticks)
        finally:
            server.stop()
    p50 = statistics.median(on_screen)
    rows = [("trace", f"{lines} lines, {ticks} ticks, {size_kb:.0f} kB"),
            ("server: read and fold the trace", f"{load_ms:.0f} ms"),
            ("GET /api/state, random tick (p50 / max)", f"{statistics.median(api):.1f} / {max(api):.1f} ms"),
            (f"page on screen, cold, {ROUNDS} rounds (p50 / max)", f"{p50:.0f} / {max(on_screen):.0f} ms"),
            ("page: show another tick (mean / max)", f"{statistics.mean(scrub):.1f} / {max(scrub):.1f} ms"),
            ("goal: on screen (p50) within", f"{GOAL_MS:.0f} ms: {'yes' if p50 < GOAL_MS else 'NO'}")]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")
    print(json.dumps({"on_screen_ms_p50": round(p50, 1), "on_screen_ms_max": round(max(on_screen), 1),
                      "goal_ms": GOAL_MS, "within_goal": p50 < GOAL_MS,
                      "server_load_ms": round(load_ms, 1), "api_state_ms_p50": round(statistics.median(api), 2),
                      "scrub_ms_mean": round(statistics.mean(scrub), 2), "ticks": ticks, "lines": lines,
                      "trace_kb": round(size_kb, 1)}))
    return 0 if p50 < GOAL_MS else 1


if __name__ == "__main__":
    sys.exit(main())

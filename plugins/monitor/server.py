"""The monitor's web server (aiohttp): the page, its static files and the API
of docs/monitor.md, for one trace (replayed or followed as it is written) or
for a sweep folder (its trials, each trace under /trial/<seed>/).

    /                     the page (trace) or the list of trials (sweep)
    /api/info             what is served: mode, source, lines, ticks, waiting, error, warnings
    /api/state?tick=N     the state at tick N, folded from the trace (docs/monitor.md)
    /api/trace?from=L     the trace's records from line L on, as JSON lines
    /api/live?from=L      server-sent events: the records from line L on, as they are written
    /api/sweep            (sweep) the trials
    /trial/SEED/…         (sweep) the page and /api/… of that trial's trace
"""
from __future__ import annotations

import asyncio
import errno
import json
import os
import threading
from collections import OrderedDict

from aiohttp import web

from .follow import Follower
from .model import SNAPSHOT_EVERY
from .sweep import SweepError, load_sweep, trial_trace

STATIC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "static")
DEFAULT_PORT = 8765
KEEPALIVE_S = 15.0
SSE_BATCH = 256          # records per event of an event stream
OPEN_TRIALS = 8          # sweep trials kept open (followed) at once
TARGET = web.AppKey("target", object)
CLOSING = web.AppKey("closing", asyncio.Event)


class TargetError(Exception):
    """What was asked to serve cannot be: one line."""


class TraceTarget:
    """One trace file, followed."""
    mode = "trace"

    def __init__(self, path: str, poll_s: float, wait: bool = False, snapshot_every: int = SNAPSHOT_EVERY):
        if not wait and not os.path.exists(path):
            raise TargetError(f"{path}: no such file or folder")
        self.source = path
        self.follower = Follower(path, poll_s, snapshot_every)
        self.follower.read_all()
        if self.follower.error:
            raise TargetError(self.follower.error)
        self.tasks: list = []

    def follower_for(self, seed: str | None) -> Follower:
        return self.follower

    def followers(self) -> list:
        return [self.follower]

    def start(self) -> None:
        self.tasks.append(asyncio.ensure_future(self.follower.run()))

    def stop(self) -> None:
        for task in self.tasks:
            task.cancel()


class SweepTarget:
    """A sweep folder: the trials' traces are opened (and followed) when asked for."""
    mode = "sweep"

    def __init__(self, folder: str, poll_s: float, snapshot_every: int = SNAPSHOT_EVERY):
        try:
            load_sweep(folder)
        except SweepError as exc:
            raise TargetError(str(exc)) from None
        self.source = folder
        self.poll_s = poll_s
        self.snapshot_every = snapshot_every
        self.open: OrderedDict = OrderedDict()  # seed -> (follower, task)

    def listing(self) -> dict:
        return load_sweep(self.source)

    def follower_for(self, seed: str | None) -> Follower:
        if seed in self.open:
            self.open.move_to_end(seed)
            return self.open[seed][0]
        seeds = {str(t["seed"]) for t in self.listing()["trials"]}
        if seed not in seeds:
            raise _not_found(f"no trial {seed} in this sweep")
        path = trial_trace(self.source, seed)
        if not os.path.isfile(path):
            raise _not_found(f"trial {seed} has no trace in this sweep (trials/{seed}/trace.jsonl)")
        follower = Follower(path, self.poll_s, self.snapshot_every)
        follower.read_all()
        self.open[seed] = (follower, asyncio.ensure_future(follower.run()))
        while len(self.open) > OPEN_TRIALS:
            self.open.popitem(last=False)[1][1].cancel()
        return follower

    def followers(self) -> list:
        return [f for f, _ in self.open.values()]

    def start(self) -> None:
        pass

    def stop(self) -> None:
        for _, task in self.open.values():
            task.cancel()


def open_target(path: str, poll_s: float = 0.1, wait: bool = False, snapshot_every: int = SNAPSHOT_EVERY):
    """A trace file, a run folder (its trace.jsonl) or a sweep folder (its sweep.json)."""
    if os.path.isdir(path):
        if os.path.isfile(os.path.join(path, "sweep.json")):
            return SweepTarget(path, poll_s, snapshot_every)
        trace = os.path.join(path, "trace.jsonl")
        if os.path.isfile(trace):
            return TraceTarget(trace, poll_s, snapshot_every=snapshot_every)
        raise TargetError(f"{path}: neither a sweep folder (no sweep.json) nor a run folder (no trace.jsonl)")
    if os.path.basename(path) == "sweep.json" and os.path.isfile(path):   # the sweep's own file: its folder
        return SweepTarget(os.path.dirname(path) or ".", poll_s, snapshot_every)
    return TraceTarget(path, poll_s, wait, snapshot_every)


# -- handlers --------------------------------------------------------------------

def _not_found(message: str) -> web.HTTPNotFound:
    return web.HTTPNotFound(text=_json_text({"error": message}), content_type="application/json")


def _json_text(obj) -> str:
    return json.dumps(obj, separators=(",", ":"), ensure_ascii=False)


def _follower(request: web.Request) -> Follower:
    return request.app[TARGET].follower_for(request.match_info.get("seed"))


def _whole_number(request: web.Request, name: str, default: int) -> int:
    raw = request.query.get(name)
    if raw is None or raw == "":
        return default
    if not raw.isdigit():
        raise web.HTTPBadRequest(text=_json_text({"error": f"{name} must be a whole number of 0 or more, "
                                                           f"got {raw!r}"}), content_type="application/json")
    return int(raw)


async def page(request: web.Request) -> web.FileResponse:
    return web.FileResponse(os.path.join(STATIC, "index.html"), headers={"Cache-Control": "no-cache"})


async def sweep_page(request: web.Request) -> web.FileResponse:
    return web.FileResponse(os.path.join(STATIC, "sweep.html"), headers={"Cache-Control": "no-cache"})


async def trial_redirect(request: web.Request):
    raise web.HTTPFound(f"/trial/{request.match_info['seed']}/")


async def api_info(request: web.Request) -> web.Response:
    target = request.app[TARGET]
    info = {"mode": target.mode, "source": target.source}
    if target.mode == "trace" or "seed" in request.match_info:
        f = _follower(request)
        info.update(source=f.path, lines=len(f.model.lines), ticks=f.model.tick_count, generation=f.generation,
                    waiting=f.waiting, error=f.error, warnings=f.model.warnings[-20:])
    return web.json_response(info, dumps=_json_text)


async def api_state(request: web.Request) -> web.Response:
    f = _follower(request)
    if f.error:
        return web.json_response({"error": f.error}, status=422, dumps=_json_text)
    if f.waiting:
        return web.json_response({"error": f"waiting for the run: {f.path} has no start line yet"},
                                 status=503, dumps=_json_text)
    tick = _whole_number(request, "tick", f.model.tick_count)
    return web.json_response(f.model.state(tick), dumps=_json_text)


def _local(request: web.Request) -> bool:
    """A browser on this machine: compressing costs more time than it saves."""
    return (request.remote or "").startswith(("127.", "::1", "::ffff:127."))


async def api_trace(request: web.Request) -> web.Response:
    f = _follower(request)
    start = _whole_number(request, "from", 0)
    gzip_ok = "gzip" in request.headers.get("Accept-Encoding", "") and not _local(request)
    body, count = f.body(start, gzip_ok)
    headers = {"X-Trace-Lines": str(count), "X-Trace-Generation": str(f.generation), "Cache-Control": "no-cache"}
    if gzip_ok:
        headers["Content-Encoding"] = "gzip"
    return web.Response(body=body, content_type="application/x-ndjson", charset="utf-8", headers=headers)


async def api_live(request: web.Request) -> web.StreamResponse:
    """Every record from line `from` on, as it is written; `event: reset` when the file
    starts over (a new run): the page then reloads the trace."""
    f = _follower(request)
    cursor = _whole_number(request, "from", len(f.model.lines))
    generation = f.generation
    resp = web.StreamResponse(headers={"Content-Type": "text/event-stream", "Cache-Control": "no-cache",
                                       "X-Accel-Buffering": "no"})
    await resp.prepare(request)
    closing = request.app[CLOSING]
    try:
        while not closing.is_set():
            if f.generation != generation:
                await resp.write(b"event: reset\ndata: {}\n\n")
                break
            lines = f.model.lines
            if cursor < len(lines):
                # what is new, as one event (one data line per record): a page then handles
                # a few events a second, not one per record (50 a second at 50 Hz)
                chunk = lines[cursor:cursor + SSE_BATCH]
                cursor += len(chunk)
                data = "".join(f"data: {line}\n" for line in chunk)
                await resp.write(f"id: {cursor}\n{data}\n".encode("utf-8"))
            elif not await f.changed(KEEPALIVE_S):
                await resp.write(b": keepalive\n\n")
    except (ConnectionError, RuntimeError):  # the browser went away
        pass
    return resp


async def api_sweep(request: web.Request) -> web.Response:
    try:
        return web.json_response(request.app[TARGET].listing(), dumps=_json_text)
    except SweepError as exc:
        return web.json_response({"error": str(exc)}, status=422, dumps=_json_text)


def make_app(target) -> web.Application:
    app = web.Application()
    app[TARGET] = target
    app[CLOSING] = asyncio.Event()
    app.router.add_static("/static", STATIC)
    api = [("/api/info", api_info), ("/api/state", api_state), ("/api/trace", api_trace),
           ("/api/live", api_live)]
    if target.mode == "trace":
        app.router.add_get("/", page)
        for path, handler in api:
            app.router.add_get(path, handler)
    else:
        app.router.add_get("/", sweep_page)
        app.router.add_get("/api/info", api_info)
        app.router.add_get("/api/sweep", api_sweep)
        app.router.add_get("/trial/{seed}", trial_redirect)
        app.router.add_get("/trial/{seed}/", page)
        for path, handler in api:
            app.router.add_get("/trial/{seed}" + path, handler)

    async def on_startup(app):
        target.start()

    async def on_shutdown(app):  # event streams end now, not at the shutdown timeout
        app[CLOSING].set()
        for f in target.followers():
            f.wake()

    async def on_cleanup(app):
        target.stop()

    app.on_startup.append(on_startup)
    app.on_shutdown.append(on_shutdown)
    app.on_cleanup.append(on_cleanup)
    return app


# -- running ---------------------------------------------------------------------

class MonitorServer:
    """The monitor for PATH on HOST:PORT (0: a free port). `serve()` in a running
    event loop (the command), or `start()` / `stop()` on a thread of its own
    (tests, benchmarks, a program that embeds it)."""

    def __init__(self, path: str, host: str = "127.0.0.1", port: int = DEFAULT_PORT, poll_s: float = 0.1,
                 wait: bool = False, snapshot_every: int = SNAPSHOT_EVERY):
        self.target = open_target(path, poll_s, wait, snapshot_every)
        self.host, self.port = host, port
        self.runner: web.AppRunner | None = None
        self.url = ""
        self._thread: threading.Thread | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None

    async def serve(self) -> str:
        self.runner = web.AppRunner(make_app(self.target), shutdown_timeout=0.5, access_log=None)
        await self.runner.setup()
        site = web.TCPSite(self.runner, self.host, self.port)
        try:
            await site.start()
        except OSError as exc:
            await self.runner.cleanup()
            why = "the address is in use" if exc.errno == errno.EADDRINUSE else (exc.strerror or str(exc))
            raise TargetError(f"cannot serve on {self.host}:{self.port}: {why}") from None
        port = self.runner.addresses[0][1]
        host = f"[{self.host}]" if ":" in self.host else self.host
        self.url = f"http://{host}:{port}/"
        return self.url

    async def close(self) -> None:
        if self.runner is not None:
            await self.runner.cleanup()

    def start(self) -> str:
        """Serve on a thread of its own; returns the URL once serving."""
        ready = threading.Event()
        failure: list = []

        async def main():
            self._loop, self._stop = asyncio.get_running_loop(), asyncio.Event()
            try:
                await self.serve()
            except Exception as exc:  # reported to start()'s caller
                failure.append(exc)
                return
            finally:
                ready.set()
            try:
                await self._stop.wait()
            finally:
                await self.close()

        self._thread = threading.Thread(target=asyncio.run, args=(main(),), name="istallion-monitor", daemon=True)
        self._thread.start()
        ready.wait(30)
        if failure:
            raise failure[0]
        return self.url

    def stop(self) -> None:
        if self._loop is not None and self._thread is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
            self._thread.join(10)

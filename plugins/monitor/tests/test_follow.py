"""A trace still being written: the monitor tails it, and new records reach
the page over server-sent events; a slow reader holds up nobody."""
import json
import socket
import time
import urllib.request

from .conftest import get_json, records


def sse_records(resp, count: int, timeout: float = 10.0) -> list:
    """The next `count` data records of an event stream (`reset` events as {"reset": True})."""
    out, event = [], None
    deadline = time.monotonic() + timeout
    while len(out) < count and time.monotonic() < deadline:
        line = resp.readline().decode().rstrip("\n")
        if line.startswith("event: "):
            event = line[7:]
        elif line.startswith("data: "):
            out.append({"reset": True} if event == "reset" else json.loads(line[6:]))
            event = None
    return out


def ticks_in(lines) -> int:
    return sum('"type":"tick"' in line for line in lines)


def append(path, lines):
    with open(path, "a") as fh:  # another writer: plain appends, one line at a time
        for line in lines:
            fh.write(line)
            fh.flush()


def test_a_growing_trace_is_followed(serve, tmp_path, failing_trace):
    lines = failing_trace.read_text().splitlines(keepends=True)
    live = tmp_path / "trace.jsonl"
    live.write_text("".join(lines[:10]))
    url = serve(live, poll_s=0.02)
    assert get_json(f"{url}api/state")[1]["ticks"] == ticks_in(lines[:10])
    with urllib.request.urlopen(f"{url}api/live?from=10", timeout=10) as resp:
        assert resp.headers["Content-Type"].startswith("text/event-stream")
        # a line written in two pieces is read only once it is whole
        append(live, [lines[10][:7]])
        time.sleep(0.1)
        append(live, [lines[10][7:]] + lines[11:20])
        got = sse_records(resp, 10)
    assert got == [json.loads(line) for line in lines[10:20]]
    code, state = get_json(f"{url}api/state")
    assert state["tick"] == ticks_in(lines[:20]) and state["ended"] is False
    append(live, lines[20:])
    deadline = time.monotonic() + 5
    while not get_json(f"{url}api/state")[1]["ended"] and time.monotonic() < deadline:
        time.sleep(0.02)
    assert get_json(f"{url}api/state")[1]["tick"] == records(failing_trace)[-1]["ticks"]


def test_the_backlog_comes_first_then_what_is_new(serve, tmp_path, failing_trace):
    lines = failing_trace.read_text().splitlines(keepends=True)
    live = tmp_path / "trace.jsonl"
    live.write_text("".join(lines[:30]))
    url = serve(live, poll_s=0.02)
    with urllib.request.urlopen(f"{url}api/live?from=25", timeout=10) as resp:
        append(live, lines[30:32])
        assert sse_records(resp, 7) == [json.loads(line) for line in lines[25:32]]


def sse_events(resp, count: int, timeout: float = 10.0) -> list:
    """The next `count` events of an event stream: each a list of its data lines."""
    out, data = [], []
    deadline = time.monotonic() + timeout
    while len(out) < count and time.monotonic() < deadline:
        line = resp.readline().decode().rstrip("\n")
        if line.startswith("data: "):
            data.append(line[6:])
        elif not line and data:
            out.append(data)
            data = []
    return out


def test_what_is_new_comes_as_one_event_not_one_per_record(serve, tmp_path, failing_trace):
    """A page handles an event per read of the file (a few a second), not one per record."""
    lines = failing_trace.read_text().splitlines(keepends=True)
    live = tmp_path / "trace.jsonl"
    live.write_text("".join(lines[:30]))
    url = serve(live, poll_s=0.02)
    with urllib.request.urlopen(f"{url}api/live?from=12", timeout=10) as resp:
        [backlog] = sse_events(resp, 1)
    assert [json.loads(x) for x in backlog] == [json.loads(line) for line in lines[12:30]]


def test_a_new_run_over_the_same_file_resets_the_page(serve, tmp_path, failing_trace):
    lines = failing_trace.read_text().splitlines(keepends=True)
    live = tmp_path / "trace.jsonl"
    live.write_text("".join(lines[:40]))
    url = serve(live, poll_s=0.02)
    with urllib.request.urlopen(f"{url}api/live?from=40", timeout=10) as resp:
        live.write_text("".join(lines[:5]))  # truncated and rewritten: a new run
        assert sse_records(resp, 1) == [{"reset": True}]
    assert get_json(f"{url}api/state")[1]["ticks"] == ticks_in(lines[:5])


def test_a_trace_not_written_yet_is_waited_for(serve, tmp_path, failing_trace):
    live = tmp_path / "later.jsonl"
    url = serve(live, poll_s=0.02, wait=True)
    code, info = get_json(f"{url}api/info")
    assert code == 200 and info["lines"] == 0 and info["waiting"] is True
    live.write_text(failing_trace.read_text())
    deadline = time.monotonic() + 5
    while get_json(f"{url}api/info")[1]["lines"] == 0 and time.monotonic() < deadline:
        time.sleep(0.02)
    assert get_json(f"{url}api/state")[1]["ended"] is True


def test_a_reader_that_never_reads_holds_up_nobody(serve, tmp_path, competition_trace):
    """A stalled browser: its socket fills, its stream waits; the file is still
    read and another client still gets every new record at once."""
    lines = competition_trace.read_text().splitlines(keepends=True)
    live = tmp_path / "trace.jsonl"
    live.write_text("".join(lines[:5]))
    url = serve(live, poll_s=0.02)
    port = int(url.rsplit(":", 1)[1].strip("/"))
    stalled = socket.create_connection(("127.0.0.1", port))
    stalled.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    stalled.sendall(b"GET /api/live?from=0 HTTP/1.1\r\nHost: x\r\n\r\n")  # and never reads
    try:
        append(live, lines[5:-10])  # ~300 kB: far more than the stalled socket takes
        with urllib.request.urlopen(f"{url}api/live?from={len(lines) - 10}", timeout=10) as resp:
            t0 = time.monotonic()
            append(live, lines[-10:])
            got = sse_records(resp, 10, timeout=5)
            assert got == [json.loads(line) for line in lines[-10:]]
            assert time.monotonic() - t0 < 2
        assert get_json(f"{url}api/state")[1]["ended"] is True
    finally:
        stalled.close()


def test_a_new_run_that_outgrows_the_old_file_between_reads_is_seen(tmp_path, failing_trace, competition_trace):
    """Rewritten in place (same inode) and already larger than before: the start line differs."""
    from plugins.monitor.follow import Follower

    live = tmp_path / "trace.jsonl"
    live.write_text("".join(failing_trace.read_text().splitlines(keepends=True)[:5]))
    f = Follower(str(live))
    f.read_all()
    assert f.model.start["mission"] == "short_fail" and f.generation == 0
    with open(live, "r+") as fh:  # the same file, truncated and rewritten at once
        fh.truncate(0)
        fh.write(competition_trace.read_text())
    f.read_all()
    assert f.generation == 1 and f.model.start["mission"] == "competition"
    assert f.model.tick_count == records(competition_trace)[-1]["ticks"] and not f.model.warnings

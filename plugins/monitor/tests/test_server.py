"""The monitor's HTTP API on real traces: /api/state folds as the trace says,
/api/trace sends the records, the page and its files are served."""
import json
import urllib.request

from .conftest import fold, get_json, records


def test_state_api_is_the_trace_folded_to_that_tick(serve, competition_trace):
    url = serve(competition_trace)
    names = [n[0] for n in records(competition_trace)[0]["nodes"]]
    n = records(competition_trace)[-1]["ticks"]
    for tick in (0, 1, 333, 1726, n):
        code, state = get_json(f"{url}api/state?tick={tick}")
        assert code == 200 and state["tick"] == tick and state["ticks"] == n
        want = fold(competition_trace, tick)
        assert {names[d["id"]]: d["status"] for d in state["nodes"]} == want["status"]
        assert [d["id"] for d in state["nodes"]] == list(range(len(names)))
        assert state["bb"] == want["bb"]
        if tick:
            assert [state["true"][k] for k in ("x_cm", "y_cm", "theta_deg")] == want["true"]
    code, last = get_json(f"{url}api/state")
    assert code == 200 and last["tick"] == n and last["ended"] is True


def test_a_bad_tick_is_a_clear_400(serve, failing_trace):
    url = serve(failing_trace)
    for bad in ("abc", "-3", "1.5"):
        code, body = get_json(f"{url}api/state?tick={bad}")
        assert code == 400
        assert body == {"error": f"tick must be a whole number of 0 or more, got {bad!r}"}


def test_the_records_and_the_page_are_served(serve, failing_trace):
    url = serve(failing_trace)
    with urllib.request.urlopen(f"{url}api/trace", timeout=10) as resp:
        body = resp.read().decode()
        assert resp.headers["X-Trace-Lines"] == str(len(body.splitlines()))
    assert [json.loads(line) for line in body.splitlines()] == records(failing_trace)
    with urllib.request.urlopen(f"{url}api/trace?from=3", timeout=10) as resp:
        assert [json.loads(line) for line in resp.read().decode().splitlines()] == records(failing_trace)[3:]
    code, info = get_json(f"{url}api/info")
    assert code == 200 and info["mode"] == "trace" and info["lines"] == len(records(failing_trace))
    assert info["warnings"] == [] and info["error"] is None
    with urllib.request.urlopen(url, timeout=10) as resp:
        page = resp.read().decode()
    assert resp.headers["Content-Type"].startswith("text/html")
    scripts = [p.split('"')[0] for p in page.split('src="')[1:]]
    styles = [p.split('"')[0] for p in page.split('href="')[1:] if p.split('"')[0].endswith(".css")]
    assert scripts and styles
    for path in scripts + styles:  # everything the page loads comes from this server: no CDN
        assert path.startswith("/static/"), path
        with urllib.request.urlopen(url.rstrip("/") + path, timeout=10) as resp:
            assert resp.status == 200 and resp.read()

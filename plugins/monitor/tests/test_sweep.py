"""`istallion monitor SWEEP_DIR`: the trials of sweep.json, each with a link to
its trace when the sweep kept one (trials/<seed>/trace.jsonl)."""
import json
import urllib.error
import urllib.request

import pytest

from plugins.monitor.sweep import SweepError, load_sweep

from .conftest import get_json, records


def test_the_trials_are_listed_with_their_traces(sweep_dir):
    listing = load_sweep(str(sweep_dir))
    s = json.loads((sweep_dir / "sweep.json").read_text())
    assert listing["mission"] == "short_fail" and listing["successes"] == s["successes"] == 0
    assert [t["seed"] for t in listing["trials"]] == [1, 2]
    one, two = listing["trials"]
    assert one["success"] is False and one["reason"] == s["records"][0]["reason"]
    assert "timed out" in one["reason"]
    assert one["pos_error_cm"] == s["records"][0]["pos_error_cm"]
    assert one["trace"] == "trial/1/" and two["trace"] is None


def test_a_trial_trace_is_served_under_its_seed(serve, sweep_dir):
    url = serve(sweep_dir)
    code, info = get_json(f"{url}api/info")
    assert code == 200 and info["mode"] == "sweep"
    code, listing = get_json(f"{url}api/sweep")
    assert code == 200 and [t["trace"] for t in listing["trials"]] == ["trial/1/", None]
    trace = sweep_dir / "trials" / "1" / "trace.jsonl"
    code, state = get_json(f"{url}trial/1/api/state")
    assert code == 200 and state["ticks"] == records(trace)[-1]["ticks"] and state["ended"]
    with urllib.request.urlopen(f"{url}trial/1/", timeout=10) as resp:
        assert b'data-role="tick"' in resp.read()
    code, body = get_json(f"{url}trial/2/api/state")
    assert code == 404 and body == {"error": "trial 2 has no trace in this sweep (trials/2/trace.jsonl)"}
    code, body = get_json(f"{url}trial/x/api/state")
    assert code == 404


def test_a_folder_that_is_not_a_sweep(tmp_path):
    with pytest.raises(SweepError, match=r"no sweep.json"):
        load_sweep(str(tmp_path))
    (tmp_path / "sweep.json").write_text("{not json")
    with pytest.raises(SweepError, match=r"sweep.json:1:2: not JSON"):
        load_sweep(str(tmp_path))
    (tmp_path / "sweep.json").write_text('{"records": 3}')
    with pytest.raises(SweepError, match=r"sweep.json: no \"records\" list: not a sweep summary"):
        load_sweep(str(tmp_path))


def test_the_listing_page_is_served(serve, sweep_dir):
    url = serve(sweep_dir)
    with urllib.request.urlopen(url, timeout=10) as resp:
        assert b'data-role="sweep"' in resp.read()
    with pytest.raises(urllib.error.HTTPError):
        urllib.request.urlopen(f"{url}api/state", timeout=10)


def test_the_sweeps_own_file_shows_its_folder(serve, sweep_dir):
    # it used to be read as a trace: "not an iStallion trace: not JSON"
    url = serve(sweep_dir / "sweep.json")
    assert get_json(f"{url}api/info")[1]["mode"] == "sweep"
    code, listing = get_json(f"{url}api/sweep")
    assert code == 200 and [t["trace"] for t in listing["trials"]] == ["trial/1/", None]

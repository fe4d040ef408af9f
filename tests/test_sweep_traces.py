"""A sweep keeps the traces of its failed trials (all of them with --keep-traces) where
`istallion monitor SWEEP_DIR` finds them (trials/<seed>/trace.jsonl), each the trace
`istallion sim` writes with the trial's reproduce command; each record says so."""
import json
import os
import shlex

import pytest

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SQUARE = os.path.join(ROOT, "missions", "square.yaml")
MINIMAL = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
# seed 1 ends ~100 cm off (a success under 200 cm), seed 2 ~360 cm off: a failure
ARGS = ["--robot", MINIMAL, "--max-error-cm", "200", "--min-success", "0", "-n", "2", "-q"]


def sweep(out, *extra, jobs="2"):
    rc = main(["sweep", SQUARE, "--jobs", jobs, "--out", str(out), *ARGS, *extra])
    assert rc == 0
    return json.loads((out / "sweep.json").read_text())


def trial_dirs(out):
    trials = out / "trials"
    return sorted(os.listdir(trials)) if trials.is_dir() else []


def test_the_failed_trials_trace_is_kept_and_equals_its_reproduction(tmp_path, monkeypatch):
    s = sweep(tmp_path / "sw")
    ok, bad = s["records"]
    assert (ok["seed"], ok["success"], bad["seed"], bad["success"]) == (1, True, 2, False)
    assert trial_dirs(tmp_path / "sw") == ["2"]
    assert ok["trace"] is None and bad["trace"] == "trials/2/trace.jsonl"
    kept = (tmp_path / "sw" / bad["trace"]).read_text()
    assert kept.endswith("\n") and '"type":"end"' in kept.splitlines()[-1]
    # the reproduce command writes the same trace
    words = shlex.split(s["failures"][0]["reproduce"])
    assert words[:2] == ["istallion", "sim"]
    monkeypatch.chdir(tmp_path)
    assert main(words[1:] + ["--out", str(tmp_path / "again")]) in (0, 1)
    assert (tmp_path / "again" / "trace.jsonl").read_text() == kept


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_keep_traces_keeps_all_and_a_new_sweep_drops_old_ones(tmp_path, jobs):
    s = sweep(tmp_path / "sw", "--keep-traces", jobs=jobs)
    assert trial_dirs(tmp_path / "sw") == ["1", "2"]
    assert [r["trace"] for r in s["records"]] == ["trials/1/trace.jsonl", "trials/2/trace.jsonl"]
    s = sweep(tmp_path / "sw", jobs=jobs)  # the same folder again, without --keep-traces
    assert trial_dirs(tmp_path / "sw") == ["2"]


def test_the_monitor_lists_and_serves_the_kept_trace(tmp_path):
    pytest.importorskip("aiohttp")
    from plugins.monitor.server import MonitorServer
    from plugins.monitor.tests.conftest import get_json

    sweep(tmp_path / "sw")
    srv = MonitorServer(str(tmp_path / "sw"), host="127.0.0.1", port=0)
    url = srv.start()
    try:
        code, listing = get_json(f"{url}api/sweep")
        assert code == 200 and [t["trace"] for t in listing["trials"]] == [None, "trial/2/"]
        code, state = get_json(f"{url}trial/2/api/state")
        assert code == 200 and state["ended"] and state["ticks"] > 0
        assert get_json(f"{url}trial/1/api/state")[0] == 404
    finally:
        srv.stop()

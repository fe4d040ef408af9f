"""Traces for the monitor's tests, made by running real missions through
`istallion sim` once per session, and the independent fold the tests check
the monitor against."""
from __future__ import annotations

import json
import pathlib
import shutil

import pytest
from ruamel.yaml import YAML

from executive.cli import main

ROOT = pathlib.Path(__file__).resolve().parents[3]
HERE = pathlib.Path(__file__).resolve().parent
MISSIONS = HERE / "missions"


def simulate(out: pathlib.Path, mission, *extra) -> pathlib.Path:
    """Run `istallion sim MISSION --out OUT ...` in this process; the trace's path."""
    rc = main(["sim", str(mission), "--out", str(out), *extra])
    assert rc in (0, 1), f"istallion sim {mission} exited {rc}"
    return out / "trace.jsonl"


def field_event(field_yaml: pathlib.Path) -> dict:
    """The `field` event (monitor_contract) of a simulator field file, computed
    here from the YAML: for traces written before the simulator writes it."""
    f = YAML(typ="safe").load(field_yaml.read_text())["field"]
    tile = float(f.get("tile_cm", 30.48))
    obstacles = []
    for ob in f.get("obstacles") or []:
        if "box" in ob:
            b = ob["box"]
            obstacles.append({"kind": "box", "center": [c * tile for c in b["center"]],
                              "size_cm": list(b["size_cm"]), "angle_deg": b.get("angle_deg", 0)})
        else:
            c = ob["cylinder"]
            obstacles.append({"kind": "cylinder", "center": [v * tile for v in c["center"]],
                              "radius_cm": c["radius_cm"]})
    targets = [{"center": [v * tile for v in t["center"]], "radius_cm": t["radius_cm"]}
               for t in f.get("targets") or []]
    w, h = f["size_tiles"]
    return {"type": "event", "t": 0.0, "kind": "field", "size_cm": [w * tile, h * tile], "tile_cm": tile,
            "gridline_width_cm": f.get("gridline_width_cm", 1.0), "start_corner": f.get("start_corner", 0),
            "obstacles": obstacles, "targets": targets, "launch_point": None}


def with_field(trace: pathlib.Path, field_yaml: pathlib.Path) -> pathlib.Path:
    """The trace with a `field` event after its start line, unless it has one."""
    lines = trace.read_text().splitlines(keepends=True)
    if not any('"kind":"field"' in line for line in lines[:20]):
        lines.insert(1, json.dumps(field_event(field_yaml), separators=(",", ":")) + "\n")
        trace.write_text("".join(lines))
    return trace


def records(trace: pathlib.Path) -> list[dict]:
    return [json.loads(line) for line in trace.read_text().splitlines() if line.strip()]


def fold(trace: pathlib.Path, tick: int) -> dict:
    """The state at `tick`, folded as docs/trace.md says, independently of the monitor:
    {"status": {name: status}, "bb": {...}, "est": pose, "true": pose, "t": t}."""
    status, feedback, bb, est, true, t = {}, {}, {}, None, None, 0.0
    names = []
    for rec in records(trace):
        if rec["type"] == "start":
            names = [n[0] for n in rec["nodes"]]
        elif rec["type"] == "tick":
            if rec["tick"] > tick:
                break
            status.update(rec.get("nodes", {}))
            feedback.update(rec.get("feedback", {}))
            for k, v in rec.get("bb", {}).items():
                if v is None:
                    bb.pop(k, None)
                else:
                    bb[k] = v
            est, true, t = rec.get("est"), rec.get("true"), rec["t"]
    return {"status": {n: status.get(n, "INVALID") for n in names}, "feedback": feedback, "bb": bb, "est": est,
            "true": true, "t": t}


def event_ticks(trace: pathlib.Path) -> list[tuple[str, int]]:
    """(kind, tick) of every event: the tick of the first tick line after it (after the
    last tick line: the last tick), counted here from the file."""
    out, ticks = [], 0
    for rec in records(trace):
        if rec["type"] == "tick":
            ticks += 1
        elif rec["type"] == "event":
            out.append((rec["kind"], ticks + 1))
    return [(kind, min(tick, ticks)) for kind, tick in out]


def failure_ticks(trace: pathlib.Path) -> list[int]:
    """The ticks at which some node's status became FAILURE."""
    return [rec["tick"] for rec in records(trace)
            if rec["type"] == "tick" and "FAILURE" in rec.get("nodes", {}).values()]


def big_tree_mission(path: pathlib.Path, phases: int = 12, steps: int = 10) -> pathlib.Path:
    """A mission of about 200 nodes that runs a second or so: phases of a
    fallback that fails first, a pause, a sequence of steps and a log line."""
    phase_nodes = []
    for p in range(phases):
        leaves = [{"success": {"name": f"step {p}.{s}"}} for s in range(steps)]
        phase_nodes.append({"sequence": {"name": f"phase {p}", "children": [
            {"selector": {"name": f"try {p}", "children": [{"failure": {"name": f"bad {p}"}},
                                                            {"success": {"name": f"good {p}"}}]}},
            {"wait": {"name": f"pause {p}", "seconds": 0.08}},
            {"sequence": {"name": f"steps {p}", "children": leaves}},
            {"log": {"name": f"log {p}", "message": f"phase {p} done"}}]}})
    doc = {"mission": "big_tree", "description": "about 200 nodes",
           "root": {"sequence": {"name": "big tree", "children": phase_nodes}}}
    with open(path, "w") as fh:
        YAML().dump(doc, fh)
    return path


@pytest.fixture(scope="session")
def competition_trace(tmp_path_factory) -> pathlib.Path:
    """The competition (seed 1) with the field event of its field."""
    out = tmp_path_factory.mktemp("competition")
    trace = simulate(out, ROOT / "missions" / "competition.yaml", "--seed", "1")
    return with_field(trace, ROOT / "missions" / "fields" / "default.yaml")


@pytest.fixture(scope="session")
def failing_trace(tmp_path_factory) -> pathlib.Path:
    out = tmp_path_factory.mktemp("failing")
    return simulate(out, MISSIONS / "short_fail.yaml", "--seed", "1")


@pytest.fixture(scope="session")
def big_trace(tmp_path_factory) -> pathlib.Path:
    out = tmp_path_factory.mktemp("big")
    mission = big_tree_mission(out / "big_tree.yaml")
    return simulate(out, mission, "--seed", "1")


@pytest.fixture(scope="session")
def sweep_dir(tmp_path_factory) -> pathlib.Path:
    """A real sweep of the failing mission (2 trials), with the trace of trial 1
    kept where sweeps keep them (trials/<seed>/trace.jsonl) and none for trial 2."""
    out = tmp_path_factory.mktemp("sweep")
    rc = main(["sweep", str(MISSIONS / "short_fail.yaml"), "-n", "2", "--jobs", "1", "--out", str(out), "-q"])
    assert rc in (0, 1) and (out / "sweep.json").is_file()  # 1: the trials failed, as they should
    assert (out / "trials" / "1" / "trace.jsonl").is_file()  # the sweep keeps failed trials' traces
    shutil.rmtree(out / "trials" / "2")  # a trial without one, as with a successful trial
    return out


@pytest.fixture
def serve():
    """serve(PATH, **options) -> base URL of a monitor serving PATH on a free port,
    stopped after the test."""
    from plugins.monitor.server import MonitorServer

    servers = []

    def start(path, **options):
        srv = MonitorServer(str(path), host="127.0.0.1", port=0, **options)
        servers.append(srv)
        return srv.start()

    yield start
    for srv in servers:
        srv.stop()


def get_json(url: str):
    """(status, JSON body) of a GET."""
    import urllib.error
    import urllib.request

    try:
        with urllib.request.urlopen(url, timeout=10) as resp:
            return resp.status, json.loads(resp.read())
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read())

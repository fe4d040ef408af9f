"""The simulator writes its field to the trace, for viewers that read only the trace."""
import json
import os
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def test_the_trace_carries_the_field_once_before_the_first_tick(tmp_path):
    run = subprocess.run([sys.executable, "-m", "executive.cli", "sim", os.path.join(REPO, "missions", "square.yaml"),
                          "--field", os.path.join(REPO, "missions", "fields", "default.yaml"), "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=120, cwd=REPO)
    assert run.returncode in (0, 1), run.stderr
    lines = [json.loads(l) for l in (tmp_path / "trace.jsonl").read_text().splitlines()]
    fields = [i for i, l in enumerate(lines) if l.get("kind") == "field"]
    first_tick = next(i for i, l in enumerate(lines) if l["type"] == "tick")
    assert len(fields) == 1 and fields[0] < first_tick
    f = lines[fields[0]]
    assert f["t"] == 0.0 and f["size_cm"] == [365.76, 365.76] and f["tile_cm"] == 30.48
    # missions/fields/default.yaml: a 20 cm box at tile (5.5, 2.5) and a cylinder of radius 8 at (2.5, 6.5)
    assert {"kind": "box", "center": [167.64, 76.2], "size_cm": [20.0, 20.0], "angle_deg": 0.0} in f["obstacles"]
    assert {"kind": "cylinder", "center": [76.2, 198.12], "radius_cm": 8.0} in f["obstacles"]
    assert f["targets"] == [{"center": [289.56, 289.56], "radius_cm": 15.0}]

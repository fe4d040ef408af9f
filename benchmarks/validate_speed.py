"""`istallion validate` on a 100-node mission: the whole command (a fresh
process: Python start, plugin registry, YAML, checks) and the check alone.
Prints a table, then {"nodes", "command_s", "check_ms"}.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from executive.mission import load_mission  # noqa: E402
from executive.registry import default_registry  # noqa: E402


def mission_text(groups: int = 19) -> str:
    lines = ["mission: big", "blackboard: {pause: 0.1, side: 30.0, level: 2}", "root:", "  sequence:",
             "    children:"]
    for i in range(groups):  # 5 nodes each, + root + 4 = 100 nodes
        lines += ["      - selector:", f"          name: group {i}", "          children:",
                  "            - check: {key: level, op: '>', value: 5}",
                  "            - timeout:", "                seconds: 5",
                  "                child: {wait: {seconds: '${pause}'}}",
                  "            - drive: {distance_cm: '${side}'}"]
    lines += ["      - success", "      - log: {message: done}", "      - set: {key: level, value: 1}",
              "      - rotate: {angle_deg: 90}"]
    return "\n".join(lines) + "\n"


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "big.yaml")
        with open(path, "w") as fh:
            fh.write(mission_text())
        reg = default_registry()
        nodes = load_mission(path, reg).node_count()
        t0 = time.perf_counter()
        for _ in range(20):
            load_mission(path, reg)
        check_ms = (time.perf_counter() - t0) / 20 * 1e3
        exe = os.path.join(os.path.dirname(sys.executable), "istallion")
        runs = []
        for _ in range(5):
            t0 = time.perf_counter()
            out = subprocess.run([exe, "validate", path], capture_output=True, text=True)
            runs.append(time.perf_counter() - t0)
            assert out.returncode == 0, out.stderr
        command_s = min(runs)
    print(f"{'what':<40}{'time':>12}")
    print(f"{'istallion validate (whole command)':<40}{command_s:>10.3f} s")
    print(f"{'load and check alone':<40}{check_ms:>9.1f} ms")
    print(f"{nodes} nodes; target: well under a second")
    print(json.dumps({"nodes": nodes, "command_s": round(command_s, 3), "check_ms": round(check_ms, 2)}))


if __name__ == "__main__":
    main()

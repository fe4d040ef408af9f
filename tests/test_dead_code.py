"""No dead code: vulture finds no unused function, method, class or import,
and no unreachable code, across the engine, the plugins, their tests, the
benchmarks and the examples. Hooks that py_trees and pytest call by name are
named below."""
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CALLED_BY_NAME = ["initialise", "terminate", "clean_blackboard", "run_behaviour", "run_mission", "output_key",
                  "pytest_addoption", "pytest_terminal_summary"]
KINDS = ("unused function", "unused method", "unused class", "unused import", "unreachable code")


def test_vulture_finds_no_dead_code():
    exe = shutil.which("vulture", path=os.path.dirname(sys.executable)) or "vulture"
    out = subprocess.run([exe, "executive", "plugins", "tests", "benchmarks", "examples", "docs",
                          "--min-confidence", "60", "--ignore-names", ",".join(CALLED_BY_NAME)],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    dead = [line for line in out.stdout.splitlines() if any(k in line for k in KINDS)]
    assert not dead, "\n".join(dead)


def test_pyflakes_finds_no_unused_import_or_name():
    out = subprocess.run([sys.executable, "-m", "pyflakes", "executive", "plugins", "tests", "examples"],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr

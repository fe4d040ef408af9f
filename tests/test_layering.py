"""The engine never imports the plugins; plugins use only its public API; the
engine's own modules form layers (no import cycles)."""
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def lint_imports():
    exe = shutil.which("lint-imports", path=os.path.dirname(sys.executable)) or "lint-imports"
    return subprocess.run([exe, "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=120)


def test_import_contracts_are_kept():
    out = lint_imports()
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "The engine never imports the plugins KEPT" in out.stdout
    assert "Plugins reach the engine only through its public API KEPT" in out.stdout
    assert "The engine's own layers: each module imports only those below it (no cycles) KEPT" in out.stdout

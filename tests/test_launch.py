"""The `istallion` command: a signal while Python is still loading the engine is
one line and exit 1, never a traceback (istallion/__init__.py)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMMAND = os.path.join(os.path.dirname(sys.executable), "istallion")


def loading_time() -> float:
    """How long `istallion --version` takes here (loading the engine, mostly)."""
    t0 = time.monotonic()
    subprocess.run([COMMAND, "--version"], capture_output=True, check=True, timeout=60)
    return time.monotonic() - t0


def wait_for_own_handlers(pid: int, timeout: float = 20.0) -> None:
    """Until the process catches SIGTERM: `istallion.main` has installed its handlers. Before
    that, Python itself is starting (its `site` module), where no code of ours can run."""
    mask = 1 << (signal.SIGTERM - 1)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with open(f"/proc/{pid}/status") as fh:
            caught = next(line for line in fh if line.startswith("SigCgt:"))
        if int(caught.split()[1], 16) & mask:
            return
        time.sleep(0.002)
    raise AssertionError("istallion never installed its signal handlers")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_a_signal_while_the_engine_loads_is_one_line(sig):
    whole = loading_time()
    for fraction in (0.0, 0.2, 0.4, 0.6):  # moments inside the import of executive and its libraries
        proc = subprocess.Popen([COMMAND, "validate", os.path.join(ROOT, "missions", "square.yaml")],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
        wait_for_own_handlers(proc.pid)
        time.sleep(whole * fraction)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
        assert "Traceback" not in err, (fraction, err)
        if proc.returncode != 0:  # the signal came while it ran (not after it finished)
            assert proc.returncode in (1, -sig), (fraction, proc.returncode, err)
            assert len(err.strip().splitlines()) <= 1, (fraction, err)


@pytest.mark.parametrize("sig, line", [(signal.SIGINT, "istallion: interrupted"),
                                       (signal.SIGTERM, "istallion: stopped by SIGTERM")])
def test_a_signal_inside_the_import_is_held_until_it_ends(monkeypatch, capsys, sig, line):
    import types

    import istallion

    class Loading(types.ModuleType):
        """The signal lands while `main` is being imported, inside code that would
        wrap an exception (as a dataclass's __set_name__ does)."""

        def __getattr__(self, name):
            try:
                signal.raise_signal(sig)
            except BaseException as exc:
                raise RuntimeError("wrapped") from exc
            return lambda: pytest.fail("the command ran after the signal")

    before = signal.getsignal(signal.SIGINT)
    monkeypatch.setitem(sys.modules, "executive.cli", Loading("executive.cli"))
    assert istallion.main() == 1
    assert capsys.readouterr().err == line + "\n"
    assert signal.getsignal(signal.SIGINT) is before  # the run's own Ctrl-C handling finds it unchanged

"""Every kind of bad mission file gets FILE:LINE:COL: message, exit 2, no traceback."""
import glob
import os
import re

import pytest

from executive.cli import main

BAD = sorted(glob.glob(os.path.join(os.path.dirname(__file__), "bad", "missions", "[0-9]*.yaml")))


def expectation(path):
    with open(path, encoding="utf-8") as fh:
        first = fh.readline()
    m = re.match(r"# expect: (?:(\S+\.yaml):)?(\d+):(\d+) (.*)", first)
    assert m, f"{path} lacks an '# expect: LINE:COL message' header"
    file_name, line, col, text = m.groups()
    return (file_name or os.path.basename(path)), int(line), int(col), text.strip()


def arguments(path) -> list[str]:
    """The command-line options a golden file is validated with: a second line
    '# args: --kind mission' (paths in it are relative to the golden's folder)."""
    with open(path, encoding="utf-8") as fh:
        fh.readline()
        second = fh.readline()
    return second.split()[2:] if second.startswith("# args:") else []


def test_there_are_at_least_twenty_distinct_bad_files():
    assert len(BAD) >= 20
    assert len({expectation(p)[3].split("'")[0] for p in BAD}) >= 20


@pytest.mark.parametrize("path", BAD, ids=[os.path.basename(p) for p in BAD])
def test_bad_file_reports_place_and_reason(path, capsys):
    file_name, line, col, text = expectation(path)
    code = main(["validate", "-q", path, *arguments(path)])
    err = capsys.readouterr().err
    assert code == 2
    assert "Traceback" not in err
    lines = [l for l in err.splitlines() if "warning:" not in l]
    assert lines, "no error printed"
    for l in lines:  # every line has the FILE:LINE:COL: form
        assert re.match(r"^.+\.yaml:\d+:\d+: ", l), l
    wanted = f"{file_name}:{line}:{col}: {text}"
    assert any(wanted in l for l in lines), f"wanted {wanted!r} in:\n{err}"


def test_all_errors_of_a_file_at_once(tmp_path, capsys):
    bad = tmp_path / "many.yaml"
    bad.write_text("root:\n  sequence:\n    children:\n      - wiat: {seconds: 1}\n"
                   "      - wait: {seconds: x}\n      - selector: {children: []}\n")
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:4:9:" in err and f"{bad}:5:25:" in err and f"{bad}:6:19:" in err


def test_good_file_passes(tmp_path, capsys):
    good = tmp_path / "good.yaml"
    good.write_text("blackboard: {t: 0.5}\nroot:\n  sequence:\n    children:\n"
                    "      - wait: {seconds: '${t}'}\n      - success\n")
    assert main(["validate", str(good)]) == 0
    assert "ok" in capsys.readouterr().out


def test_missing_file(capsys):
    assert main(["validate", "/no/such/mission.yaml"]) == 2
    assert "/no/such/mission.yaml:1:1: no such file" in capsys.readouterr().err

"""Robot configs are checked like missions: FILE:LINE:COL, every problem at once."""
import glob
import os

import pytest

from executive.cli import main
from test_validate_bad_files import expectation

BAD = sorted(glob.glob(os.path.join(os.path.dirname(__file__), "bad", "configs", "[0-9]*.yaml")))
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.parametrize("path", BAD, ids=[os.path.basename(p) for p in BAD])
def test_bad_config_reports_place_and_reason(path, capsys):
    file_name, line, col, text = expectation(path)
    assert main(["validate", "-q", path]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert f"{file_name}:{line}:{col}: {text}" in err, err


def test_shipped_files_are_valid(capsys):
    files = sorted(glob.glob(os.path.join(ROOT, "missions", "**", "*.yaml"), recursive=True))
    assert files
    assert main(["validate", "-q", *files]) == 0, capsys.readouterr().err


def test_switching_an_implementation_is_one_line(tmp_path, istallion_registry):
    from executive.config import load_robot_config

    p = tmp_path / "r.yaml"
    p.write_text("modules:\n  driver: {use: sim}\n  odometer: {use: midpoint}\n")
    a = load_robot_config(str(p), istallion_registry)
    p.write_text("modules:\n  driver: {use: sim}\n  odometer: {use: end_of_step}\n")
    b = load_robot_config(str(p), istallion_registry)
    assert a.modules["odometer"].cls.NAME == "midpoint" and b.modules["odometer"].cls.NAME == "end_of_step"

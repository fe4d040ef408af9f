"""`istallion validate` knows every kind of file, and checks a mission with the
robot, field and instructions it would run with, as `sim` does before it starts.

tests/bad/files/: one file per kind mistake (a field without `field:`, a typo
in a top-level key, plain text, a file of no kind); tests/bad/combos/: one
mission per combination mistake, with the options it is checked with (`# args:`,
paths relative to that folder). Each gets FILE:LINE:COL: message and exit 2,
from `validate` and from `sim`, never a traceback.
"""
import glob
import os
import re

import pytest

from executive.cli import main
from test_validate_bad_files import arguments, expectation

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
FILES = sorted(glob.glob(os.path.join(HERE, "bad", "files", "[0-9]*")))
COMBOS = sorted(glob.glob(os.path.join(HERE, "bad", "combos", "[0-9]*.yaml")))
PLACE = re.compile(r"^.+:\d+:\d+: ")


def _lines(err: str) -> list[str]:
    return [line for line in err.splitlines() if "warning:" not in line]


def _check_golden(path, lines):
    file_name, line, col, text = expectation(path)
    assert lines, "no error printed"
    assert "Traceback" not in "\n".join(lines)
    for l in lines:
        assert PLACE.match(l), l
    wanted = f"{file_name}:{line}:{col}: {text}"
    assert any(wanted in l for l in lines), f"wanted {wanted!r} in:\n" + "\n".join(lines)


@pytest.mark.parametrize("path", FILES, ids=[os.path.basename(p) for p in FILES])
def test_each_kind_gets_messages_about_its_kind(path, capsys):
    assert main(["validate", "-q", path, *arguments(path)]) == 2
    _check_golden(path, _lines(capsys.readouterr().err))


@pytest.mark.parametrize("path", COMBOS, ids=[os.path.basename(p) for p in COMBOS])
def test_combination_errors_in_validate(path, capsys, monkeypatch):
    monkeypatch.chdir(os.path.dirname(path))
    assert main(["validate", "-q", os.path.basename(path), *arguments(path)]) == 2
    _check_golden(path, _lines(capsys.readouterr().err))


@pytest.mark.parametrize("path", COMBOS, ids=[os.path.basename(p) for p in COMBOS])
def test_combination_errors_in_sim_are_the_same(path, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(os.path.dirname(path))
    name = os.path.basename(path)
    assert main(["validate", "-q", name, *arguments(path)]) == 2
    from_validate = _lines(capsys.readouterr().err)
    code = main(["sim", name, *arguments(path), "--out", str(tmp_path / "o"), "--max-time", "5"])
    from_sim = _lines(capsys.readouterr().err)
    assert code == 2
    _check_golden(path, from_sim)
    assert from_sim == from_validate
    assert not (tmp_path / "o").exists()  # nothing ran


def test_wrong_file_for_an_option_is_one_line_in_run(capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(os.path.join(HERE, "bad", "combos"))
    code = main(["run", "08_field_as_robot.yaml", "--robot", "f06_small.yaml", "--out", str(tmp_path / "o")])
    err = _lines(capsys.readouterr().err)
    assert code == 2 and err == ["f06_small.yaml:1:1: this is a field file, not a robot config (given as --robot)"]


def test_bad_instructions_in_run_say_where(capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(os.path.join(HERE, "bad", "combos"))
    code = main(["run", "05_start_corner.yaml", "--robot", os.path.join(ROOT, "missions", "robots", "sim.yaml"),
                 "--instructions", "i05_corner.yaml", "--out", str(tmp_path / "o")])
    err = _lines(capsys.readouterr().err)
    assert code == 2 and len(err) == 1 and err[0].startswith("i05_corner.yaml:2:17: 'start_corner' = 5")


def test_competition_with_bad_instructions_names_the_file_not_mavlink(tmp_path, capsys):
    """Over the embedded link, bad instructions used to exit 1 with a MAVLink parameter name."""
    ins = tmp_path / "ins.yaml"
    ins.write_text("parameters:\n  start_corner: 7\n  launch_point: [30, 4]\n")
    code = main(["sim", os.path.join(ROOT, "missions", "competition.yaml"), "--instructions", str(ins),
                 "--out", str(tmp_path / "o")])
    err = _lines(capsys.readouterr().err)
    assert code == 2, err
    assert all(l.startswith(f"{ins}:") for l in err), err
    assert any(l.startswith(f"{ins}:2:17: 'start_corner' = 7 does not fit localize 'corner'") for l in err), err
    assert any(l.startswith(f"{ins}:3:17: 'launch_point' [30, 4] is outside the 12 x 12 tile field") for l in err)
    assert "START_CORNER" not in "\n".join(err)


def test_good_combinations_validate(capsys):
    m = os.path.join(ROOT, "missions")
    assert main(["validate", f"{m}/competition.yaml", "--robot", f"{m}/robots/sim.yaml",
                 "--field", f"{m}/fields/default.yaml", "--instructions", f"{m}/instructions/default.yaml"]) == 0
    assert capsys.readouterr().out.strip().endswith("competition.yaml: ok")
    assert main(["validate", f"{m}/competition.yaml", "--robot", f"{m}/robots/sim.yaml",
                 "--field", f"{m}/fields/corner2.yaml"]) == 0, capsys.readouterr().err
    assert main(["validate", "-q", f"{m}/waypoints.yaml", "--robot", f"{m}/robots/sim-link.yaml",
                 "--instructions", f"{m}/instructions/waypoints.yaml"]) == 0, capsys.readouterr().err


def test_combination_options_need_missions(capsys):
    m = os.path.join(ROOT, "missions")
    assert main(["validate", f"{m}/robots/sim.yaml", "--field", f"{m}/fields/default.yaml"]) == 2
    err = _lines(capsys.readouterr().err)
    assert err == [f"{m}/robots/sim.yaml:1:1: this is a robot config, not a mission file (given as the mission)"]


def test_shipped_files_are_recognised(istallion_registry):
    from executive.cli_files import kind_of

    for sub, kind in (("", "mission"), ("robots", "robot"), ("fields", "field"), ("instructions", "instructions")):
        files = glob.glob(os.path.join(ROOT, "missions", sub, "*.yaml"))
        assert files
        for f in files:
            assert kind_of(f, istallion_registry) == kind, f


def test_a_waypoint_file_for_a_ground_station_is_named(capsys):
    path = os.path.join(ROOT, "missions", "instructions", "waypoints.waypoints")
    assert main(["validate", path]) == 2
    err = _lines(capsys.readouterr().err)
    assert len(err) == 1 and err[0].startswith(f"{path}:1:1: a QGC WPL waypoint file")
    assert main(["sim", os.path.join(ROOT, "missions", "waypoints.yaml"), "--instructions", path]) == 2
    err = _lines(capsys.readouterr().err)
    assert len(err) == 1 and err[0].startswith(f"{path}:1:1: a QGC WPL waypoint file") and "MAVProxy" in err[0]


def test_kind_option_is_checked(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["validate", "--kind", "recipe", os.path.join(ROOT, "missions", "square.yaml")])
    assert exc.value.code == 2
    assert "invalid choice: 'recipe'" in capsys.readouterr().err

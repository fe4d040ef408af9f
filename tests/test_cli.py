"""The command line surface: plugins, show, exit codes, no tracebacks."""
import json
import subprocess
import sys

import pytest

from executive.cli import main


def test_plugins_json_lists_ports(capsys):
    assert main(["plugins", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    wait = next(b for b in info["behaviours"] if b["type"] == "wait")
    assert wait["ports"] == [{"name": "seconds", "direction": "in", "type": "float", "unit": "s",
                              "description": "how long", "required": True, "default": None, "min": 0.0}]
    setter = next(b for b in info["behaviours"] if b["type"] == "set")
    assert setter["outputs"] == ["key"] and setter["ports"][0]["direction"] == "out"
    assert {c["type"] for c in info["control_nodes"]} >= {"sequence", "selector", "parallel", "timeout", "guard"}
    assert any(m["role"] == "odometer" and m["name"] == "midpoint" for m in info["modules"])


def test_plugins_text(capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "wait" in out and "seconds: float s, required" in out
    assert "key (output): any, key required — the blackboard key written" in out


def test_a_plugin_command_cannot_replace_a_built_in_one(capsys, monkeypatch):
    from executive import cli
    from executive.registry import Registry

    reg = Registry().load_entry_points()
    reg.load_one("impostor", lambda: lambda r: r.add_command("validate", lambda argv: 99))
    monkeypatch.setattr(cli, "default_registry", lambda: reg)
    assert main(["validate", "missions/square.yaml"]) == 0
    err = capsys.readouterr().err
    assert "plugin 'impostor' defines a command 'validate', which is built in; ignored" in err


def test_show_ascii_and_dot(tmp_path, capsys):
    m = tmp_path / "m.yaml"
    m.write_text("root:\n  sequence:\n    name: Main\n    children: [success, {wait: {seconds: 1, name: Pause}}]\n")
    assert main(["show", str(m)]) == 0
    out = capsys.readouterr().out
    assert "Main" in out and "Pause" in out
    assert main(["show", str(m), "--format", "dot"]) == 0
    dot = capsys.readouterr().out
    assert dot.lstrip().startswith("digraph") and '"Main"' in dot or "Main" in dot


def test_show_bad_file_is_one_line(tmp_path, capsys):
    m = tmp_path / "m.yaml"
    m.write_text("root:\n  sequnce: {children: [success]}\n")
    assert main(["show", str(m)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].endswith("unknown node type 'sequnce' (did you mean 'sequence'?)")


def test_bad_arguments_exit_2_without_traceback():
    out = subprocess.run([sys.executable, "-m", "executive.cli", "sim"], capture_output=True, text=True)
    assert out.returncode == 2 and "Traceback" not in out.stderr and "usage" in out.stderr


def test_set_override_errors(tmp_path, capsys):
    m = tmp_path / "m.yaml"
    m.write_text("root: success\n")
    assert main(["sim", str(m), "--out", str(tmp_path / "o"), "--set", "driver.nope=1"]) == 2
    assert "has no setting 'nope'" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["sim", "sweep"])
def test_set_use_says_how_to_choose_another_implementation(tmp_path, capsys, command):
    """`--set ROLE.use=NAME` cannot swap a module: the line says what can, with the names there are."""
    m = tmp_path / "m.yaml"
    m.write_text("root: success\n")
    args = [command, str(m), "--out", str(tmp_path / "o"), "--set", "obstacle_avoider.use=wall_follow"]
    assert main(args + (["-n", "1"] if command == "sweep" else [])) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "('astar')" in err[0] and "astar, swap_axes, wall_follow" in err[0]
    assert "include: sim.yaml, then modules: {obstacle_avoider: {use: NAME}}" in err[0]

"""`istallion show` draws the tree with each node's type and parameters."""
import os
import shutil
import subprocess
import sys

import pytest

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_ascii_shows_types_and_the_parameters_given(capsys):
    assert main(["show", os.path.join(ROOT, "missions", "square.yaml")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "{-} Square [sequence]"
    assert "    -^- Four sides [repeat] {count: 4}" in out
    assert "                --> drive {distance_cm: ${side_cm}}" in out
    # defaults are not repeated: rotate's speed is not given in the file
    assert not any("speed" in line for line in out)


def test_objectives_and_the_time_limit_follow_the_tree(tmp_path, capsys):
    assert main(["show", os.path.join(ROOT, "missions", "competition.yaml")]) == 0
    out = capsys.readouterr().out.splitlines()
    tail = out[out.index("") + 1:]
    assert tail[:2] == ["objective hits ≥ ${balls}", "objective back_home ≤ 10 cm"]
    assert "objective time ≤ 300 s" in tail
    assert tail[-2:] == ["time limit: 300 s; when it is up the running branch stops and it runs:",
                         "    --> back to start (time is up) [return_to_start] {field_tiles: ${field_size}}"]
    m = tmp_path / "m.yaml"
    m.write_text("time_limit_s: 5\nroot:\n  wait: {seconds: 9}\n")
    assert main(["show", str(m)]) == 0
    assert capsys.readouterr().out.splitlines()[-2:] == [
        "objective time ≤ 5 s", "time limit: 5 s; when it is up the running branch stops and the mission fails"]
    m.write_text("root:\n  wait: {seconds: 9}\n")
    assert main(["show", str(m)]) == 0
    assert capsys.readouterr().out.splitlines() == ["--> wait {seconds: 9}"]


def test_a_remapped_output_shows_the_key_it_writes(tmp_path, capsys):
    m = tmp_path / "m.yaml"
    m.write_text("root:\n  sequence:\n    children:\n      - set: {key: level, value: 3}\n      - success\n")
    assert main(["show", str(m)]) == 0
    assert "    --> set {key: level, value: 3}" in capsys.readouterr().out


def test_dot_labels_carry_types_and_parameters(capsys):
    assert main(["show", os.path.join(ROOT, "missions", "square.yaml"), "--format", "dot"]) == 0
    dot = capsys.readouterr().out
    assert dot.lstrip().startswith("digraph")
    assert 'label="Four sides\\n[repeat]\\ncount: 4"' in dot
    # one node per tree node (7 in the square mission), each edge from a parent to a child
    assert dot.count("label=") == 7 + 1 and dot.count("->") == 6


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed")
def test_svg_is_written_when_graphviz_is_there(tmp_path, capsys):
    out = tmp_path / "square.svg"
    assert main(["show", os.path.join(ROOT, "missions", "square.yaml"), "--format", "svg", "-o", str(out)]) == 0
    svg = out.read_text()
    assert svg.lstrip().startswith("<?xml") and "Four sides" in svg and "distance_cm: ${side_cm}" in svg


def test_without_graphviz_it_says_how_to_get_it(tmp_path):
    env = dict(os.environ, PATH=os.path.dirname(sys.executable))  # no `dot` on this PATH
    run = subprocess.run([sys.executable, "-m", "executive.cli", "show", os.path.join(ROOT, "missions", "square.yaml"),
                          "--format", "png", "-o", str(tmp_path / "x.png")],
                         capture_output=True, text=True, env=env, timeout=60)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines()[-1] == (
        "istallion: --format png needs Graphviz's 'dot' program: install graphviz (apt-get install graphviz, "
        "brew install graphviz), or use --format dot and render it elsewhere")
    assert "Traceback" not in run.stderr


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == "istallion 0.1.0"


@pytest.mark.parametrize("where", ["afile/x.svg", ".", "nodir/x.svg", "/dev/full"])
def test_an_output_that_cannot_be_written_is_one_line_and_exit_2(tmp_path, capsys, where):
    if shutil.which("dot") is None:
        pytest.skip("needs Graphviz's dot")
    (tmp_path / "afile").write_text("x")
    out = where if where.startswith("/") else str(tmp_path / where)
    assert main(["show", os.path.join(ROOT, "missions", "square.yaml"), "--format", "svg", "-o", out]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"istallion: --output {out}: cannot write it: ") and err.count("\n") == 1, err
    assert "internal error" not in err


@pytest.mark.parametrize("fmt", ["ascii", "dot"])
def test_output_writes_the_text_formats_too(tmp_path, capsys, fmt):
    square = os.path.join(ROOT, "missions", "square.yaml")
    assert main(["show", square, "--format", fmt]) == 0
    shown = capsys.readouterr().out
    out = tmp_path / f"tree.{fmt}"
    assert main(["show", square, "--format", fmt, "-o", str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out}"
    assert out.read_text() == shown
    (tmp_path / "afile").write_text("x")
    for bad in (str(tmp_path), str(tmp_path / "afile" / "x")):
        assert main(["show", square, "--format", fmt, "-o", bad]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"istallion: --output {bad}: cannot write it: ") and err.count("\n") == 1, err


def test_output_writes_the_statuses_at_a_tick(tmp_path, capsys):
    square = os.path.join(ROOT, "missions", "square.yaml")
    assert main(["sim", square, "--out", str(tmp_path / "run")]) == 0
    trace = str(tmp_path / "run" / "trace.jsonl")
    capsys.readouterr()
    assert main(["show", square, "--trace", trace, "--tick", "5"]) == 0
    shown = capsys.readouterr().out
    assert main(["show", square, "--trace", trace, "--tick", "5", "-o", str(tmp_path / "t.txt")]) == 0
    assert (tmp_path / "t.txt").read_text() == shown


def test_duplicate_names_are_shown_as_the_trace_and_coverage_name_them(tmp_path, capsys):
    m = tmp_path / "twice.yaml"
    m.write_text("mission: twice\nsubtrees:\n  pause: {wait: {name: hold, seconds: 0.1}}\n"
                 "root:\n  sequence:\n    children:\n      - subtree: pause\n      - subtree: pause\n"
                 "      - wait: {seconds: 0.1}\n      - wait: {seconds: 0.2}\n")
    assert main(["show", str(m)]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "{-} sequence",
        "    {-} pause [subtree]",
        "        --> hold [wait] {seconds: 0.1}",
        "    {-} pause #2 [subtree]",
        "        --> hold #2 [wait] {seconds: 0.1}",
        "    --> wait {seconds: 0.1}",
        "    --> wait #2 [wait] {seconds: 0.2}",
    ]
    assert main(["show", str(m), "--format", "dot"]) == 0
    dot = capsys.readouterr().out
    assert 'label="hold #2\\n[wait]\\nseconds: 0.1"' in dot and 'label="pause #2\\n[subtree]"' in dot
    assert main(["sim", str(m), "--out", str(tmp_path / "o")]) == 0
    capsys.readouterr()
    assert main(["coverage", str(tmp_path / "o" / "trace.jsonl")]) == 0
    covered = {line.split("  ")[0].strip() for line in capsys.readouterr().out.splitlines()[1:-1]}
    assert {"hold", "hold #2", "pause", "pause #2", "wait", "wait #2"} <= covered

"""Hostile files (issue 13, "Files"): each gets one `FILE:LINE:COL: message` line and
exit 2 from `validate` and from `sim`, quickly and in bounded memory; nothing reaches
the run. The hostile missions that fit in a text file are golden files in
tests/bad/missions/ (39_...); the rest are written here."""
import glob
import os
import re
import subprocess
import sys
import time
import tracemalloc

import pytest

from executive import Port, PortError
from executive.cli import main
from executive.yamlsrc import MAX_FILE_BYTES

HERE = os.path.dirname(__file__)
REPO = os.path.dirname(HERE)
HOSTILE = sorted(p for p in glob.glob(os.path.join(HERE, "bad", "missions", "[0-9]*.yaml"))
                 if int(os.path.basename(p)[:2]) >= 39)
MISSION = "root:\n  sequence:\n    children:\n      - wait: {seconds: 0.1}\n"
LINE = re.compile(r"^.+:\d+:\d+: \S")


def one_error(err: str) -> str:
    """The one error line of stderr (asserts there is exactly one, in FILE:LINE:COL form)."""
    assert "Traceback" not in err and "internal error" not in err, err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert LINE.match(lines[0]), lines[0]
    return lines[0]


def write(tmp_path, name: str, data) -> str:
    path = tmp_path / name
    (path.write_bytes if isinstance(data, bytes) else path.write_text)(data)
    return str(path)


def check(capsys, argv, where: str, text: str, budget_s: float = 1.0):
    t0 = time.monotonic()
    code = main(argv)
    took = time.monotonic() - t0
    line = one_error(capsys.readouterr().err)
    assert code == 2, line
    assert where in line and text in line, line
    assert took < budget_s * (3 if os.environ.get("CI") else 1) + 1.0, took


@pytest.mark.parametrize("path", HOSTILE, ids=[os.path.basename(p) for p in HOSTILE])
def test_hostile_golden_missions_exit_2_from_sim(path, capsys, tmp_path):
    """`sim` refuses them the way `validate` does (tests/test_validate_bad_files.py), before any run."""
    with open(path, encoding="utf-8") as fh:
        line, col, text = re.match(r"# expect: (\d+):(\d+) (.*)", fh.readline()).groups()
    check(capsys, ["sim", path, "--out", str(tmp_path / "out")], f"{path}:{line}:{col}:", text.strip())
    assert not (tmp_path / "out" / "trace.mcap").exists()


def test_non_utf8_byte_is_reported_at_its_line(tmp_path, capsys):
    path = write(tmp_path, "m.yaml", b"blackboard:\n  a: 1\n  b: \"\xff\"\n" + MISSION.encode())
    check(capsys, ["validate", path], f"{path}:3:7:", "not UTF-8 text: byte 0xff")


def test_raw_control_byte_is_reported_at_its_line(tmp_path, capsys):
    path = write(tmp_path, "m.yaml", b"blackboard:\n  a: 1\n  b: x\x00y\n" + MISSION.encode())
    check(capsys, ["validate", path], f"{path}:3:7:", "not allowed (\\x00)")


def test_include_of_a_device_is_refused_at_the_include(tmp_path, capsys):
    path = write(tmp_path, "m.yaml", "include: /dev/zero\n" + MISSION)
    check(capsys, ["validate", path], f"{path}:1:10:", "included file '/dev/zero' is not a regular file")
    check(capsys, ["sim", path, "--out", str(tmp_path / "o")], f"{path}:1:10:", "not a regular file")


def test_include_of_a_fifo_does_not_hang(tmp_path, capsys):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    path = write(tmp_path, "m.yaml", f"include: {fifo}\n" + MISSION)
    check(capsys, ["validate", path], f"{path}:1:10:", "is not a regular file")
    check(capsys, ["validate", str(fifo)], f"{fifo}:1:1:", "not a regular file")


def test_nul_byte_in_include_name(tmp_path, capsys):
    path = write(tmp_path, "m.yaml", 'include: "a\\0b.yaml"\n' + MISSION)
    check(capsys, ["validate", path], f"{path}:1:10:", "control character (\\x00)")


def test_a_file_too_large_is_refused_without_reading_it_all(tmp_path, capsys):
    path = write(tmp_path, "m.yaml", "mission: " + "a" * 1_000_000 + "\n" + MISSION)
    check(capsys, ["validate", path], f"{path}:1:1:", f"larger than {MAX_FILE_BYTES // 1024} KiB")
    check(capsys, ["sim", path, "--out", str(tmp_path / "o")], f"{path}:1:1:", "larger than")


def test_reused_anchor_prints_one_line_and_no_library_warning(tmp_path):
    path = write(tmp_path, "m.yaml", "blackboard:\n  a: &x 1\n  b: &x 2\n" + MISSION)
    proc = subprocess.run([sys.executable, "-m", "executive.cli", "validate", path], cwd=REPO,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert one_error(proc.stderr) == f"{path}:3:6: anchor '&x' is defined twice (first at line 2)"
    assert "site-packages" not in proc.stderr


def test_alias_bomb_in_bounded_time_and_memory(capsys):
    bomb = os.path.join(HERE, "bad", "missions", "49_alias_bomb.yaml")
    tracemalloc.start()
    try:
        check(capsys, ["validate", bomb], f"{bomb}:7:", "alias bomb")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20


def test_deep_nesting_in_a_field_and_instructions(tmp_path, capsys):
    field = write(tmp_path, "f.yaml", "field:\n  obstacles: " + "[" * 1000 + "]" * 1000 + "\n")
    check(capsys, ["validate", field], f"{field}:2:", "nesting deeper than 50 levels")
    ins = write(tmp_path, "i.yaml", "parameters:\n  target: " + "{a: " * 1000 + "1" + "}" * 1000 + "\n")
    check(capsys, ["validate", ins], f"{ins}:2:", "nesting deeper than 50 levels")


def test_field_size_has_an_upper_bound(tmp_path, capsys):
    field = write(tmp_path, "f.yaml", "field:\n  size_tiles: [100000, 12]\n")
    check(capsys, ["validate", field], f"{field}:2:16:", "'size_tiles[0]' must be ≤ 50, got 100000")
    check(capsys, ["sim", os.path.join(REPO, "missions", "square.yaml"), "--field", field,
                   "--out", str(tmp_path / "o")], f"{field}:2:16:", "must be ≤ 50")


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf", "1e999"])
def test_non_finite_point_in_instructions(tmp_path, capsys, value):
    ins = write(tmp_path, "i.yaml", f"parameters:\n  target: [{value}, 9.5]\n")
    check(capsys, ["validate", ins], f"{ins}:2:", "finite")
    check(capsys, ["sim", os.path.join(REPO, "missions", "competition.yaml"), "--instructions", ins, "--no-link",
                   "--out", str(tmp_path / "o")], f"{ins}:2:", "finite")


@pytest.mark.parametrize("value", [".nan", "1e999"])
def test_non_finite_point_in_a_field(tmp_path, capsys, value):
    field = write(tmp_path, "f.yaml", f"field:\n  targets:\n    - {{center: [{value}, 9.5]}}\n")
    check(capsys, ["validate", field], f"{field}:3:", "must be a finite number")


def test_ports_refuse_integers_too_large_for_a_float():
    big = 10 ** 400
    for port, value in ((Port("x", "float"), big), (Port("p", "point"), [big, 1]), (Port("p", "point"), [1e999, 1]),
                        (Port("ps", "points"), [[1, 2], [big, 1]]), (Port("n", "int", max=10), big)):
        with pytest.raises(PortError, match="finite|too large"):
            port.coerce(value)


def test_set_option_with_a_hostile_value(capsys, tmp_path):
    code = main(["sim", os.path.join(REPO, "missions", "square.yaml"), "--set", "driver.slip_sigma=!!float abc",
                 "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and "internal error" not in err, err
    assert len(err.splitlines()) == 1 and "YAML tags are not supported" in err, err


def subtree_chain(n: int, uses: int) -> str:
    """Subtrees s1..s(n-1), each a sequence using the one before `uses` times."""
    body = "".join(f"  s{i}:\n    sequence:\n      children:\n" + f"        - subtree: s{i - 1}\n" * uses
                   for i in range(1, n))
    return f"subtrees:\n  s0:\n    success\n{body}root:\n  subtree: s{n - 1}\n"


def test_a_chain_of_subtrees_is_refused_past_the_depth_limit(tmp_path, capsys):
    path = write(tmp_path, "m.yaml", subtree_chain(600, 1))  # 37 KB: parsing it takes a second or two
    check(capsys, ["validate", path], f"{path}:", "the tree is deeper than 100 nodes", budget_s=5)
    check(capsys, ["sim", path, "--out", str(tmp_path / "o")], f"{path}:", "the tree is deeper than 100 nodes",
          budget_s=5)


def test_a_subtree_bomb_is_refused(tmp_path, capsys):
    """Each subtree uses the one before twice: 2^25 nodes from a 3 KB file."""
    path = write(tmp_path, "m.yaml", subtree_chain(25, 2))
    check(capsys, ["validate", path], f"{path}:", "the tree expands to more than 10000 nodes")


def test_includes_of_includes_are_bounded(tmp_path, capsys):
    """Each file includes the next twice (top-level and as a node): 2^40 loads."""
    for i in range(40):
        nxt = f"      - include: i{i + 1}.yaml\n" if i < 39 else ""
        write(tmp_path, f"i{i}.yaml", (f"include: i{i + 1}.yaml\n" if i < 39 else "")
              + f"mission: m{i}\nroot:\n  sequence:\n    children:\n      - success\n{nxt}")
    path = str(tmp_path / "i0.yaml")
    t0 = time.monotonic()
    assert main(["validate", path]) == 2
    assert time.monotonic() - t0 < 10
    err = capsys.readouterr().err
    assert "Traceback" not in err and all(LINE.match(line) for line in err.splitlines()), err
    assert "includes nested deeper than 16 files" in err or "more than 100 includes" in err, err


def test_field_numbers_too_large_for_a_float():
    from executive.yamlsrc import load_text
    from plugins.sim.field import _parse

    doc = load_text("field:\n  size_tiles: [1, 12]\n", "f.yaml")
    doc["field"]["size_tiles"][0] = 10 ** 400
    field, errors = _parse(doc, "f.yaml")
    assert field is None
    assert [str(e) for e in errors] == ["f.yaml:2:16: field: 'size_tiles[0]' must be a finite whole number, "
                                        "got an integer of 401 digits"]


def test_a_long_legal_list_is_read_in_time_linear_in_its_length(tmp_path, capsys, monkeypatch):
    """A 57 KB file of 19,000 values, under every limit, took ~35 minutes: the parse cache's
    copy.deepcopy of ruamel's containers is quadratic. Loaded twice (kind, then mission)."""
    import copy

    def quadratic(*args, **kwargs):
        raise AssertionError("copy.deepcopy on a parsed document")

    monkeypatch.setattr(copy, "deepcopy", quadratic)
    path = write(tmp_path, "long.yaml", "blackboard:\n  x: [" + ",".join(["12"] * 19000) + "]\n" + MISSION)
    t0 = time.process_time()
    assert main(["validate", path]) == 0
    assert time.process_time() - t0 < 30.0   # a guard against a hang, not a speed target (~3 s)
    assert capsys.readouterr().out.strip() == f"{path}: ok"


def test_the_parse_cache_hands_out_copies_with_their_places(tmp_path):
    from executive.yamlsrc import load_file, where_item, where_key, where_value

    path = write(tmp_path, "m.yaml", "blackboard:\n  pts: [[1, 2], [3, 4]]\n  n: {a: 1}\n" + MISSION)
    first, second = load_file(path), load_file(path)
    assert first == second and first is not second
    second["blackboard"]["pts"][0].append(9)   # a copy: what one caller changes, the next does not see
    assert load_file(path)["blackboard"]["pts"][0] == [1, 2]
    bb = load_file(path)["blackboard"]
    places = [where_value(bb, "pts", path), where_item(bb["pts"], 1, path), where_key(bb["n"], "a", path)]
    assert [(w.line, w.col) for w in places] == [(2, 8), (2, 17), (3, 7)]


def test_an_integer_read_from_a_file_is_a_plain_int(tmp_path):
    """The YAML library's ScalarInt carries its formatting: a field's start corner went into every
    sweep record as one (unpickled at ~50 us a trial in the main process)."""
    from executive.yamlsrc import load_file

    doc = load_file(write(tmp_path, "f.yaml", "start_corner: 0\n"))
    assert type(doc["start_corner"]) is not int   # what the parser gives for a 0
    assert type(Port("start_corner", "int").coerce(doc["start_corner"])) is int

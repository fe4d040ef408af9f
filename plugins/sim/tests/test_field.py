"""Field files: the shipped ones load, bad ones report every problem where it is."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

from executive.errors import SourceErrors
from executive.geometry import Pose, corner_transform
from plugins.sim.field import Box, Cylinder, check_field_file, draw_start_pose, load_field
from plugins.sim.tests.helpers import FIELDS

T = 30.48


def write(tmp_path, text: str) -> str:
    path = tmp_path / "field.yaml"
    path.write_text(text)
    return str(path)


def places(errors):
    return [(e.line, e.col) for e in errors]


def test_shipped_fields_are_valid():
    names = sorted(p.name for p in FIELDS.glob("*.yaml"))
    assert {"default.yaml", "corner1.yaml", "corner2.yaml", "corner3.yaml", "empty.yaml",
            "walled_target.yaml"} <= set(names)
    for name in names:
        assert check_field_file(str(FIELDS / name)) == [], name
    for k, name in enumerate(["default.yaml", "corner1.yaml", "corner2.yaml", "corner3.yaml"]):
        f = load_field(str(FIELDS / name))
        assert f.start_corner == k and f.size_tiles == (12, 12) and f.start_random
        # default.yaml: a third obstacle, on the competition's path (clear.yaml is the field without it)
        assert len(f.obstacles) == (3 if name == "default.yaml" else 2) and len(f.targets) == 1


def test_default_obstacles_keep_off_the_corner_tiles_and_the_corner_lines():
    f = load_field(str(FIELDS / "clear.yaml"))    # default.yaml less the cylinder on the competition's path
    centres = [(0.5 * T, 0.5 * T), (11.5 * T, 0.5 * T), (11.5 * T, 11.5 * T), (0.5 * T, 11.5 * T)]
    for ob in f.obstacles:
        x0, y0, x1, y1 = ob.extent_cm()
        radius = math.hypot(x1 - x0, y1 - y0) / 2
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        for i in range(4):
            for j in range(i + 1, 4):
                (ax, ay), (bx, by) = centres[i], centres[j]
                # distance from the obstacle centre to the line through two corner tile centres
                d = abs((bx - ax) * (ay - cy) - (ax - cx) * (by - ay)) / math.hypot(bx - ax, by - ay)
                assert d > radius + 25.0
        assert math.hypot(cx - 6 * T, cy - 6 * T) > 2 * T


def test_walled_target_is_enclosed():
    f = load_field(str(FIELDS / "walled_target.yaml"))
    (tx, ty), r = f.targets[0].center_cm, f.targets[0].radius_cm
    boxes = [ob for ob in f.obstacles if isinstance(ob, Box)]
    assert len(boxes) == 4
    # every ray from the target centre meets a box before 60 cm
    for a in np.radians(np.arange(0, 360, 5)):
        hit = False
        for d in np.arange(r, 60.0, 0.5):
            px, py = tx + d * math.sin(a), ty + d * math.cos(a)
            if any(b.extent_cm()[0] <= px <= b.extent_cm()[2] and b.extent_cm()[1] <= py <= b.extent_cm()[3]
                   for b in boxes):
                hit = True
                break
        assert hit


def test_values_in_tiles_and_centimetres(tmp_path):
    f = load_field(write(tmp_path, """
field:
  size_tiles: [8, 6]
  start_corner: 2
  start: {pose: [7.5, 5.5, 200]}
  obstacles:
    - box: {center: [4, 3], size_cm: [20, 10], angle_deg: 90}
    - cylinder: {center: [2, 2], radius_cm: 6}
  targets:
    - {center: [6, 1]}
"""))
    assert f.size_tiles == (8, 6) and f.width_cm == pytest.approx(8 * T) and f.height_cm == pytest.approx(6 * T)
    assert not f.start_random and f.start_pose_tiles == (7.5, 5.5, 200.0) and f.start_error_cm == 0.0
    box, cyl = f.obstacles
    assert box.center_cm == pytest.approx((4 * T, 3 * T))
    # turned 90° clockwise, the 20 cm side lies along y
    x0, y0, x1, y1 = box.extent_cm()
    assert (x1 - x0, y1 - y0) == (pytest.approx(10.0), pytest.approx(20.0))
    assert isinstance(cyl, Cylinder) and cyl.radius_cm == 6.0
    assert f.targets[0].radius_cm == 15.0 and f.targets[0].center_tiles == (6.0, 1.0)


def test_bad_field_reports_every_problem_where_it_is(tmp_path):
    path = write(tmp_path, """\
field:
  size_tiles: [12, 0]
  tile_cm: -3
  start_corner: 5
  strat: {}
  start: {random: true, pose: [1, 2, 3], eror_cm: 1}
  obstacles:
    - box: {center: [5, 4.5], size_cm: [20, -2]}
    - cylindr: {center: [8, 8], radius_cm: 6}
    - cylinder: {center: [8, 8], radius_cm: 0}
    - 5
  targets:
    - {radius_cm: 15}
    - {center: [1, 1], radius_cm: "a"}
""")
    errors = check_field_file(path)
    got = {(e.line, e.col): e.message for e in errors}
    assert places(errors) == [(2, 20), (3, 12), (4, 17), (5, 3), (6, 11), (6, 42), (8, 45), (9, 7),
                              (10, 45), (11, 7), (13, 7), (14, 35)]
    assert "'size_tiles[1]' must be > 0" in got[(2, 20)]
    assert "'tile_cm' must be > 0" in got[(3, 12)]
    assert "'start_corner' must be ≤ 3" in got[(4, 17)]
    assert "unknown parameter 'strat' (did you mean 'start'?)" in got[(5, 3)]
    assert "either 'random: true' or 'pose'" in got[(6, 11)]
    assert "did you mean 'error_cm'" in got[(6, 42)]
    assert "'size_cm[1]' must be > 0" in got[(8, 45)]
    assert "unknown obstacle 'cylindr' (did you mean 'cylinder'?)" in got[(9, 7)]
    assert "'radius_cm' must be > 0" in got[(10, 45)]
    assert "must be one of {box: ...} or {cylinder: ...}" in got[(11, 7)]
    assert "missing required parameter 'center'" in got[(13, 7)]
    assert "'radius_cm' must be a number" in got[(14, 35)]
    with pytest.raises(SourceErrors) as exc:
        load_field(path)
    assert [str(e) for e in exc.value.errors] == [str(e) for e in errors]
    assert str(exc.value).splitlines()[0].startswith(f"{path}:2:20: ")


def test_things_outside_the_field(tmp_path):
    errors = check_field_file(write(tmp_path, """\
field:
  size_tiles: [10, 10]
  start: {pose: [11, 2, 0]}
  obstacles:
    - cylinder: {center: [9.9, 5], radius_cm: 6}
    - box: {center: [12, 5], size_cm: [10, 10]}
    - box: {center: [5, 5], size_cm: [10, 10]}
  targets:
    - {center: [3, -1]}
"""))
    assert places(errors) == [(3, 17), (5, 7), (6, 21), (9, 16)]
    assert "outside the field (0..10 x 0..10 tiles)" in errors[0].message
    assert "reaches outside the field walls" in errors[1].message
    assert "'center' [12.0, 5.0] is outside the field" in errors[2].message
    assert "'center' [3.0, -1.0] is outside the field" in errors[3].message


def test_an_obstacle_in_the_start_tile(tmp_path):
    errors = check_field_file(write(tmp_path, """\
field:
  start_corner: 1
  obstacles:
    - cylinder: {center: [11.5, 0.5], radius_cm: 5}
    - cylinder: {center: [0.5, 0.5], radius_cm: 5}
"""))
    assert places(errors) == [(4, 7)]
    assert "overlaps the start corner tile of corner 1" in errors[0].message


def test_wrong_shapes_and_yaml_syntax(tmp_path):
    assert places(check_field_file(write(tmp_path, "field: [1, 2]\n"))) == [(1, 8)]
    assert "missing required parameter 'field'" in check_field_file(write(tmp_path, "{}\n"))[0].message
    errors = check_field_file(write(tmp_path, "field:\n  size_tiles: [12, 12.5]\n  start: {random: false}\n"))
    assert places(errors) == [(2, 20), (3, 19)]
    assert "whole number" in errors[0].message and "needs a 'pose" in errors[1].message
    errors = check_field_file(write(tmp_path, "field:\n  size_tiles: [12, 12\n"))
    assert len(errors) == 1 and errors[0].message.startswith("YAML syntax") and errors[0].line >= 2
    errors = check_field_file(str(tmp_path / "nope.yaml"))
    assert errors[0].message == "no such file"


@pytest.mark.parametrize("corner", [0, 1, 2, 3])
def test_random_start_lies_on_the_corner_tile_diagonal(tmp_path, corner):
    f = load_field(write(tmp_path, f"field:\n  start_corner: {corner}\n  start: {{random: true, error_cm: 0}}\n"))
    rng = np.random.default_rng(5)
    clearance = 12.5
    # back to corner-local coordinates with the inverse of corner_transform
    to_field = corner_transform(corner, f.size_tiles)
    origin = to_field(Pose(0.0, 0.0))
    ux, uy = to_field(Pose(1.0, 0.0)), to_field(Pose(0.0, 1.0))
    headings = []
    for _ in range(200):
        p = draw_start_pose(f, rng, clearance_cm=clearance)
        dx, dy = p.x_cm - origin.x_cm, p.y_cm - origin.y_cm
        lx = dx * (ux.x_cm - origin.x_cm) + dy * (ux.y_cm - origin.y_cm)
        ly = dx * (uy.x_cm - origin.x_cm) + dy * (uy.y_cm - origin.y_cm)
        assert lx == pytest.approx(ly, abs=1e-9)              # on the diagonal
        assert max(0.3 * T, clearance) - 1e-9 <= lx <= 0.7 * T + 1e-9
        headings.append(p.theta_deg)
    assert min(headings) < 30 and max(headings) > 330 and 0 <= min(headings) and max(headings) < 360


def test_start_error_is_gaussian_and_keeps_clear_of_the_walls(tmp_path):
    f = load_field(write(tmp_path, "field:\n  start: {random: true, error_cm: 2.0}\n"))
    rng = np.random.default_rng(9)
    poses = [draw_start_pose(f, rng, clearance_cm=12.5) for _ in range(400)]
    off = np.array([p.x_cm - p.y_cm for p in poses])       # x - y = ex - ey, σ = 2·√2 unless clamped
    assert 2.2 < off.std() < 3.4
    assert min(min(p.x_cm, p.y_cm) for p in poses) >= 12.5
    g = load_field(write(tmp_path, "field:\n  start: {pose: [2, 3, 90], error_cm: 0}\n"))
    assert draw_start_pose(g, rng) == Pose(2 * T, 3 * T, 90.0)


def test_a_field_file_is_parsed_once_while_it_does_not_change(tmp_path):
    # every run (every sweep trial) loads its field: a file already checked is not parsed again
    path = tmp_path / "f.yaml"
    path.write_text("field:\n  size_tiles: [8, 8]\n")
    first = load_field(str(path))
    assert load_field(str(path)) is first
    path.write_text("field:\n  size_tiles: [9, 8]\n")
    os.utime(path, ns=(1, 1))
    changed = load_field(str(path))
    assert changed is not first and changed.size_tiles == (9, 8)


def test_field_errors_come_out_in_the_engines_order(tmp_path):
    """The field loader sorts its problems with the engine's rule (executive.sorted_errors: file, line,
    column, each message once), not a copy of it: here the targets are checked after the size, but
    come first in the file."""
    from executive import sorted_errors
    path = write(tmp_path, "field:\n  targets:\n    - {center: [20, 1], radius_cm: -5}\n"
                           "  size_tiles: [0, 12]\n  start_corner: 9\n")
    errors = check_field_file(path)
    assert len(errors) >= 3
    assert errors == sorted_errors(errors)
    assert places(errors) == sorted(places(errors))
    assert places(errors)[0][0] == 3

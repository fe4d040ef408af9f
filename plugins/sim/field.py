"""Field files: the simulated playing field (walls, gridlines, obstacles, targets).

Format (positions in tiles, floats allowed; sizes in centimetres)::

    description: "optional free text"
    field:
      size_tiles: [12, 12]        # whole tiles [nx, ny]; default 12 x 12
      tile_cm: 30.48              # tile side T
      gridline_width_cm: 1.0      # gridlines at x = k*T, y = k*T, k = 1..N-1
      start_corner: 0             # 0 lower-left, 1 lower-right, 2 upper-right, 3 upper-left
      start: {random: true, error_cm: 2.0}
      # or  start: {pose: [x_tiles, y_tiles, theta_deg], error_cm: 0.0}
      obstacles:
        - box: {center: [5.5, 4.5], size_cm: [20, 20], angle_deg: 0}
        - cylinder: {center: [8, 8], radius_cm: 6}
      targets:
        - {center: [10.5, 10.5], radius_cm: 15}

Every key is optional except each obstacle's / target's `center` and a
cylinder's `radius_cm`. A box's `size_cm` is [along x, along y] before it is
turned by `angle_deg`, clockwise positive like headings (docs/conventions.md).

Start pose (`draw_start_pose`):
  * `random: true` (the default): the robot's axle centre is put on the start
    corner tile's diagonal, the one running from the field corner into the
    field, at a fraction s of the tile drawn uniformly from [s_lo, 0.7] where
    s_lo = max(0.3, clearance / T) keeps the robot's body clear of the two
    corner walls whatever its heading; the heading is uniform in [0, 360).
  * `pose: [x, y, theta]`: that pose (x, y in tiles, field frame; theta in
    degrees, the heading of docs/conventions.md).
  * In both cases a placement error is added: a Gaussian of σ = `error_cm`
    on each of x and y (default 2.0 cm with `random`, 0 with `pose`). A
    random start is then held `clearance` away from the corner walls.
  All draws come from the generator the caller passes (the run's seeded one).

`load_field(path)` checks the whole file and raises `SourceErrors` with every
problem found, each at FILE:LINE:COL of the offending key or value;
`check_field_file(path)` returns that list instead (for `istallion validate`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from executive import (TILE_CM, Pose, Setting, SourceError, SourceErrors, Where, check_mapping, corner_transform,
                       did_you_mean, file_identity, load_file, plain, sorted_errors, where_item, where_key, where_of,
                       where_value, wrap360)

# The diagonal fractions a random start is drawn between (of one tile).
START_DIAGONAL_LO = 0.3
START_DIAGONAL_HI = 0.7
DEFAULT_RANDOM_ERROR_CM = 2.0


@dataclass(frozen=True)
class Box:
    center_tiles: tuple[float, float]
    center_cm: tuple[float, float]
    size_cm: tuple[float, float]      # along x, along y before turning
    angle_deg: float = 0.0            # clockwise positive

    def corners_cm(self) -> list[tuple[float, float]]:
        """The four corners in the field frame, counter-clockwise."""
        hx, hy = self.size_cm[0] / 2.0, self.size_cm[1] / 2.0
        a = math.radians(self.angle_deg)
        c, s = math.cos(a), math.sin(a)
        cx, cy = self.center_cm
        # clockwise turn by a: (x, y) -> (x cos a + y sin a, -x sin a + y cos a)
        return [(cx + x * c + y * s, cy - x * s + y * c)
                for x, y in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))]

    def extent_cm(self) -> tuple[float, float, float, float]:
        xs, ys = zip(*self.corners_cm())
        return min(xs), min(ys), max(xs), max(ys)


@dataclass(frozen=True)
class Cylinder:
    center_tiles: tuple[float, float]
    center_cm: tuple[float, float]
    radius_cm: float

    def extent_cm(self) -> tuple[float, float, float, float]:
        (x, y), r = self.center_cm, self.radius_cm
        return x - r, y - r, x + r, y + r


@dataclass(frozen=True)
class Target:
    center_tiles: tuple[float, float]
    center_cm: tuple[float, float]
    radius_cm: float


@dataclass(frozen=True)
class Field:
    path: str
    size_tiles: tuple[int, int] = (12, 12)
    tile_cm: float = TILE_CM
    gridline_width_cm: float = 1.0
    start_corner: int = 0
    start_random: bool = True
    start_pose_tiles: tuple[float, float, float] | None = None  # x, y tiles; theta deg
    start_error_cm: float = DEFAULT_RANDOM_ERROR_CM
    obstacles: tuple = ()       # Box | Cylinder
    targets: tuple = ()         # Target
    description: str = ""
    launch_point_tiles: tuple[float, float] | None = None  # where the competition says to shoot from

    @property
    def width_cm(self) -> float:
        return self.size_tiles[0] * self.tile_cm

    @property
    def height_cm(self) -> float:
        return self.size_tiles[1] * self.tile_cm


def draw_start_pose(field: Field, rng, clearance_cm: float = 0.0) -> Pose:
    """The robot's true start pose, drawn with `rng` (a numpy Generator).

    `clearance_cm`: how far the axle centre must stay from the corner walls
    for the body to fit at any heading (its circumscribed radius plus a margin).
    """
    T = field.tile_cm
    if field.start_random:
        s_lo = min(max(START_DIAGONAL_LO, clearance_cm / T), START_DIAGONAL_HI)
        u = rng.uniform(s_lo, START_DIAGONAL_HI) * T
        heading = rng.uniform(0.0, 360.0)
        ex, ey = rng.normal(0.0, 1.0, 2) * field.start_error_cm
        # corner-local: the corner's walls are the x=0 and y=0 lines
        lx, ly = max(u + ex, clearance_cm), max(u + ey, clearance_cm)
        to_field = corner_transform(field.start_corner, field.size_tiles, T)
        p = to_field(Pose(lx, ly, 0.0))
        return Pose(float(p.x_cm), float(p.y_cm), wrap360(float(heading)))
    x_t, y_t, theta = field.start_pose_tiles
    ex, ey = rng.normal(0.0, 1.0, 2) * field.start_error_cm
    return Pose(float(x_t * T + ex), float(y_t * T + ey), wrap360(theta))


# --- loading and checking -------------------------------------------------

# The largest field (tiles on a side), tile and number of obstacles or targets a field
# file may give (docs/missions.md, "Limits"): the simulator's work grows with them.
MAX_SIZE_TILES = 50
MAX_TILE_CM = 1000.0
MAX_ITEMS = 100

TOP_SETTINGS = (
    Setting("field", "dict", description="the field (see plugins/sim/README.md)"),
    Setting("description", "str", "", description="free text"),
)

FIELD_SETTINGS = (
    Setting("size_tiles", "list", [12, 12], "tiles", "field size [nx, ny], whole tiles"),
    Setting("tile_cm", "float", TILE_CM, "cm", "tile side T", max=MAX_TILE_CM),
    Setting("gridline_width_cm", "float", 1.0, "cm", "width of the dark gridlines", min=0.0),
    Setting("start_corner", "int", 0, "", "0 lower-left, 1 lower-right, 2 upper-right, 3 upper-left",
            min=0, max=3),
    Setting("start", "dict", {}, "", "{random: true, error_cm} or {pose: [x, y, theta], error_cm}"),
    Setting("obstacles", "list", [], "", "list of {box: ...} / {cylinder: ...}"),
    Setting("targets", "list", [], "", "list of {center, radius_cm}"),
    Setting("launch_point", "point", None, "tiles", "the launch point the instructions give for this field"),
)

START_SETTINGS = (
    Setting("random", "bool", None, "", "random pose on the start corner tile's diagonal"),
    Setting("pose", "list", None, "tiles, tiles, deg", "[x, y, theta]: a given start pose"),
    Setting("error_cm", "float", None, "cm", "σ of the placement error on x and y "
            f"(default {DEFAULT_RANDOM_ERROR_CM} with random, 0 with pose)", min=0.0),
)

BOX_SETTINGS = (
    Setting("center", "point", unit="tiles", description="box centre"),
    Setting("size_cm", "list", unit="cm", description="[along x, along y]"),
    Setting("angle_deg", "float", 0.0, "deg", "turn, clockwise positive"),
)

CYLINDER_SETTINGS = (
    Setting("center", "point", unit="tiles", description="cylinder centre"),
    Setting("radius_cm", "float", unit="cm", description="radius"),
)

TARGET_SETTINGS = (
    Setting("center", "point", unit="tiles", description="target centre"),
    Setting("radius_cm", "float", 15.0, "cm", "a ball landing within this distance is a hit"),
)

OBSTACLE_KINDS = {"box": BOX_SETTINGS, "cylinder": CYLINDER_SETTINGS}

# Obstacles may touch the walls; this much overlap counts as touching.
_TOUCH_CM = 1e-6


class _Checker:
    """Collects every problem of one field file."""

    def __init__(self, path: str):
        self.path = path
        self.errors: list[SourceError] = []
        self.size: tuple[int, int] | None = (12, 12)   # the field's size in tiles, None when invalid

    def err(self, where: Where, message: str) -> None:
        self.errors.append(where.error(message))

    def mapping(self, node, settings, what: str, where: Where):
        checked = check_mapping(node, settings, self.path, what, where=where)
        self.errors.extend(checked.errors)
        return checked.values

    def positive(self, mapping, key: str, value, what: str) -> bool:
        if value is not None and value <= 0:
            self.err(where_value(mapping, key, self.path), f"{what}: '{key}' must be > 0, got {value}")
            return False
        return True

    def inside(self, node, key: str, what: str, point) -> bool:
        """A point in tiles strictly inside the field (when its size is known)."""
        size = self.size
        if size is None or point is None:
            return True
        x, y = point
        if not (0.0 < x < size[0] and 0.0 < y < size[1]):
            self.err(where_value(node, key, self.path),
                     f"{what}: '{key}' {list(point)} is outside the field (0..{size[0]} x 0..{size[1]} tiles)")
            return False
        return True

    def numbers(self, mapping, key: str, n: int, what: str, *, integer: bool = False,
                positive: bool = False, at_most: float | None = None):
        """A list of n numbers at mapping[key]; each bad item pointed at."""
        seq = mapping[key]
        values = plain(seq)
        kind = "whole numbers" if integer else "numbers"
        if not isinstance(values, list) or len(values) != n:
            self.err(where_value(mapping, key, self.path),
                     f"{what}: '{key}' must be a list of {n} {kind}, got {_show(values)}")
            return None
        ok = True
        for i, v in enumerate(values):
            bad = (isinstance(v, bool) or not isinstance(v, (int, float))
                   or not math.isfinite(_as_float(v)) or (integer and not float(v).is_integer()))
            if bad:
                self.err(where_item(seq, i, self.path),
                         f"{what}: '{key}[{i}]' must be a finite {'whole ' if integer else ''}number, got {_show(v)}")
                ok = False
            elif positive and v <= 0:
                self.err(where_item(seq, i, self.path), f"{what}: '{key}[{i}]' must be > 0, got {v}")
                ok = False
            elif at_most is not None and v > at_most:
                self.err(where_item(seq, i, self.path), f"{what}: '{key}[{i}]' must be ≤ {at_most}, got {v}")
                ok = False
        if not ok:
            return None
        return tuple(int(v) for v in values) if integer else tuple(float(v) for v in values)


def _as_float(value) -> float:
    """float(value), infinite where it is too large for a float."""
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _show(value) -> str:
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10 ** 20:
        return f"an integer of {len(str(abs(value)))} digits"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    return repr(value)


def _parse(doc, path: str) -> tuple[Field | None, list[SourceError]]:
    ck = _Checker(path)
    top = ck.mapping(doc, TOP_SETTINGS, "field file", where_of(doc, path))
    if "field" not in top:          # not a mapping, or no usable 'field:' (reported)
        return None, sorted_errors(ck.errors)
    fnode = doc["field"]
    f = ck.mapping(fnode, FIELD_SETTINGS, "field", where_value(doc, "field", path))
    tile, width = _grid(ck, fnode, f)
    corner = f.get("start_corner", 0)
    start_random, start_pose, start_error = _start(ck, fnode, f)
    obstacles = _obstacles(ck, fnode, f, tile, corner, start_random)
    targets = _targets(ck, fnode, f, tile)
    launch = f.get("launch_point")
    if launch is not None and not ck.inside(fnode, "launch_point", "field", launch):
        launch = None

    if ck.errors:
        return None, sorted_errors(ck.errors)
    return Field(path=path, launch_point_tiles=launch, size_tiles=ck.size, tile_cm=tile, gridline_width_cm=width,
                 start_corner=corner, start_random=start_random,
                 start_pose_tiles=None if start_random else start_pose,
                 start_error_cm=start_error, obstacles=tuple(obstacles), targets=tuple(targets),
                 description=top.get("description", "")), []


def _grid(ck: _Checker, fnode, f: dict) -> tuple[float | None, float]:
    """The field's size (into ck.size), tile side and gridline width."""
    if "size_tiles" in fnode and "size_tiles" in f:
        ck.size = ck.numbers(fnode, "size_tiles", 2, "field", integer=True, positive=True, at_most=MAX_SIZE_TILES)
    tile = f.get("tile_cm", TILE_CM)
    if "tile_cm" in fnode and "tile_cm" in f and not ck.positive(fnode, "tile_cm", tile, "field"):
        tile = None
    width = f.get("gridline_width_cm", 1.0)
    if tile and "gridline_width_cm" in f and width >= tile:
        ck.err(where_value(fnode, "gridline_width_cm", ck.path),
               f"field: 'gridline_width_cm' must be smaller than the tile ({tile} cm), got {width}")
    return tile, width


def _start(ck: _Checker, fnode, f: dict) -> tuple[bool, tuple | None, float]:
    """field.start: (random, pose in tiles or None, placement error cm)."""
    start_random, start_pose, start_error = True, None, DEFAULT_RANDOM_ERROR_CM
    snode = fnode.get("start") if "start" in f else None
    if snode is None:
        return start_random, start_pose, start_error
    path = ck.path
    s = ck.mapping(snode, START_SETTINGS, "field.start", where_value(fnode, "start", path))
    if "pose" in snode and "pose" in s:
        start_pose = ck.numbers(snode, "pose", 3, "field.start")
        if start_pose is not None:
            ck.inside(snode, "pose", "field.start", start_pose[:2])
    if s.get("random") is True and "pose" in snode:
        ck.err(where_key(snode, "random", path),
               "field.start: give either 'random: true' or 'pose', not both")
    elif s.get("random") is False and "pose" not in snode:
        ck.err(where_value(snode, "random", path),
               "field.start: 'random: false' needs a 'pose: [x, y, theta]'")
    start_random = "pose" not in snode
    default_error = DEFAULT_RANDOM_ERROR_CM if start_random else 0.0
    start_error = s.get("error_cm") if s.get("error_cm") is not None else default_error
    return start_random, start_pose, start_error


def _too_many(ck: _Checker, fnode, key: str, items) -> bool:
    if items is not None and len(items) > MAX_ITEMS:
        ck.err(where_value(fnode, key, ck.path), f"field: at most {MAX_ITEMS} {key}, got {len(items)}")
        return True
    return False


def _obstacles(ck: _Checker, fnode, f: dict, tile, corner: int, start_random: bool) -> list:
    onode = fnode.get("obstacles") if "obstacles" in f else None
    if _too_many(ck, fnode, "obstacles", onode):
        return []
    obstacles = []
    for i, item in enumerate(onode or []):
        ob = _obstacle(ck, onode, i, item, tile, corner, start_random)
        if ob is not None:
            obstacles.append(ob)
    return obstacles


def _obstacle(ck: _Checker, onode, i: int, item, tile, corner: int, start_random: bool):
    """One field.obstacles item: a Box or Cylinder, or None (its problems reported)."""
    path = ck.path
    what = f"field.obstacles[{i}]"
    if not isinstance(item, dict) or len(item) != 1:
        ck.err(where_item(onode, i, path),
               f"{what}: must be one of {{box: ...}} or {{cylinder: ...}}, got {_show(plain(item))}")
        return None
    kind = next(iter(item))
    if kind not in OBSTACLE_KINDS:
        ck.err(where_key(item, kind, path), f"{what}: unknown obstacle '{kind}'"
               f"{did_you_mean(str(kind), OBSTACLE_KINDS)} (known: box, cylinder)")
        return None
    body = item[kind]
    before = len(ck.errors)
    v = ck.mapping(body, OBSTACLE_KINDS[kind], f"{what}.{kind}", where_value(item, kind, path))
    if len(ck.errors) > before or not isinstance(body, dict):
        return None
    center = v["center"]
    if kind == "box":
        dims = ck.numbers(body, "size_cm", 2, f"{what}.box", positive=True)
    else:
        dims = v["radius_cm"] if ck.positive(body, "radius_cm", v["radius_cm"], f"{what}.cylinder") else None
    if not ck.inside(body, "center", f"{what}.{kind}", center) or dims is None or tile is None:
        return None
    ccm = (center[0] * tile, center[1] * tile)
    ob = Box(center, ccm, dims, v["angle_deg"]) if kind == "box" else Cylinder(center, ccm, dims)
    size = ck.size
    if size is None:
        return ob
    where_kind = where_key(item, kind, path)
    x0, y0, x1, y1 = ob.extent_cm()
    if (x0 < -_TOUCH_CM or y0 < -_TOUCH_CM or x1 > size[0] * tile + _TOUCH_CM
            or y1 > size[1] * tile + _TOUCH_CM):
        ck.err(where_kind, f"{what}: the {kind} reaches outside the field walls")
        return None
    if start_random and _overlaps_start_tile(ob, corner, size, tile):
        ck.err(where_kind, f"{what}: the {kind} overlaps the start corner tile of corner "
               f"{corner}, where the robot is placed")
        return None
    return ob


def _targets(ck: _Checker, fnode, f: dict, tile) -> list[Target]:
    tnode = fnode.get("targets") if "targets" in f else None
    if _too_many(ck, fnode, "targets", tnode):
        return []
    targets = []
    for i, item in enumerate(tnode or []):
        what = f"field.targets[{i}]"
        before = len(ck.errors)
        v = ck.mapping(item, TARGET_SETTINGS, what, where_item(tnode, i, ck.path))
        if len(ck.errors) > before:
            continue
        if not ck.positive(item, "radius_cm", v["radius_cm"], what):
            continue
        if not ck.inside(item, "center", what, v["center"]) or tile is None:
            continue
        c = v["center"]
        targets.append(Target(c, (c[0] * tile, c[1] * tile), v["radius_cm"]))
    return targets


def _overlaps_start_tile(ob, corner: int, size, tile: float) -> bool:
    """Whether the obstacle's bounding box enters the start corner's tile."""
    to_field = corner_transform(corner, size, tile)
    a, b = to_field(Pose(0.0, 0.0)), to_field(Pose(tile, tile))
    tx0, tx1 = sorted((a.x_cm, b.x_cm))
    ty0, ty1 = sorted((a.y_cm, b.y_cm))
    x0, y0, x1, y1 = ob.extent_cm()
    return x0 < tx1 and x1 > tx0 and y0 < ty1 and y1 > ty0


def check_field_file(path: str) -> list[SourceError]:
    """Every problem of a field file (empty when it is valid)."""
    try:
        doc = load_file(path)
    except SourceError as exc:
        return [exc]
    return _parse(doc, path)[1]


_LOADED: dict[str, tuple] = {}   # path -> (the file's identity, its Field): the last few fields loaded
_LOADED_SIZE = 8


def load_field(path: str) -> Field:
    """The field of a file; SourceErrors with every problem when it is not valid.
    Every run loads its field: one loaded before from the same, unchanged file is
    handed out again (a Field is immutable)."""
    ident = file_identity(path)
    known = _LOADED.get(path)
    if ident is not None and known is not None and known[0] == ident:
        return known[1]
    field = _load_field(path)
    if ident is not None:
        while len(_LOADED) >= _LOADED_SIZE:
            _LOADED.pop(next(iter(_LOADED)))
        _LOADED[path] = (ident, field)
    return field


def _load_field(path: str) -> Field:
    try:
        doc = load_file(path)
    except SourceError as exc:
        raise SourceErrors([exc]) from None
    field, errors = _parse(doc, path)
    if errors:
        raise SourceErrors(errors)
    return field

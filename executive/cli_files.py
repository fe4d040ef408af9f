"""`istallion validate`, `show` and `plugins`: the commands about files and plugins.

`validate` tells each file's kind from its top-level keys (or `--kind`) and
checks it as that kind. With `--robot`, `--field` or `--instructions` it checks
each mission with them as `sim` does before it starts: `load_run_files` and
`check_combination`, which `sim` and `run` call too.
"""
from __future__ import annotations

import difflib
import json
import os
import sys
from dataclasses import dataclass

from .config import TOP_KEYS as ROBOT_KEYS, RobotConfig, load_robot_config
from .entries import FIELD_SIZE_KEY, parse_field_size
from .errors import EXIT_BAD_INPUT, EXIT_OK, IStallionError, OutputError, SourceError, SourceErrors, sorted_errors
from .faults import check_nodes, load_faults
from .includes import REPO, SHIPPED, resolve_include, shipped
from .instructions import ITEMS_KEY, TOP_KEYS as INSTRUCTION_KEYS, Instructions, load_instructions
from .mission import TOP_KEYS as MISSION_KEYS, Mission, load_mission
from .ports import PortError, Ref
from .roles import SimulatedDriver
from .substitute import apply_rules, load_rules
from .yamlsrc import Where, load_file, read_text, where_key

DEFAULT_ROBOT = os.path.join("missions", "robots", "sim.yaml")
SHARED_KEYS = ("description", "include")  # top-level keys every kind may have
QGC_WPL = ("a QGC WPL waypoint file, for a ground station such as MAVProxy ('wp load', with "
           "'istallion sim --link'); istallion's own instructions are YAML with 'parameters' and 'items'")


def default_robot() -> str:
    """The robot config `sim` uses without --robot: missions/robots/sim.yaml, here or in the checkout."""
    return DEFAULT_ROBOT if os.path.exists(DEFAULT_ROBOT) else os.path.join(REPO, DEFAULT_ROBOT)


# -- what a file is ------------------------------------------------------------------

@dataclass(frozen=True)
class FileKind:
    """A kind of file `validate` knows: its top-level keys, the keys that belong
    under its one top key (a plugin's kind written without it), what marks it."""

    name: str
    top: tuple
    noun: str          # "robot config", for lists of kinds
    called: str        # "a robot config", for "this is ..."
    marks: str         # the key(s) that say a file is of this kind
    inner: tuple = ()

    @property
    def short(self) -> str:
        return self.noun if self.noun.endswith("s") else f"a {self.noun}"


def file_kinds(registry) -> dict[str, FileKind]:
    """Every kind of file, the engine's own first, then those the plugins register."""
    kinds = {"mission": FileKind("mission", MISSION_KEYS, "mission", "a mission file", "root"),
             "robot": FileKind("robot", ROBOT_KEYS, "robot config", "a robot config", "modules"),
             "instructions": FileKind("instructions", INSTRUCTION_KEYS, "instructions", "an instructions file",
                                      "parameters, items"),
             "substitutions": FileKind("substitutions", ("substitutions", "description"), "substitution rules",
                                       "a substitution rules file", "substitutions"),
             "faults": FileKind("faults", ("faults", "description"), "faults", "a faults file", "faults")}
    for k in registry.config_kinds.values():
        kinds[k.name] = FileKind(k.name, (k.top_key, "description"), k.name, f"a {k.name} file", k.top_key,
                                 tuple(k.keys))
    return kinds


def _read(path: str):
    """The parsed file (SourceError when it cannot be); a ground station's QGC WPL
    waypoint file is named instead of failing as YAML."""
    if read_text(path).startswith("QGC WPL"):
        raise SourceError(path, 1, 1, QGC_WPL)
    return load_file(path)


def _scores(doc: dict, kinds: dict, fuzzy: bool) -> dict[str, int]:
    """How strongly the top-level keys say each kind: its own key 3, a key that belongs
    under its top key 2, a close misspelling of its key 1 (`fuzzy` only)."""
    scores = dict.fromkeys(kinds, 0)
    for key in map(str, doc):
        if key in SHARED_KEYS:
            continue
        exact = [n for n, k in kinds.items() if key in k.top]
        inner = [n for n, k in kinds.items() if key in k.inner]
        for n in exact:
            scores[n] += 3
        for n in inner:
            scores[n] += 2
        if fuzzy and not exact and not inner:
            near = {n: max((difflib.SequenceMatcher(None, key, t).ratio() for t in k.top
                            if t not in SHARED_KEYS), default=0.0) for n, k in kinds.items()}
            best = max(near, key=near.get)
            if near[best] >= 0.75:
                scores[best] += 1
    return scores


def _kind_of_doc(doc, path: str, registry, fuzzy: bool = True, _depth: int = 0) -> str | None:
    if not isinstance(doc, dict):
        return None
    scores = _scores(doc, file_kinds(registry), fuzzy)
    best = max(scores, key=scores.get)  # a tie goes to the first: mission, robot, instructions, plugins'
    if scores[best]:
        return best
    inc = doc.get("include")
    if isinstance(inc, str) and _depth < 8:  # only `include:` (and a description): what it includes says
        target, error = _include_target(inc, path)
        if error is None:
            try:
                return _kind_of_doc(_read(target), target, registry, fuzzy, _depth + 1)
            except SourceError:
                return None
    return None


def _include_target(inc: str, path: str):
    folders = tuple(f for what in SHIPPED for f in shipped(what))
    return resolve_include(inc, Where(path), (os.path.realpath(path),), search=folders)


def kind_of(path: str, registry) -> str | None:
    """What a file is, from its top-level keys (a close misspelling of one counts);
    None when they do not say. Raises SourceError when it cannot be read."""
    return _kind_of_doc(_read(path), path, registry)


def _unclear(doc, path: str, registry) -> SourceError:
    """The one error for a file whose kind cannot be told."""
    kinds = list(file_kinds(registry).values())
    nouns = [k.noun for k in kinds]
    either = "a " + ", ".join(nouns[:-1]) + f" or {nouns[-1]} file is a YAML mapping"
    if doc is None:
        return Where(path).error(f"the file is empty ({either})")
    if isinstance(doc, str):
        plural = [n if n.endswith("s") else n + "s" for n in nouns]
        return Where(path).error(f"plain text, not a YAML mapping: istallion validate checks "
                                 f"{', '.join(plural[:-1])} and {plural[-1]}")
    if not isinstance(doc, dict):
        what = "a list" if isinstance(doc, list) else f"a single {type(doc).__name__} value"
        return Where(path).error(f"the top level is {what}, not a mapping ({either})")
    if isinstance(doc.get("include"), str):
        _, error = _include_target(doc["include"], path)
        if error is not None:
            return error
    marks = [f"{k.short} ({k.marks})" for k in kinds]
    w = where_key(doc, next(iter(doc)), path) if doc else Where(path)
    return w.error(f"cannot tell what kind of file this is: no top-level key of {', '.join(marks[:-1])} "
                   f"or {marks[-1]}; give --kind")


def _unwrapped(doc, path: str, kind) -> SourceError | None:
    """A plugin's kind of file written without its top key (a field without `field:`)."""
    if not isinstance(doc, dict) or kind.top_key in doc:
        return None
    inner = [str(k) for k in doc if k in kind.keys]
    if not inner:
        return None
    return where_key(doc, inner[0], path).error(
        f"{kind.name} file: {', '.join(inner)} go under a top-level '{kind.top_key}:' key "
        f"(write '{kind.top_key}:' first and indent them)")


def _load_kind(path: str, doc, kind: str, registry):
    """Check (and load) a file as `kind`: the loaded object; raises SourceErrors."""
    if kind == "mission":
        return load_mission(path, registry)
    if kind == "robot":
        return load_robot_config(path, registry)
    if kind == "instructions":
        return load_instructions(path)
    if kind == "substitutions":
        return load_rules(path, registry)
    if kind == "faults":
        return load_faults(path)
    if kind not in registry.config_kinds:
        raise IStallionError(f"no installed plugin checks {kind} files")
    ck = registry.config_kinds[kind]
    errors = [e for e in [_unwrapped(doc, path, ck)] if e] or list(ck.check(path))
    if errors:
        raise SourceErrors(errors)
    return path


def check_file(path: str, registry, kind: str | None = None) -> list[SourceError]:
    """Every problem of one file, checked as `kind` (default: the kind its keys say)."""
    try:
        doc = _read(path)
        kind = kind or _kind_of_doc(doc, path, registry)
        if kind is None:
            return [_unclear(doc, path, registry)]
        _load_kind(path, doc, kind, registry)
    except SourceErrors as exc:
        return exc.errors
    except SourceError as exc:
        return [exc]
    return []


def load_as(path: str, kind: str, given_as: str, registry):
    """A file given for an option, checked and loaded as that kind; a file whose own
    keys say it is another kind is one line (`given_as`: '--field', 'the mission')."""
    try:
        doc = _read(path)
    except SourceError as exc:
        raise SourceErrors([exc]) from None
    found = _kind_of_doc(doc, path, registry, fuzzy=False)
    if found is not None and found != kind:
        kinds = file_kinds(registry)
        wanted = kinds[kind].called if kind in kinds else f"a {kind} file"
        raise SourceErrors([Where(path).error(f"this is {kinds[found].called}, not {wanted} "
                                              f"(given as {given_as})")])
    return _load_kind(path, doc, kind, registry)


# -- the files of a run, together ------------------------------------------------------

@dataclass
class RunFiles:
    """The files one run uses, each checked as its kind."""

    mission: Mission
    config: RobotConfig
    instructions: Instructions | None = None
    field: str | None = None  # the field file's path
    faults: list | None = None  # the faults file's faults (executive/faults.py)


def load_run_files(mission: str, robot: str, registry, *, instructions: str | None = None,
                   field: str | None = None, substitute: str | None = None, faults: str | None = None) -> RunFiles:
    """Load a run's files, each as its kind, the substitution rules applied to the mission;
    raises SourceErrors with every problem of all of them."""
    errors, loaded = [], {}
    for key, path, kind, given_as in (("mission", mission, "mission", "the mission"),
                                      ("config", robot, "robot", "--robot"),
                                      ("field", field, "field", "--field"),
                                      ("instructions", instructions, "instructions", "--instructions"),
                                      ("rules", substitute, "substitutions", "--substitute"),
                                      ("faults", faults, "faults", "--faults")):
        if path is None:
            loaded[key] = None
            continue
        try:
            loaded[key] = load_as(path, kind, given_as, registry)
        except SourceErrors as exc:
            errors.extend(exc.errors)
    rules = loaded.pop("rules", None)
    if rules is not None and loaded.get("mission") is not None:
        try:
            loaded["mission"] = apply_rules(loaded["mission"], rules, registry, substitute)
        except SourceErrors as exc:
            errors.extend(exc.errors)
    if loaded.get("faults") and loaded.get("mission") is not None:
        try:
            check_nodes(loaded["faults"], loaded["mission"].node_names(), faults,
                        has_link=loaded.get("config") is None or "link" in loaded["config"].modules)
        except SourceErrors as exc:
            errors.extend(exc.errors)
    if errors:
        raise SourceErrors(errors)
    return RunFiles(**loaded)


def simulator_class(registry) -> type:
    """The simulated driver that plays the world for a hardware config (--fake-sysfs, --field)."""
    sims = {n: c for n, c in registry.modules["driver"].items() if issubclass(c, SimulatedDriver)}
    if not sims:
        raise IStallionError("a simulated world needs a simulator driver plugin (none is installed)")
    return sims["sim"] if "sim" in sims else sims[sorted(sims)[0]]


def check_combination(mission, config, *, instructions=None, world=None, world_label: str = "") -> dict:
    """What `sim` and `run` check before anything starts (and `validate` with
    --robot/--field/--instructions): the modules the mission needs, the
    instructions against the mission's keys and against the ports that read
    them, and every point against the field size, with the values the run
    would start with (the mission's, then the world's, then the instructions').

    `world`: (simulated driver class, settings) whose map hints are the world's
    values, labelled `world_label` in messages. Returns the instructions'
    blackboard values; raises SourceErrors with every problem.
    """
    errors = _missing_modules(mission, config)
    values, source = dict(mission.blackboard), {}  # source: key -> "from FILE" when not the mission's
    hints = _world_hints(world) if world is not None else {}
    for key, value in hints.items():
        if key in values:
            values[key], source[key] = value, f"from {world_label}"
    given: dict = {}
    if instructions is not None:
        given, problems = instructions.check(mission)
        errors += problems + _against_world(instructions, given, hints, world_label)
        for key, value in given.items():
            values[key], source[key] = value, f"from {instructions.path}"
    errors += _refs_fit(mission, values, source, instructions, given)
    errors += _points_inside(mission, values, source, instructions, given)
    errors += _items_inside(instructions, values, source)
    if errors:
        raise SourceErrors(sorted_errors(errors))
    return given


# what a simulated world is, not what a mission chooses: instructions that say otherwise are for another field
WORLD_FACTS = (FIELD_SIZE_KEY, "start_corner")


def _against_world(instructions, given: dict, hints: dict, world_label: str) -> list[SourceError]:
    """Instructions whose field size or start corner is not the simulated world's: the run would
    localize and plan on a field that is not there (the instructions' value would win)."""
    out = []
    for key in WORLD_FACTS:
        value = _as_a_field_has_it(key, given[key]) if key in given else None
        world = _as_a_field_has_it(key, hints.get(key))
        # a value no field could have is reported as that, where the mission reads it
        if value is not None and world is not None and value != world:
            out.append(instructions.wheres[key].error(
                f"'{key}' = {_show(value)} is not the simulated world's {_show(world)} "
                f"(from {world_label}): these instructions are for another field"))
    return out


def _as_a_field_has_it(key: str, value):
    """A field size as whole tiles ([12, 12] for [12.0, 12]) or a start corner 0..3; None when no
    field could have the value."""
    if key == FIELD_SIZE_KEY:
        try:
            return list(parse_field_size(value))
        except ValueError:
            return None
    return value if value in (0, 1, 2, 3) and not isinstance(value, bool) else None


def _missing_modules(mission, config) -> list[SourceError]:
    by_node: dict = {}
    for role in sorted(mission.requires):
        if role not in config.modules:
            w, type_ = mission.requires_at.get(role, (Where(mission.path), f"mission '{mission.name}'"))
            by_node.setdefault((w, type_), []).append(role)
    out = []
    for (w, type_), roles in by_node.items():
        what = (f"the '{roles[0]}' module, which the robot config '{config.name}' lacks" if len(roles) == 1
                else f"modules the robot config '{config.name}' lacks: {', '.join(roles)}")
        out.append(w.error(f"{type_} needs {what}"))
    return out


def _world_hints(world) -> dict:
    cls, settings = world
    try:
        return cls(**settings).map_hints()
    except (ValueError, OSError) as exc:  # a setting the driver refuses, a file it cannot read
        raise IStallionError(f"the '{cls.NAME}' driver cannot tell its world: {exc}") from None


def _refs_fit(mission, values, source, instructions, given) -> list[SourceError]:
    """Each `${key}` port takes the value the run starts with (checked at load for the mission's own)."""
    out = []
    for w, port, ref, type_ in mission.refs:
        value = values.get(ref.key)
        if ref.key not in source or value is None:
            continue
        try:
            port.coerce(value)
        except PortError as exc:
            if ref.key in given:
                out.append(instructions.wheres[ref.key].error(
                    f"'{ref.key}' = {_show(value)} does not fit {type_} '{port.name}' at {_at(w)}: {exc}"))
            else:
                out.append(w.error(f"{type_}: '{port.name}' refers to '{ref.key}', whose value "
                                   f"{source[ref.key]} does not fit: {exc}"))
    return out


def _points_inside(mission, values, source, instructions, given) -> list[SourceError]:
    """Points with a field bound lie inside the field the run starts with."""
    out = []
    for w, port, value, type_ in mission.bounded:
        key = value.key if isinstance(value, Ref) else None
        if port.within not in source and key not in source:
            continue  # the mission's own values: checked when it was loaded
        try:
            point = port.coerce(values.get(key) if key else value)
        except PortError:
            continue  # does not fit its port: reported by _refs_fit
        off = _off_field(point if port.type == "points" else [point], values.get(port.within))
        if off is None:
            continue
        k, (x, y) = off
        name = key if key in given else port.name
        name += f"[{k}]" if port.type == "points" else ""
        field = _field_text(values[port.within], port.within, source)
        if key in given:
            out.append(instructions.wheres[key].error(f"'{name}' [{x:g}, {y:g}] is outside {field} "
                                                      f"for {type_} '{port.name}' at {_at(w)}"))
        else:
            out.append(w.error(f"{type_}: '{name}' [{x:g}, {y:g}] is outside {field}"))
    return out


def _items_inside(instructions, values, source) -> list[SourceError]:
    """The instructions' waypoints lie inside the field the run starts with."""
    if instructions is None or not instructions.items or ITEMS_KEY not in values:
        return []
    out = []
    for item, w in zip(instructions.items, instructions.item_wheres):
        if item["kind"] == "waypoint" and _off_field([item["point"]], values.get(FIELD_SIZE_KEY)) is not None:
            x, y = item["point"]
            out.append(w.error(f"waypoint [{x:g}, {y:g}] is outside "
                               f"{_field_text(values[FIELD_SIZE_KEY], FIELD_SIZE_KEY, source)}"))
    return out


def _off_field(points, bound):
    """(index, point) of the first point outside a field of `bound` [nx, ny] tiles, or None."""
    if not (isinstance(bound, (list, tuple)) and len(bound) == 2
            and all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in bound)):
        return None
    for k, (x, y) in enumerate(points):
        if not (0.0 <= x <= bound[0] and 0.0 <= y <= bound[1]):
            return k, (x, y)
    return None


def _field_text(bound, key: str, source: dict) -> str:
    where = f", {source[key]}" if key in source else ""
    return f"the {bound[0]:g} x {bound[1]:g} tile field ('{key}'{where})"


def _show(value) -> str:
    return repr(value) if isinstance(value, str) else json.dumps(value)


def _at(w: Where) -> str:
    return f"{w.path}:{w.line}:{w.col}"


def validation_world(config, field: str | None, registry):
    """(world, label) for check_combination in `validate`: the config's simulated
    driver, on --field when given (a hardware config's world is the simulator's)."""
    driver = config.modules["driver"]
    if issubclass(driver.cls, SimulatedDriver):
        cls, settings = driver.cls, dict(driver.settings)
    elif field is not None:
        cls, settings = simulator_class(registry), {}
    else:
        return None, ""
    if field is not None:
        if "field" not in {p.name for p in cls.SETTINGS}:
            raise IStallionError(f"--field: the '{cls.NAME}' driver has no 'field' setting")
        settings["field"] = field
    return (cls, settings), world_label(cls, settings)


def world_label(cls, settings: dict) -> str:
    """How messages name where the world's values come from: its field file, else the driver."""
    field = settings.get("field")
    return field if isinstance(field, str) else f"the '{cls.NAME}' driver"


# -- the command -------------------------------------------------------------------------

def validate_options(v, registry) -> None:
    """`istallion validate`'s arguments."""
    v.add_argument("files", nargs="+", metavar="FILE")
    v.add_argument("-q", "--quiet", action="store_true", help="print only problems")
    v.add_argument("--kind", choices=list(file_kinds(registry)),
                   help="check every FILE as this kind (default: the kind its top-level keys say)")
    v.add_argument("--robot", help="check each FILE, a mission, with this robot config as sim would "
                                   f"before it starts (default {DEFAULT_ROBOT} with --field or --instructions)")
    v.add_argument("--field", help="... on this simulator field")
    v.add_argument("--instructions", help="... with these instructions (parameters, items)")
    v.add_argument("--substitute", metavar="RULES", help="... with these substitution rules applied")
    v.add_argument("--faults", metavar="FAULTS", help="... with these faults (a node they start at must exist)")


def cmd_validate(args, registry) -> int:
    if args.robot or args.field or args.instructions or args.substitute or args.faults:
        return _validate_runs(args, registry)
    bad = sum(_report(path, check_file(path, registry, args.kind), args.quiet) for path in args.files)
    return EXIT_BAD_INPUT if bad else EXIT_OK


def _report(path: str, errors, quiet: bool, seen: set | None = None) -> bool:
    """Print a file's errors (each once when `seen` collects them across files), or `ok`;
    True when it had errors."""
    for e in errors:
        if seen is None or str(e) not in seen:
            if seen is not None:
                seen.add(str(e))
            print(e, file=sys.stderr)
    if not errors and not quiet:
        print(f"{path}: ok")
    return bool(errors)


def _validate_runs(args, registry) -> int:
    """Each FILE is a mission, checked with the robot, field and instructions given."""
    if args.kind not in (None, "mission"):
        raise IStallionError(f"--kind {args.kind}: --robot, --field, --instructions, --substitute and "
                             "--faults check missions")
    robot = args.robot or default_robot()
    bad, seen = 0, set()
    for path in args.files:
        try:
            files = load_run_files(path, robot, registry, instructions=args.instructions, field=args.field,
                                   substitute=args.substitute, faults=args.faults)
            world, label = validation_world(files.config, args.field, registry)
            check_combination(files.mission, files.config, instructions=files.instructions, world=world,
                              world_label=label)
            errors = []
        except SourceErrors as exc:
            errors = exc.errors
        bad += _report(path, errors, args.quiet, seen)  # a robot, field or instructions problem once
    return EXIT_BAD_INPUT if bad else EXIT_OK


def cmd_show(args, registry) -> int:
    """The tree with each node's type and parameters: text, Graphviz source, or a picture."""
    from .treeview import ascii_lines, dot_graph, mission_lines

    if args.tick is not None and args.trace is None:
        raise IStallionError("--tick needs --trace TRACE")
    if args.trace is not None and args.format != "ascii":
        raise IStallionError(f"--trace draws the tree as text: drop --format {args.format}")
    mission = (load_run_files(args.mission, None, registry, substitute=args.substitute).mission
               if args.substitute else load_mission(args.mission, registry))
    if args.trace is not None:
        return _show_at_tick(mission, args)
    names = mission.node_names()  # the names the trace, coverage and reasons use
    tree = ascii_lines(mission.root, names=iter(names))
    extra = mission_lines(mission, iter(names[len(tree):]))
    if args.format == "ascii":
        return _show_text("\n".join(tree + ([""] + extra if extra else [])), args.output)
    graph = dot_graph(mission.root, title="\n".join([mission.name] + [x.strip() for x in extra]), names=iter(names))
    if args.format == "dot":
        return _show_text(graph.to_string().rstrip("\n"), args.output)
    out = args.output or os.path.splitext(os.path.basename(args.mission))[0] + "." + args.format
    try:
        graph.write(out, format=args.format)
    except FileNotFoundError as exc:  # pydot runs Graphviz's `dot`, which is not installed, or OUT's folder is not
        if exc.filename is not None and os.path.abspath(exc.filename) == os.path.abspath(out):
            raise OutputError(f"--output {out}: cannot write it: {exc.strerror}") from None
        raise IStallionError(f"--format {args.format} needs Graphviz's 'dot' program: install graphviz "
                             f"(apt-get install graphviz, brew install graphviz), or use --format dot "
                             f"and render it elsewhere") from None
    except OSError as exc:   # a folder, a path under a file, a full or read-only disk
        raise OutputError(f"--output {out}: cannot write it: {exc.strerror or exc}") from None
    print(f"wrote {out}")
    return EXIT_OK


def _show_text(text: str, output: str | None) -> int:
    """The text on stdout, or with -o FILE in FILE (a folder, a missing folder, a full disk: one line, exit 2)."""
    if output is None:
        print(text)
        return EXIT_OK
    try:
        with open(output, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
    except OSError as exc:
        raise OutputError(f"--output {output}: cannot write it: {exc.strerror or exc}") from None
    print(f"wrote {output}")
    return EXIT_OK


def _show_at_tick(mission, args) -> int:
    """The tree with every node's status and feedback at one tick of a trace of this mission."""
    from .treeview import check_trace_matches, fold_trace, status_lines, trace_header

    state = fold_trace(args.trace, args.tick)
    root = mission.build()
    check_trace_matches(state, root, args.mission, substituted=bool(args.substitute))
    colour = (args.output is None and sys.stdout.isatty() and not os.environ.get("NO_COLOR")
              and os.environ.get("TERM") != "dumb")
    return _show_text("\n".join([trace_header(state), *status_lines(root, state, colour)]), args.output)


def cmd_plugins(args, registry) -> int:
    info = registry.describe()
    if args.json:
        print(json.dumps(info, indent=2, default=str))
        return EXIT_OK
    print("Control nodes (composites take 'children', decorators 'child')")
    for c in info["control_nodes"]:
        print(f"  {c['type']:<22} {c['kind']}: {c['description']}")
        for p in c["ports"]:
            print("      " + _port_line(p))
    print("\nBehaviours")
    for b in info["behaviours"]:
        req = f"  (needs: {', '.join(b['requires'])})" if b["requires"] else ""
        print(f"  {b['type']:<22} {b['description']}{req}   [{b['plugin']}]")
        for p in b["ports"]:
            print("      " + _port_line(p))
    print("\nModules")
    for m in info["modules"]:
        svc = " (service)" if m["service"] else ""
        print(f"  {m['role']}: {m['name']}{svc} — {m['description']}   [{m['plugin']}]")
        for p in m["settings"]:
            print("      " + _port_line(p))
    if info["blackboard_entries"]:
        print("\nBlackboard entries (values checked where a file gives them)")
        for e in info["blackboard_entries"]:
            print(f"  {e['key']}: {e['type']} — {e['description']}   [{e['plugin']}]")
    return EXIT_OK


def _port_line(p: dict) -> str:
    if p.get("direction") == "out":
        key = "key required" if p["required"] else f"writes '{p['default']}'"
        return f"{p['name']} (output): {p['type']}, {key} — {p['description']}"
    default = "required" if p["required"] else f"default {json.dumps(p['default'])}"
    unit = f" {p['unit']}" if p["unit"] else ""
    return f"{p['name']}: {p['type']}{unit}, {default} — {p['description']}"



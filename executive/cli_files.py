"""`istallion validate`, `show` and `plugins`: the commands about files and plugins."""
from __future__ import annotations

import json
import os
import sys

from .config import load_robot_config
from .errors import EXIT_BAD_INPUT, EXIT_OK, SourceError, SourceErrors
from .includes import resolve_include
from .mission import load_mission
from .yamlsrc import Where, load_file


def kind_of(path: str, registry, _depth: int = 0) -> str:
    """What a file is, from its top-level keys; anything unclear is checked as a mission."""
    doc = load_file(path)
    if isinstance(doc, dict):
        if "root" not in doc and any(k in doc for k in ("modules", "geometry", "control", "robot")):
            return "robot"
        inc = doc.get("include")
        if "root" not in doc and isinstance(inc, str) and _depth < 8:  # what it includes says
            target, error = resolve_include(inc, Where(path), (os.path.realpath(path),))
            if error is None:
                return kind_of(target, registry, _depth + 1)
        for kind in registry.config_kinds.values():
            if kind.top_key in doc and "root" not in doc:
                return kind.name
        if ("parameters" in doc or "items" in doc) and "root" not in doc:
            return "instructions"
    return "mission"


def check_file(path: str, registry) -> list[SourceError]:
    try:
        kind = kind_of(path, registry)
        if kind == "mission":
            load_mission(path, registry)
        elif kind == "robot":
            load_robot_config(path, registry)
        elif kind == "instructions":
            from .instructions import load_instructions
            load_instructions(path)
        else:
            return list(registry.config_kinds[kind].check(path))
    except SourceErrors as exc:
        return exc.errors
    except SourceError as exc:
        return [exc]
    return []


def cmd_validate(args, registry) -> int:
    bad = 0
    for path in args.files:
        errors = check_file(path, registry)
        for e in errors:
            print(e, file=sys.stderr)
        bad += bool(errors)
        if not errors and not args.quiet:
            print(f"{path}: ok")
    return EXIT_BAD_INPUT if bad else EXIT_OK


def cmd_show(args, registry) -> int:
    import py_trees

    mission = load_mission(args.mission, registry)
    root = mission.build()
    if args.format == "dot":
        print(py_trees.display.dot_tree(root).to_string())
    else:
        print(py_trees.display.ascii_tree(root, show_status=False))
    return EXIT_OK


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
    return EXIT_OK


def _port_line(p: dict) -> str:
    if p.get("direction") == "out":
        key = "key required" if p["required"] else f"writes '{p['default']}'"
        return f"{p['name']} (output): {p['type']}, {key} — {p['description']}"
    default = "required" if p["required"] else f"default {json.dumps(p['default'])}"
    unit = f" {p['unit']}" if p["unit"] else ""
    return f"{p['name']}: {p['type']}{unit}, {default} — {p['description']}"



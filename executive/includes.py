"""What every kind of YAML file shares: `include:` resolution (with the
folders of the shipped files) and the check of its top-level keys. One
implementation, so missions, robot configs and instructions report the same
problems the same way.
"""
from __future__ import annotations

import os
from typing import Iterable

from .errors import SourceError
from .ports import did_you_mean
from .yamlsrc import Where, where_key

# the checkout (or installed tree) the engine runs from: its missions/ folder holds the shipped files
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# where the shipped files of each kind `include:` names live, below REPO
SHIPPED = {"file": ("missions",), "robot config": ("missions", "robots")}


def shipped(what: str) -> tuple[str, ...]:
    """The folders of shipped files an `include:` of this kind looks in (after
    the including file's own folder): a config outside the repository can say
    `include: sim.yaml`."""
    parts = SHIPPED.get(what)
    folder = os.path.join(REPO, *parts) if parts else None
    return (folder,) if folder and os.path.isdir(folder) else ()


def resolve_include(item, w: Where, stack: tuple, what: str = "file",
                    search: Iterable[str] | None = None) -> tuple[str | None, SourceError | None]:
    """The path `include: item` names, seen from the file on top of `stack`
    (the real paths of the files including it, outermost first).

    A relative name is taken beside the including file, then in each folder
    of `search` (default: the shipped files of that kind, `shipped(what)`).
    Returns (path, None), or (None, the error at `w`): not a name, a cycle,
    or no such file.
    """
    if not isinstance(item, str) or not item:
        return None, w.error(f"include takes a {what} name")
    if "\x00" in item:
        return None, w.error(f"included {what} name contains a NUL byte")
    here = os.path.dirname(stack[-1]) if stack else "."
    search = tuple(shipped(what) if search is None else search)
    candidates = [item] if os.path.isabs(item) else [os.path.join(d, item) for d in (here, *search)]
    target = next((c for c in candidates if os.path.exists(c)), None)
    if target is None:
        looked = f" (looked beside the file and in {', '.join(search)})" if search and not os.path.isabs(item) else ""
        return None, w.error(f"included {what} '{item}' does not exist{looked}")
    if not os.path.isfile(target):
        return None, w.error(f"included {what} '{item}' is not a regular file (a device, a pipe or a folder)")
    real = os.path.realpath(target)
    if real in stack:
        chain = " → ".join(os.path.basename(p) for p in stack + (real,))
        return None, w.error(f"include cycle: {chain}")
    return target, None


def unknown_top_keys(doc: dict, path: str, known: tuple[str, ...]) -> list[SourceError]:
    """One error for each top-level key of `doc` not in `known`, with did-you-mean."""
    return [where_key(doc, key, path).error(
                f"unknown top-level key '{key}'{did_you_mean(str(key), known)} (known: {', '.join(known)})")
            for key in doc if key not in known]


def not_a_mapping(doc) -> str:
    """What a file that should be a mapping is instead, for the end of a message."""
    if doc is None:
        return "the file is empty"
    if isinstance(doc, list):
        return "the top level is a list"
    if isinstance(doc, str):
        return "this file is plain text"
    return f"the top level is a single {type(doc).__name__} value"

"""YAML loading that keeps line/column marks, and a way to point at a node.

ruamel.yaml's round-trip loader gives CommentedMap / CommentedSeq whose `lc`
attribute knows where each key and item stands; scalars carry no marks, so a
`Where` is computed from the parent container.
"""
from __future__ import annotations

import io
from dataclasses import dataclass

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError, YAMLError

from .errors import SourceError

Mapping = CommentedMap
Sequence = CommentedSeq


@dataclass(frozen=True)
class Where:
    """A place in a file, 1-based."""

    path: str
    line: int = 1
    col: int = 1

    def error(self, message: str) -> SourceError:
        return SourceError(self.path, self.line, self.col, message)


def _yaml() -> YAML:
    y = YAML(typ="rt")
    y.allow_duplicate_keys = False
    return y


def load_text(text: str, path: str):
    """Parse YAML text; a syntax error becomes a SourceError at its mark."""
    try:
        return _yaml().load(io.StringIO(text))
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        msg = (exc.problem or exc.context or "invalid YAML").strip()
        line = mark.line + 1 if mark else 1
        col = mark.column + 1 if mark else 1
        raise SourceError(path, line, col, f"YAML syntax: {msg}") from None
    except YAMLError as exc:
        raise SourceError(path, 1, 1, f"YAML: {str(exc).splitlines()[0]}") from None


def load_file(path: str):
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise SourceError(path, 1, 1, "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SourceError(path, 1, 1, f"cannot read: {exc}") from None
    return load_text(text, path)


def where_of(node, path: str) -> Where:
    """Where a container starts."""
    lc = getattr(node, "lc", None)
    if lc is None or lc.line is None:
        return Where(path)
    return Where(path, lc.line + 1, lc.col + 1)


def where_key(mapping, key, path: str) -> Where:
    try:
        line, col = mapping.lc.key(key)
        return Where(path, line + 1, col + 1)
    except (AttributeError, KeyError, TypeError):
        return where_of(mapping, path)


def where_value(mapping, key, path: str) -> Where:
    try:
        line, col = mapping.lc.value(key)
        return Where(path, line + 1, col + 1)
    except (AttributeError, KeyError, TypeError):
        return where_key(mapping, key, path)


def where_item(seq, index: int, path: str) -> Where:
    try:
        line, col = seq.lc.item(index)
        return Where(path, line + 1, col + 1)
    except (AttributeError, KeyError, TypeError, IndexError):
        return where_of(seq, path)


def plain(value):
    """Deep copy of a loaded value as plain dicts and lists."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value

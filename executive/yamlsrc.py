"""YAML loading that keeps line/column marks, and a way to point at a node.

ruamel.yaml's round-trip loader gives CommentedMap / CommentedSeq whose `lc`
attribute knows where each key and item stands; scalars carry no marks, so a
`Where` is computed from the parent container.
"""
from __future__ import annotations

import io
import os
import re
import stat
import warnings
from dataclasses import dataclass

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError, YAMLError
from ruamel.yaml.events import AliasEvent, CollectionEndEvent, MappingStartEvent, NodeEvent, ScalarEvent
from ruamel.yaml.reader import ReaderError
from ruamel.yaml.parser import RoundTripParser
from ruamel.yaml.scanner import RoundTripScanner

from .errors import SourceError

Mapping = CommentedMap
Sequence = CommentedSeq

# What a file may hold (docs/missions.md, "Limits"): checked on the parser's
# events before anything is built, so a hostile file costs at most one pass.
MAX_FILE_BYTES = 64 * 1024    # a file's size (the largest shipped file is 3 KB)
MAX_DEPTH = 50                # lists and mappings inside each other
MAX_VALUES = 20_000           # values in a file, counting each alias as the values it repeats
MAX_STRING = 4096             # characters in one string (a key, a name, a description)
MAX_NUMBER = 40               # characters in one number
NUMBER_RE = re.compile(r"[-+]?(0[xob][0-9a-fA-F_]+|[0-9_.]+([eE][-+]?[0-9_]+)?)")
BAD_CHAR_RE = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f\ud800-\udfff]")


@dataclass(frozen=True)
class Where:
    """A place in a file, 1-based."""

    path: str
    line: int = 1
    col: int = 1

    def error(self, message: str) -> SourceError:
        return SourceError(self.path, self.line, self.col, message)


class LimitError(MarkedYAMLError):
    """Raised while scanning, at the first thing beyond the limits."""


class _Scanner(RoundTripScanner):
    """Stops at the first '[' or '{' nested deeper than MAX_DEPTH: the library's scanner
    slows down with each open flow level (quadratic), so it must not get there."""

    def fetch_flow_collection_start(self, TokenClass, to_push) -> None:
        if len(self.flow_context) >= MAX_DEPTH:
            raise LimitError(problem=_TOO_DEEP, problem_mark=self.reader.get_mark())
        super().fetch_flow_collection_start(TokenClass, to_push)


_TOO_DEEP = f"nesting deeper than {MAX_DEPTH} levels (lists and mappings inside each other)"


def _yaml() -> YAML:
    y = YAML(typ="rt")
    y.Scanner, y.Parser = _Scanner, _Parser
    y.allow_duplicate_keys = False
    return y


def _at(path: str, mark, message: str) -> SourceError:
    return SourceError(path, mark.line + 1, mark.column + 1, message)


def _tag(tag) -> str:
    tag = str(tag)
    return "!!" + tag[len("tag:yaml.org,2002:"):] if tag.startswith("tag:yaml.org,2002:") else tag


def _check_scalar(event, path: str, key: bool) -> None:
    value = event.value
    if event.style == ">":  # ruamel marks where a folded string was folded with \a
        value = value.replace("\a", " ")
    if event.style is None and not key and len(value) > MAX_NUMBER and NUMBER_RE.fullmatch(value):
        raise _at(path, event.start_mark, f"number of {len(value)} characters is too long (at most {MAX_NUMBER})")
    bad = BAD_CHAR_RE.search(value)
    if bad:
        what = "a lone surrogate" if "\ud800" <= bad.group() <= "\udfff" else "a control character"
        raise _at(path, event.start_mark, f"string contains {what} ({ascii(bad.group())[1:-1]}), which is not text")
    if len(value) > MAX_STRING:
        raise _at(path, event.start_mark, f"string of {len(value)} characters is too long (at most {MAX_STRING})")


class _Limits:
    """One pass over the parser's events: refuses what the loader would choke on
    (deep nesting, tags, complex keys, reused anchors, alias bombs, long strings)."""

    def __init__(self, path: str):
        self.path = path
        self.stack: list[list] = []   # per open list/mapping: [is_mapping, children so far, values at start, anchor]
        self.values = 0
        self.anchors: dict[str, tuple] = {}   # name -> (line, values it stands for, is a collection); None while open

    def _key_position(self) -> bool:
        return bool(self.stack) and self.stack[-1][0] and self.stack[-1][1] % 2 == 0

    def _anchor(self, event) -> None:
        if event.anchor is None:
            return
        if event.anchor in self.anchors:
            first = self.anchors[event.anchor]
            raise _at(self.path, event.start_mark, f"anchor '&{event.anchor}' is defined twice"
                      f" (first at line {first[0]})")
        self.anchors[event.anchor] = (event.start_mark.line + 1, None, False)

    def event(self, event) -> None:
        if not isinstance(event, (NodeEvent, CollectionEndEvent)):
            return
        if isinstance(event, CollectionEndEvent):
            _, _, start, anchor = self.stack.pop()
            if anchor is not None:
                self.anchors[anchor] = (self.anchors[anchor][0], self.values - start, True)
            return
        key = self._key_position()
        if self.stack:
            self.stack[-1][1] += 1
        if isinstance(event, AliasEvent):
            self._alias(event, key)
        elif getattr(event, "tag", None) is not None and not (isinstance(event, ScalarEvent) and event.tag == "!"):
            raise _at(self.path, event.start_mark, f"YAML tags are not supported ('{_tag(event.tag)}'):"
                      " write the value without a tag")
        elif isinstance(event, ScalarEvent):
            self._anchor(event)
            _check_scalar(event, self.path, key)
            self._count(event, 1)
            if event.anchor is not None:
                self.anchors[event.anchor] = (self.anchors[event.anchor][0], 1, False)
        else:
            self._collection(event, key)

    def _collection(self, event, key: bool) -> None:
        noun = "mapping" if isinstance(event, MappingStartEvent) else "list"
        if key:
            raise _at(self.path, event.start_mark, f"a mapping key must be a plain value, not a {noun}")
        if len(self.stack) >= MAX_DEPTH:
            raise _at(self.path, event.start_mark, _TOO_DEEP)
        self._anchor(event)
        self.stack.append([noun == "mapping", 0, self.values, event.anchor])
        self._count(event, 1)

    def _alias(self, event, key: bool) -> None:
        known = self.anchors.get(event.anchor)
        if known is None:
            return  # an undefined alias: the loader says so
        if known[1] is None:
            raise _at(self.path, event.start_mark, f"alias '*{event.anchor}' refers to the list or mapping"
                      " it is inside (a recursive structure)")
        if key and known[2]:
            raise _at(self.path, event.start_mark, "a mapping key must be a plain value, not an alias of a"
                      " list or mapping")
        self._count(event, known[1])

    def _count(self, event, n: int) -> None:
        self.values += n
        if self.values > MAX_VALUES:
            raise _at(self.path, event.start_mark, f"aliases expand this file to more than {MAX_VALUES} values"
                      " (an alias bomb?)" if isinstance(event, AliasEvent) else
                      f"more than {MAX_VALUES} values in one file")


class _Parser(RoundTripParser):
    """Hands each event to a _Limits before the composer sees it, so nothing beyond
    the limits is ever composed or constructed (one pass over the text)."""

    limits: _Limits | None = None

    def get_event(self):
        event = super().get_event()
        if self.limits is not None:
            self.limits.event(event)
        return event


def _reader_error(exc: ReaderError, text: str, path: str) -> SourceError:
    pos = exc.position if isinstance(exc.position, int) else 0
    line = text.count("\n", 0, pos) + 1
    col = pos - (text.rfind("\n", 0, pos) + 1) + 1
    return SourceError(path, line, col, f"YAML: the file contains a character that is not allowed"
                       f" ({ascii(chr(exc.character))[1:-1] if isinstance(exc.character, int) else exc.character})")


def load_text(text: str, path: str):
    """Parse YAML text; a syntax error becomes a SourceError at its mark, and so
    does anything beyond the limits above (checked first)."""
    try:
        y = _yaml()
        y.parser.limits = _Limits(path)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a reused anchor: refused by _Limits, without the library's warning
            return y.load(io.StringIO(text))
    except ReaderError as exc:
        raise _reader_error(exc, text, path) from None
    except LimitError as exc:
        raise _at(path, exc.problem_mark, exc.problem) from None
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        msg = (exc.problem or exc.context or "invalid YAML").strip()
        line = mark.line + 1 if mark else 1
        col = mark.column + 1 if mark else 1
        raise SourceError(path, line, col, f"YAML syntax: {msg}") from None
    except YAMLError as exc:
        raise SourceError(path, 1, 1, f"YAML: {str(exc).splitlines()[0]}") from None


def read_text(path: str) -> str:
    """A file's text: a regular file of at most MAX_FILE_BYTES, in UTF-8 (SourceError
    where it is not)."""
    try:
        mode = os.stat(path).st_mode
        if not stat.S_ISREG(mode):
            raise SourceError(path, 1, 1, "is a folder, not a file" if stat.S_ISDIR(mode)
                              else "not a regular file (a device or a pipe)")
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise SourceError(path, 1, 1, "no such file") from None
    except (OSError, ValueError) as exc:
        reason = (exc.strerror if isinstance(exc, OSError) else None) or exc
        raise SourceError(path, 1, 1, f"cannot read: {reason}") from None
    if len(data) > MAX_FILE_BYTES:
        raise SourceError(path, 1, 1, f"the file is larger than {MAX_FILE_BYTES // 1024} KiB")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = len(data[data.rfind(b"\n", 0, exc.start) + 1:exc.start].decode("utf-8", "replace")) + 1
        raise SourceError(path, line, col, f"not UTF-8 text: byte 0x{data[exc.start]:02x}") from None


_CACHE: dict[tuple, object] = {}   # (path, file identity) -> parsed document, the last few
_CACHE_SIZE = 8


def file_identity(path: str) -> tuple | None:
    """What changes when a regular file is replaced or written (device, inode, size,
    modification time); None for anything else or a path that cannot be read. Caches of
    what was loaded from a file key on it."""
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns) if stat.S_ISREG(st.st_mode) else None


def load_file(path: str):
    """A file parsed (load_text): `validate` and `sim` read a file twice (its kind, then
    as that kind), and parsing is the slow part, so the last few are kept, by path and
    the file's identity, and handed out as copies."""
    ident = file_identity(path)
    key = (path, *ident) if ident is not None else None
    if key is None or key not in _CACHE:
        doc = load_text(read_text(path), path)
        if key is None:
            return doc
        while len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = doc
    return _copy(_CACHE[key])


def _copy(node):
    """A parsed document copied with what the loaders read (the values and every container's
    line/column data), in time linear in its size: copy.deepcopy of ruamel's commented
    containers takes time quadratic in their length (a list of 4,000 numbers: 95 s)."""
    if isinstance(node, CommentedMap):
        new = CommentedMap()
        for k, v in node.items():
            new[k] = _copy(v)
    elif isinstance(node, CommentedSeq):
        new = CommentedSeq([_copy(v) for v in node])
    else:
        return node   # scalars: immutable
    new._yaml_set_line_col(node.lc.line, node.lc.col)
    if node.lc.data is not None:
        new.lc.data = dict(node.lc.data)
    return new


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

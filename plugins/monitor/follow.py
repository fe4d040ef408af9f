"""Following a trace file that another process is still writing.

The writer (a run, `istallion sim`) simply appends lines; the follower polls
the file's size and reads what is new, whole lines only (a half-written line
waits for its end), into a TraceModel. It never writes, locks or waits on
the file, so it costs the writer nothing. Readers wait on `changed()` and
read `model.lines` from their own cursor: no per-reader buffer grows, so a
slow or stalled browser holds memory nobody else needs and delays no one.
A file that shrinks or is replaced (a new run over the same path) starts a
new model: `generation` counts them.
"""
from __future__ import annotations

import asyncio
import gzip
import os

from .model import SNAPSHOT_EVERY, TraceError, TraceModel

READ_CHUNK = 1 << 20  # bytes read per step: a long file is read without starving the server
HEAD_BYTES = 256      # the file's first bytes, compared at each read: a new run has another start line


class Follower:
    def __init__(self, path: str, poll_s: float = 0.1, snapshot_every: int = SNAPSHOT_EVERY):
        self.path = path
        self.poll_s = poll_s
        self.snapshot_every = snapshot_every
        self.generation = 0
        self.error: str | None = None
        self._changed: asyncio.Event | None = None
        self._body: list = [None, b"", None]  # [key, text, gzipped] of the whole trace's last body
        self._reset()

    def _reset(self) -> None:
        self.model = TraceModel(self.path, self.snapshot_every)
        self.offset = 0
        self.inode = None
        self.lineno = 0
        self._partial = b""
        self.head = b""
        self.error = None

    @property
    def waiting(self) -> bool:
        """No start line read yet (the file is missing or empty)."""
        return self.model.start is None

    # -- reading ---------------------------------------------------------------
    def read_available(self, limit: int | None = None) -> bool:
        """Read the whole lines written since the last call (up to `limit` bytes);
        True when anything changed (records, a reset or an error)."""
        try:
            st = os.stat(self.path)
        except OSError:
            return False
        changed = False
        if st.st_size < self.offset or (self.inode is not None and st.st_ino != self.inode):
            changed = self._restart()
        self.inode = st.st_ino
        if st.st_size == self.offset or self.error:
            return changed
        with open(self.path, "rb") as fh:
            if self.head and fh.read(len(self.head)) != self.head:  # rewritten by another run
                changed = self._restart()
            fh.seek(self.offset)
            data = fh.read(limit or (max(0, st.st_size - self.offset)))
        if self.offset < HEAD_BYTES:
            self.head = (self.head + data)[:HEAD_BYTES]
        self.offset += len(data)
        return self._feed(data) or changed

    def _restart(self) -> bool:
        """The file started over (a new run): a new model, a new generation."""
        self._reset()
        self.generation += 1
        return True

    def _feed(self, data: bytes) -> bool:
        lines = (self._partial + data).split(b"\n")
        self._partial = lines.pop()
        before = len(self.model.lines)
        try:
            for raw in lines:
                self.lineno += 1
                self.model.feed(raw.decode("utf-8", errors="replace"), self.lineno)
        except TraceError as exc:
            self.error = str(exc)
            return True
        return len(self.model.lines) != before

    def read_all(self) -> None:
        """Everything there now (at start, before serving)."""
        while self.read_available(READ_CHUNK):
            pass

    def body(self, start: int, gzipped: bool) -> tuple[bytes, int]:
        """The records from line `start` on as JSON lines (gzipped: level 1, fast), and the
        line count they end at. The whole trace's body is kept until the trace grows."""
        lines = self.model.lines
        count = len(lines)
        if start != 0:
            text = "".join(line + "\n" for line in lines[start:count]).encode("utf-8")
            return (gzip.compress(text, compresslevel=1) if gzipped else text), count
        key = (self.generation, count)
        if self._body[0] != key:
            self._body = [key, "".join(line + "\n" for line in lines[:count]).encode("utf-8"), None]
        if gzipped and self._body[2] is None:
            self._body[2] = gzip.compress(self._body[1], compresslevel=1)
        return (self._body[2] if gzipped else self._body[1]), count

    # -- waiting ---------------------------------------------------------------
    def _event(self) -> asyncio.Event:
        if self._changed is None:
            self._changed = asyncio.Event()
        return self._changed

    def wake(self) -> None:
        """Wake every reader waiting in changed() (something new, or the server stops)."""
        old, self._changed = self._event(), asyncio.Event()
        old.set()

    async def changed(self, timeout: float) -> bool:
        """Wait until something new is read (True) or `timeout` seconds pass (False)."""
        try:
            await asyncio.wait_for(self._event().wait(), timeout)
            return True
        except asyncio.TimeoutError:
            return False

    async def run(self) -> None:
        """Poll the file until cancelled."""
        while True:
            if self.read_available(READ_CHUNK):
                self.wake()
                await asyncio.sleep(0)  # more may be there already: read on, but let readers in
                continue
            await asyncio.sleep(self.poll_s)

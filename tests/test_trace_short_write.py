"""A trace line is written whole even when the stream takes it in pieces (Trace._put's
one-write fast path falls back to a loop)."""
from __future__ import annotations

import io

from executive.trace import Trace


class Trickle(io.RawIOBase):
    def __init__(self):
        self.data = bytearray()

    def writable(self):
        return True

    def write(self, b):
        piece = bytes(b[:7])
        self.data += piece
        return len(piece)


def test_a_short_write_goes_on_until_the_line_is_whole():
    stream = Trickle()
    trace = Trace(stream, "t.jsonl")
    trace.write_tick(3, 0.06, {"a": "RUNNING"}, {}, {}, (1.0, 2.0, 3.0), None)
    trace.write({"type": "end"})
    assert stream.data.decode().splitlines() == [
        '{"type":"tick","tick":3,"t":0.06,"nodes":{"a":"RUNNING"},"est":[1.0000,2.0000,3.0000]}', '{"type":"end"}']
    assert trace.lines == 2 and trace.size == len(stream.data)

"""Link faults on the vehicle's UDP connection (the engine's `link_loss` and `link_delay`
faults, executive/faults.py): while the link is lost, every datagram that arrives and every
one sent is dropped; with a delay, both ways are held for that long, each datagram with its
own address, then go on in order."""
from __future__ import annotations

from collections import deque


class Impairment:
    """What a fault does to the datagrams; `recv` and `write` are the connection's own."""

    def __init__(self, recv, write, stats: dict):
        self._recv, self._write, self._stats = recv, write, stats
        self.lost, self.delay_s, self.now = False, 0.0, 0.0
        self._inbox: deque = deque()   # (when it arrives, data, sender)
        self._outbox: deque = deque()  # (when it leaves, data, destinations)
        for key in ("fault_dropped_in", "fault_dropped_out", "fault_delayed"):
            stats.setdefault(key, 0)

    @property
    def active(self) -> bool:
        return self.lost or self.delay_s > 0 or bool(self._inbox) or bool(self._outbox)

    def receive(self, last_addr):
        """(the next datagram due, its sender) or (b"", last_addr): what has arrived is
        read at once, dropped while lost, else held until its time."""
        while True:
            data, addr = self._recv()
            if not data:
                break
            if self.lost:
                self._stats["fault_dropped_in"] += 1
            else:
                self._inbox.append((self.now + self.delay_s, data, addr))
                self._stats["fault_delayed"] += self.delay_s > 0
        if self._inbox and self._inbox[0][0] <= self.now:
            _, data, addr = self._inbox.popleft()
            return data, addr
        return b"", last_addr

    def send(self, data: bytes, destinations) -> None:
        if self.lost:
            self._stats["fault_dropped_out"] += 1
        elif self.delay_s > 0 or self._outbox:
            self._outbox.append((self.now + self.delay_s, data, destinations))
            self._stats["fault_delayed"] += self.delay_s > 0
        else:
            self._write(data, destinations)

    def release(self, now: float) -> None:
        """The time moves on: the held datagrams now due are sent."""
        self.now = now
        while self._outbox and self._outbox[0][0] <= now:
            _, data, destinations = self._outbox.popleft()
            self._write(data, destinations)

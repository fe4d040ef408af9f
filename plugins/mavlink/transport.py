"""The vehicle's connection: opening it, reading one message at a time
without blocking, and counting what could not be read (urls.py checks the URL).

A listening UDP vehicle sends to its ground stations only (README "Ground
stations on UDP"): pymavlink's udpin would send to every address it ever heard
from; here the destinations are a bounded set of HEARTBEAT senders
(`admit`), dropped after a silence (`expire`), plus, while a message is being
answered, its sender (`reply_to`)."""
from __future__ import annotations

import errno
import logging
import socket

from .impairment import Impairment
from .wire import DIALECT, mavlink, mavutil

log = logging.getLogger("istallion.mavlink")

PARTIAL = object()    # read(): a datagram was read that completed no frame
UDP_MAX = 65535


class Transport:
    """One connection (udpin:HOST:PORT, tcp:…, serial); bad bytes go into `stats`."""

    def __init__(self, url: str, system_id: int, component_id: int, stats: dict):
        self.conn = mavutil.mavlink_connection(url, source_system=system_id,
                                               source_component=component_id, dialect=DIALECT)
        # UDP: one datagram holds whole frames, never part of one (see read)
        self._datagrams = isinstance(self.conn, mavutil.mavudp)
        self._stats = stats
        self._server = self._datagrams and self.conn.udp_server
        self._last_addr = None              # where the last datagram came from (listening UDP)
        self._stations: dict = {}           # address -> last HEARTBEAT time: the destinations
        self._reply = None                  # the sender being answered, while it is
        if self._server:
            # bound now; without SO_REUSEADDR no later listener can share the port
            self.conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 0)
            # pymavlink's write sends to conn.clients: from now on the set kept here
            self.conn.timeout = 0
            self.conn.clients = set()
        # link faults act on the datagrams both ways: what is sent goes through _send
        self._conn_write = self.conn.write
        self._impair = Impairment(self._recv_raw, self._write_to, stats)
        if self._datagrams:
            self.conn.write = self._send

    def read(self):
        """The next message, a BAD_DATA, PARTIAL (bytes read, no frame yet) or None
        when nothing is pending.  Never blocks."""
        conn = self.conn
        try:
            if not self._datagrams:
                return conn.recv_match(blocking=False)
            mav = conn.mav
            msg = mav.parse_char(b"")           # frames still buffered from the last datagram
            if msg is None:
                data = self._recv()
                if not data:
                    return None
                # a frame never spans datagrams: what is left of the last one
                # (garbage that looked like a frame start) would eat this one
                if mav.buf_len():
                    self.count_bad(mav.buf_len())
                    self._reset_parser()
                msg = mav.parse_char(data)
                if msg is None:
                    return PARTIAL
            if msg is not None:
                conn.post_message(msg)
            return msg
        except Exception as exc:   # pymavlink raises MAVError (and worse) on some garbage
            log.debug("unreadable bytes: %s", exc)
            self.count_bad(0)
            self._reset_parser()
            return None

    def _recv(self) -> bytes:
        if self._impair.active:
            data, self._last_addr = self._impair.receive(self._last_addr)
            return data
        data, addr = self._recv_raw()
        if addr is not None:
            self._last_addr = addr
        return data

    def _recv_raw(self) -> tuple[bytes, object]:
        """(a datagram, its sender: None for a connection with one peer) or (b"", None)."""
        if not self._server:
            return self.conn.recv(), None
        try:
            return self.conn.port.recvfrom(UDP_MAX)
        except OSError as exc:
            if exc.errno in (errno.EAGAIN, errno.EWOULDBLOCK, errno.ECONNREFUSED):
                return b"", None
            raise

    # ---- link faults --------------------------------------------------------------

    def impair(self, lost: bool, delay_s: float) -> None:
        """A link fault from now on (lost: nothing arrives or leaves; delay_s: both ways
        that late); (False, 0) ends it. UDP connections only."""
        self._impair.lost, self._impair.delay_s = lost, delay_s

    def set_time(self, now: float) -> None:
        """The link's time, each service: held datagrams due now are sent."""
        self._impair.release(now)

    def _send(self, buf) -> None:
        if self._impair.active:
            self._impair.send(bytes(buf), frozenset(self.conn.clients) if self._server else None)
        else:
            self._conn_write(buf)

    def _write_to(self, buf, destinations) -> None:
        """Send to the destinations a held datagram had when it was sent."""
        if destinations is None:
            self._conn_write(buf)
            return
        clients = self.conn.clients
        self.conn.clients = set(destinations)
        try:
            self._conn_write(buf)
        finally:
            self.conn.clients = clients

    # ---- who a listening UDP vehicle sends to ---------------------------------------

    def reply_to(self, on: bool) -> None:
        """While on, what is sent goes to the last datagram's sender too (the answer to
        its message), ground station or not."""
        if not self._server:
            return
        clients = self.conn.clients
        if self._reply is not None and self._reply not in self._stations:
            clients.discard(self._reply)
        self._reply = self._last_addr if on else None
        if self._reply is not None:
            clients.add(self._reply)

    def admit(self, now: float, limit: int) -> bool:
        """The last datagram's sender, a ground station's HEARTBEAT: a destination from now
        on, if it is one already or fewer than `limit` are; True if it is one (or the
        connection has a single peer anyway)."""
        if not self._server:
            return True
        addr = self._last_addr
        if addr not in self._stations and len(self._stations) >= limit:
            return False
        self._stations[addr] = now
        self.conn.clients.add(addr)
        return True

    def expire(self, now: float, timeout_s: float) -> None:
        """Drop the ground stations silent for more than timeout_s."""
        for addr, last in list(self._stations.items()):
            if now - last > timeout_s:
                del self._stations[addr]
                if addr != self._reply:
                    self.conn.clients.discard(addr)

    def count_bad(self, nbytes: int) -> None:
        self._stats["bad_data"] += 1
        self._stats["bad_bytes"] += nbytes

    def _reset_parser(self) -> None:
        mav = self.conn.mav
        mav.buf = bytearray()
        mav.buf_index = 0
        mav.expected_length = mavlink.HEADER_LEN_V1 + 2

    def bound_address(self) -> tuple[str, int] | None:
        """(host, port) a UDP vehicle listens on (udpin:HOST:0 picks a free port), else None."""
        port = getattr(self.conn, "port", None)
        if not self._datagrams or port is None:
            return None
        return port.getsockname()[:2]

    def peer(self) -> str | None:
        """HOST:PORT the last datagram came from (a listening UDP vehicle), else None."""
        if self._last_addr is None:
            return None
        host, port = self._last_addr[:2]
        return f"{host}:{port}"

    def close(self) -> None:
        self.conn.close()

"""The vehicle's connection: opening it, reading one message at a time
without blocking, and counting what could not be read (urls.py checks the URL)."""
from __future__ import annotations

import logging
import socket

from .wire import mavlink, mavutil

log = logging.getLogger("istallion.mavlink")

PARTIAL = object()    # read(): a datagram was read that completed no frame


class Transport:
    """One connection (udpin:HOST:PORT, tcp:…, serial); bad bytes go into `stats`."""

    def __init__(self, url: str, system_id: int, component_id: int, stats: dict):
        self.conn = mavutil.mavlink_connection(url, source_system=system_id,
                                               source_component=component_id, dialect="common")
        # UDP: one datagram holds whole frames, never part of one (see read)
        self._datagrams = isinstance(self.conn, mavutil.mavudp)
        self._stats = stats
        if self._datagrams and self.conn.udp_server:
            # bound now; without SO_REUSEADDR no later listener can share the port
            self.conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 0)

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
                data = conn.recv()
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
        seen = getattr(self.conn, "clients_last_alive", None) if self._datagrams else None
        if not seen:
            return None
        host, port = max(seen, key=seen.get)        # pymavlink stamps each sender as it reads
        return f"{host}:{port}"

    def close(self) -> None:
        self.conn.close()

"""MAVLink 2 signing on the vehicle: every frame sent is signed, unsigned and
badly signed frames are refused, replays too (README "Signing").

pymavlink's `check_signature` is replaced by one with the same rules in a
safer order: pymavlink records a stream's timestamp before verifying the
signature, so one forged frame with a far-future timestamp (no key needed)
would lock the real ground station out until its clock passed it.  Here the
signature is checked first (constant-time compare).
"""
from __future__ import annotations

import hashlib
import hmac
import struct

NEW_STREAM_SLACK = 6000 * 1000   # pymavlink's: a new signed stream may be 60 s behind (10 us units)


class Signing:
    """Signing set up on a connection, counting what it refuses into `stats`."""

    def __init__(self, conn, key: bytes, stats: dict, allow_unsigned_ids: frozenset):
        self._conn = conn
        self._stats = stats
        self._allow_unsigned_ids = allow_unsigned_ids
        self._failed = False
        conn.setup_signing(bytes(key), sign_outgoing=True, allow_unsigned_callback=self.allow_unsigned)
        conn.mav.check_signature = self.check_signature

    def check_signature(self, msgbuf, src_system: int, src_component: int) -> bool:
        """pymavlink's check, signature first: replays and forgeries are both refused."""
        signing = self._conn.mav.signing
        frame = bytes(msgbuf)
        expected = hashlib.sha256(signing.secret_key + frame[:-6]).digest()[:6]
        if not hmac.compare_digest(expected, frame[-6:]):
            self._stats["signing_bad_signature"] += 1
            self._failed = True
            return False
        link_id = frame[-13]
        low, high = struct.unpack("<IH", frame[-12:-6])
        timestamp = low | (high << 32)
        stream = (link_id, src_system, src_component)
        last = signing.stream_timestamps.get(stream)
        if (last is not None and timestamp <= last) or \
                (last is None and timestamp + NEW_STREAM_SLACK < signing.timestamp):
            self._stats["signing_replayed"] += 1
            self._failed = True
            return False
        signing.stream_timestamps[stream] = timestamp
        signing.timestamp = max(signing.timestamp, timestamp)
        return True

    def allow_unsigned(self, mav, msg_id: int) -> bool:
        """pymavlink asks this for unsigned frames and for frames that failed the check."""
        failed_check, self._failed = self._failed, False
        allowed = msg_id in self._allow_unsigned_ids
        if not allowed and not failed_check:
            self._stats["signing_unsigned_rejected"] += 1
        return allowed

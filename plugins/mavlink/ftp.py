"""MAVLink FTP: the vehicle has no FTP server and says so at once.

Any NAK makes MAVProxy give up the FTP parameter download and fall back to
PARAM_REQUEST_LIST (ERR_Fail is avoided: MAVProxy may read that as "already
open" on a retried open).  TerminateSession / ResetSessions get an ACK.
"""
from __future__ import annotations

import struct

FTP_OP_TERMINATE, FTP_OP_RESET, FTP_OP_ACK, FTP_OP_NAK = 1, 2, 128, 129
FTP_ERR_UNKNOWN_COMMAND = 7
FTP_PAYLOAD_LEN = 251


def ftp_answer(payload: bytes) -> tuple[list[int], bool]:
    """The FILE_TRANSFER_PROTOCOL payload that answers a request, and whether it is a NAK."""
    seq, session, opcode = struct.unpack_from("<HBB", payload, 0)
    if opcode in (FTP_OP_TERMINATE, FTP_OP_RESET):
        reply, size, data = FTP_OP_ACK, 0, b""
    else:
        reply, size, data = FTP_OP_NAK, 1, bytes([FTP_ERR_UNKNOWN_COMMAND])
    header = struct.pack("<HBBBBBBI", (seq + 1) & 0xFFFF, session, reply, size, opcode, 0, 0, 0)
    body = (header + data).ljust(FTP_PAYLOAD_LEN, b"\0")
    return list(body), reply == FTP_OP_NAK

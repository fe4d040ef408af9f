"""pymavlink in its MAVLink 2 dialect: the link's modules import it from here.

MAVLINK20 must be in the environment before pymavlink picks its dialect:
mavutil loads pymavlink.dialects.v10 (MAVLink 1) without it.  MAVLink 1 has
no signing, no 24-bit message ids, no extension fields (mission_type,
STATUSTEXT chunk ids), and mavutil would rebuild `conn.mav` when the first
MAVLink 2 frame arrives, dropping a signing setup made before it.

The dialect is `development`: common.xml (every message identical) plus the
standard modes protocol (AVAILABLE_MODES, CURRENT_MODE, AVAILABLE_MODES_MONITOR,
MAV_CMD_DO_SET_STANDARD_MODE), which this pymavlink has there and not in common.
"""
import os

os.environ["MAVLINK20"] = "1"
DIALECT = "development"

from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import development as mavlink  # noqa: E402

__all__ = ["mavutil", "mavlink", "DIALECT"]

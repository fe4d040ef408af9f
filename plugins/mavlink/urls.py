"""MAVLink connection URLs, checked before pymavlink opens them (pure: no pymavlink).

pymavlink's own errors for a bad URL say little ("invalid literal for int()"), come
only at the first send (an unknown host), or not at all (a UDP port another vehicle
already listens on is shared silently, since it binds with SO_REUSEADDR)."""
from __future__ import annotations

import errno
import re
import socket

# URL schemes (pymavlink's) and whether they listen; anything else must be a serial device
SCHEMES = {"udpin": True, "udp": True, "udpout": False, "udpbcast": False, "tcpin": True, "tcp": False}
URL_FORMS = ("write udpout:HOST:PORT (to one listening with udpin:), udpin:HOST:PORT (to listen), "
             "tcp:HOST:PORT, tcpin:HOST:PORT or a serial device such as /dev/ttyUSB0")


def url_problem(url: str, resolve: bool = True) -> str | None:
    """Why `url` is not a MAVLink connection pymavlink can open, or None.  resolve:
    look the host up too (not when checking a file that may be for another machine)."""
    scheme, _, rest = url.partition(":")
    if scheme not in SCHEMES:
        if url.startswith("/") or re.fullmatch(r"(?i)com\d+", url.split(",")[0]):
            return None                             # a serial device: opening it tells
        if re.fullmatch(r"[\w.-]+:\d+", url):
            return f"no scheme: did you mean udpout:{url} (or udpin:{url} to listen)?"
        return URL_FORMS
    host, sep, port = rest.rpartition(":")
    if not sep:
        return f"write {scheme}:HOST:PORT, e.g. {scheme}:127.0.0.1:14550"
    if not host:
        return f"no host: write {scheme}:HOST:PORT, e.g. {scheme}:127.0.0.1:{port or 14550}"
    lowest = 0 if SCHEMES[scheme] else 1
    if not port.isdigit() or not lowest <= int(port) <= 65535:
        free = " (0: any free port)" if lowest == 0 else ""
        return f"the port is a number from {lowest} to 65535{free}, got '{port}'"
    if not resolve:
        return None
    try:
        socket.getaddrinfo(host, int(port), socket.AF_INET)
    except (OSError, UnicodeError) as exc:
        return f"unknown host '{host}' ({getattr(exc, 'strerror', None) or exc})"
    return None


def listen_problem(url: str) -> str | None:
    """For a UDP URL that listens on a given port: why it cannot (the port is taken), or None.

    pymavlink binds with SO_REUSEADDR, so a second vehicle on the same port would
    share it silently (each getting part of the datagrams); a bind without it fails."""
    scheme, _, rest = url.partition(":")
    host, _, port = rest.rpartition(":")
    if scheme not in ("udpin", "udp") or not port.isdigit() or int(port) == 0:
        return None
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        probe.bind((host, int(port)))
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            return (f"port {port} is in use (another istallion sim or run, or a ground station "
                    f"listening on it?); give another port, or udpin:{host}:0 for any free one")
        return f"cannot listen on {host}:{port}: {exc.strerror or exc}"
    finally:
        probe.close()
    return None

"""MAVLink 2 signing keys from an environment variable or a key file.

A key is 32 bytes.  Its text form is either 64 hex digits (the key itself) or
any other passphrase, which becomes SHA-256(passphrase as ASCII) — the same
key that MAVProxy's `signing key PASSPHRASE` / `signing setup PASSPHRASE`
make, so an operator can type the passphrase into MAVProxy.  A passphrase
that happens to be 64 hex digits is read as hex (MAVProxy would hash it):
avoid such passphrases.  A key file may also hold the 32 raw bytes.

No error message, repr or log line here contains the key or the passphrase.
"""
from __future__ import annotations

import hashlib
import os
import re

DEFAULT_KEY_ENV = "ISTALLION_MAVLINK_KEY"
HEX_KEY_RE = re.compile(r"^[0-9a-fA-F]{64}$")
KEY_BYTES = 32


class SigningKeyError(ValueError):
    """A key source exists but does not hold a usable key (the key is never quoted)."""


def key_from_text(text: str) -> bytes:
    """32-byte key of a 64-hex-digit string or a passphrase (SHA-256, as MAVProxy)."""
    text = text.strip()
    if not text:
        raise SigningKeyError("empty signing key")
    if HEX_KEY_RE.match(text):
        return bytes.fromhex(text)
    try:
        raw = text.encode("ascii")
    except UnicodeEncodeError:
        raise SigningKeyError("a signing passphrase must be ASCII (MAVProxy hashes it as ASCII)") from None
    return hashlib.sha256(raw).digest()


def load_signing_key(env_var: str | None = DEFAULT_KEY_ENV, path: str | None = None,
                     environ=None) -> bytes | None:
    """The signing key, or None when neither source is set.

    The environment variable wins over the file.  A file holding exactly 32
    bytes that are not text is taken as the raw key.
    """
    environ = os.environ if environ is None else environ
    if env_var and environ.get(env_var):
        return key_from_text(environ[env_var])
    if path:
        try:
            with open(path, "rb") as fh:
                data = fh.read()
        except OSError as exc:
            raise SigningKeyError(f"cannot read signing key file {path}: {exc.strerror}") from None
        try:
            text = data.decode("ascii")
        except UnicodeDecodeError:
            text = None
        if text is None or not text.rstrip("\r\n").isprintable():
            if len(data) == KEY_BYTES:
                return bytes(data)
            raise SigningKeyError(f"signing key file {path}: neither 32 raw bytes nor one line of ASCII text")
        try:
            return key_from_text(text)
        except SigningKeyError as exc:
            raise SigningKeyError(f"signing key file {path}: {exc}") from None
    return None

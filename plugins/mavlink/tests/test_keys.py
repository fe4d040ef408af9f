import hashlib

import pytest

from plugins.mavlink.keys import SigningKeyError, key_from_text, load_signing_key

HEX = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff"


def test_hex_and_passphrase_forms():
    assert key_from_text(HEX) == bytes.fromhex(HEX)
    assert key_from_text(HEX.upper() + "\n") == bytes.fromhex(HEX)
    # MAVProxy's `signing key PASSPHRASE`: SHA-256 of the ASCII passphrase
    assert key_from_text("correct horse") == hashlib.sha256(b"correct horse").digest()
    with pytest.raises(SigningKeyError):
        key_from_text("   ")


def test_environment_wins_over_file(tmp_path):
    f = tmp_path / "key"
    f.write_text("from the file\n")
    env = {"K": "from the env"}
    assert load_signing_key("K", str(f), environ=env) == hashlib.sha256(b"from the env").digest()
    assert load_signing_key("K", str(f), environ={}) == hashlib.sha256(b"from the file").digest()
    assert load_signing_key("K", None, environ={}) is None


def test_key_file_raw_bytes_and_31_char_line(tmp_path):
    raw = bytes(range(200, 232))
    (tmp_path / "raw").write_bytes(raw)
    assert load_signing_key(None, str(tmp_path / "raw")) == raw
    line = "p" * 31 + "\n"                      # 32 bytes, but a text line
    (tmp_path / "line").write_text(line)
    assert load_signing_key(None, str(tmp_path / "line")) == hashlib.sha256(b"p" * 31).digest()


def test_errors_never_quote_the_key(tmp_path):
    secret = "s3cret-pass\u00e9"                # not ASCII: refused
    with pytest.raises(SigningKeyError) as e:
        load_signing_key("K", None, environ={"K": secret})
    assert secret not in str(e.value)
    with pytest.raises(SigningKeyError) as e:
        load_signing_key(None, str(tmp_path / "missing"))
    assert "missing" in str(e.value)

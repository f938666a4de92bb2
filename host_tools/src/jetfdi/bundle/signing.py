"""A keyed signature of a bundle file: what ``content_sha256`` cannot give.

``content_sha256`` is a plain hash of the bundle's content: it catches an
accidental edit or a truncated copy, but anyone who edits a bundle can
recompute it. A signature made with a key the user holds (HMAC-SHA256 over
the bundle file's exact bytes, RFC 2104) can only be made by someone who has
that key, so ``jetfdi codegen --require-signature --key KEY`` generates
firmware only from a bundle signed with KEY, unchanged since.

HMAC is a shared-secret scheme: whoever can verify can also sign. That fits
a build server that both trains and generates; a split where the signer's
key must stay off the build machine needs a public-key signature (Ed25519),
which this module does not provide.

Files, each one line of ASCII text:

* key: 64 or more hex digits (32+ random bytes; ``jetfdi keygen`` makes one,
  mode 0600);
* signature (``BUNDLE.sig`` beside the bundle by default)::

      jetfdi-bundle-hmac-sha256 key:<first 16 hex of SHA-256(key)> <64 hex of the HMAC>

  The key id tells "signed with another key" apart from "changed since it
  was signed" and reveals nothing useful about the key.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import re
import secrets
import stat
from pathlib import Path

from jetfdi.bundle_fields import BundleError

SCHEME = "jetfdi-bundle-hmac-sha256"
KEY_BYTES = 32  # at least this many (SHA-256's block is 64, its output 32)
_HEX = re.compile(r"[0-9a-f]+")
_LINE = re.compile(rf"{SCHEME} key:([0-9a-f]{{16}}) ([0-9a-f]{{64}})")


def new_key() -> str:
    """A fresh key's file text (32 random bytes, hex)."""
    return secrets.token_hex(KEY_BYTES) + "\n"


def read_key(path: str | os.PathLike[str]) -> bytes:
    """The key in ``path``; a one-line error naming it when unusable."""
    p = Path(path)
    try:
        st = os.stat(p)
        text = p.read_text(encoding="ascii").strip().lower()
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) else "not ASCII text"
        raise BundleError(f"{p}: cannot read the key: {why}") from None
    if not _HEX.fullmatch(text) or len(text) % 2:
        raise BundleError(f"{p}: a key is one line of hex digits (jetfdi keygen makes one)")
    if len(text) < 2 * KEY_BYTES:
        raise BundleError(
            f"{p}: a key of {len(text) // 2} bytes is too short (at least {KEY_BYTES})"
        )
    if stat.S_IMODE(st.st_mode) & (stat.S_IRWXG | stat.S_IRWXO):
        raise BundleError(f"{p}: a key readable by others is no secret (chmod 600 {p})")
    return bytes.fromhex(text)


def key_id(key: bytes) -> str:
    return hashlib.sha256(key).hexdigest()[:16]


def signature_text(data: bytes, key: bytes) -> str:
    """The signature file's text for a bundle file's bytes ``data``."""
    mac = hmac.new(key, data, hashlib.sha256).hexdigest()
    return f"{SCHEME} key:{key_id(key)} {mac}\n"


def default_signature_path(bundle_path: str | os.PathLike[str]) -> Path:
    return Path(f"{bundle_path}.sig")


def verify(data: bytes, where: str, sig_path: str | os.PathLike[str], key: bytes) -> None:
    """Refuse (one line naming the file) unless ``sig_path`` holds the
    signature of ``data`` (the bundle ``where``'s bytes) with ``key``."""
    p = Path(sig_path)
    try:
        line = p.read_text(encoding="ascii").strip()
    except FileNotFoundError:
        raise BundleError(
            f"{where}: no signature ({p} does not exist; jetfdi sign makes it)"
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) else "not ASCII text"
        raise BundleError(f"{p}: cannot read the signature: {why}") from None
    m = _LINE.fullmatch(line)
    if m is None:
        raise BundleError(f"{p}:1: not a signature (expected '{SCHEME} key:ID MAC')")
    if m.group(1) != key_id(key):
        raise BundleError(
            f"{p}: signed with another key (key id {m.group(1)}, this key's {key_id(key)})"
        )
    want = hmac.new(key, data, hashlib.sha256).hexdigest()
    if not hmac.compare_digest(want, m.group(2)):
        raise BundleError(f"{where}: changed since it was signed ({p} does not match it)")

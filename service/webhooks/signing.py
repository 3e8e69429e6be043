"""Standard Webhooks signatures (https://www.standardwebhooks.com, "Signature scheme").

The secret is 32 random bytes, shown to the admin once as ``whsec_<base64>``; the database
keeps the base64 text because every attempt signs anew. An attempt sends

* ``webhook-id``: the delivery's id (``msg_<32 hex>``), the same on every attempt;
* ``webhook-timestamp``: integer Unix seconds of *this* attempt (receivers refuse
  timestamps more than a few minutes off, so a retry is re-signed, never replayed);
* ``webhook-signature``: ``v1,<base64 HMAC-SHA256(key, "{id}.{timestamp}.{body}")>`` where
  the key is the secret's base64-decoded bytes and the body the exact bytes sent.
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import secrets

__all__ = [
    "SECRET_BYTES",
    "SECRET_PREFIX",
    "generate_secret",
    "public_secret",
    "sign",
    "signature_headers",
]

SECRET_PREFIX = "whsec_"
#: key length of a new secret (the spec asks for 24 to 64 bytes)
SECRET_BYTES = 32


def generate_secret() -> str:
    """A new signing key as stored: the base64 of :data:`SECRET_BYTES` random bytes."""
    return base64.b64encode(secrets.token_bytes(SECRET_BYTES)).decode("ascii")


def public_secret(stored: str) -> str:
    """The secret in the form a consumer configures: ``whsec_<base64>``."""
    return SECRET_PREFIX + stored


def sign(stored: str, msg_id: str, timestamp: int, body: bytes) -> str:
    """The ``webhook-signature`` value ``v1,<base64>`` for one attempt."""
    key = base64.b64decode(stored)
    mac = hmac.new(key, f"{msg_id}.{timestamp}.".encode() + body, hashlib.sha256).digest()
    return "v1," + base64.b64encode(mac).decode("ascii")


def signature_headers(stored: str, msg_id: str, timestamp: int, body: bytes) -> dict[str, str]:
    """The three Standard Webhooks headers of one attempt."""
    return {
        "webhook-id": msg_id,
        "webhook-timestamp": str(timestamp),
        "webhook-signature": sign(stored, msg_id, timestamp, body),
    }

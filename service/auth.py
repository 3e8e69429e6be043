"""API keys and roles (DESIGN.md §6).

A key reads ``jawqc_<prefix>_<secret>``: the 12-hex prefix indexes the row, the
SHA-256 of the whole key is stored (keys are 192-bit random, so a fast hash is
sufficient and no plaintext is ever kept). Roles are ordered
operator < engineer < admin; a route requires a minimum role.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
import threading
import time
from dataclasses import dataclass
from typing import Literal

__all__ = [
    "ROLES",
    "AuthCache",
    "Principal",
    "Role",
    "generate_key",
    "hash_key",
    "key_prefix",
    "role_at_least",
    "verify_key",
]

Role = Literal["operator", "engineer", "admin"]
ROLES: tuple[Role, ...] = ("operator", "engineer", "admin")


def role_at_least(role: str, minimum: Role) -> bool:
    """True when ``role`` is ``minimum`` or above it."""
    return role in ROLES and ROLES.index(role) >= ROLES.index(minimum)  # type: ignore[arg-type]


def hash_key(key: str) -> str:
    return hashlib.sha256(key.encode("utf-8")).hexdigest()


def generate_key() -> tuple[str, str, str]:
    """A new key: returns (key, prefix, hash)."""
    prefix = secrets.token_hex(6)
    key = f"jawqc_{prefix}_{secrets.token_urlsafe(24)}"
    return key, prefix, hash_key(key)


def key_prefix(key: str) -> str | None:
    """The lookup prefix of a presented key, or None when it is not a jawqc key."""
    parts = key.split("_")
    if len(parts) < 3 or parts[0] != "jawqc" or len(parts[1]) != 12:
        return None
    return parts[1]


def verify_key(key: str, stored_hash: str) -> bool:
    return hmac.compare_digest(hash_key(key), stored_hash)


@dataclass(frozen=True, slots=True)
class Principal:
    """The caller behind a verified key."""

    id: str
    role: str
    name: str


class AuthCache:
    """Verified keys of this process for ``ttl`` seconds, keyed by the key's SHA-256.

    It also remembers, for ``seen_ttl`` seconds, which keys were verified at all: such a key
    is still looked up again after ``ttl`` (so a revocation counts), but it is exempt from
    the refusal of a client whose failed-authentication bucket is empty, so a station
    sharing an address with a misbehaving client keeps working (service/deps.py).
    """

    def __init__(self, ttl: float = 0.5, size: int = 1024, seen_ttl: float = 3600.0) -> None:
        self.ttl, self.size, self.seen_ttl = ttl, size, seen_ttl
        self._items: dict[str, tuple[float, Principal]] = {}
        self._seen: dict[str, float] = {}
        self._lock = threading.Lock()

    def get(self, key: str) -> Principal | None:
        h = hash_key(key)
        with self._lock:
            hit = self._items.get(h)
            if hit is None or hit[0] < time.monotonic():
                self._items.pop(h, None)
                return None
            return hit[1]

    def recently_verified(self, key: str) -> bool:
        """True when this process verified ``key`` within ``seen_ttl`` seconds."""
        h = hash_key(key)
        with self._lock:
            return self._seen.get(h, 0.0) >= time.monotonic()

    def put(self, key: str, principal: Principal) -> None:
        h = hash_key(key)
        now = time.monotonic()
        with self._lock:
            if len(self._items) >= self.size:
                self._items.clear()
            if len(self._seen) >= 16 * self.size:
                self._seen.clear()
            self._items[h] = (now + self.ttl, principal)
            self._seen[h] = now + self.seen_ttl

    def clear(self) -> None:
        """Forget the verified keys (after a revocation); the seen set stays."""
        with self._lock:
            self._items.clear()

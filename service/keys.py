"""API-key use cases (admin): issue and revoke keys in their own transactions.

The plaintext of a key exists only in the answer to its creation; the database keeps its
hash (service/auth.py). A revocation empties this process's key cache at once.
"""

from __future__ import annotations

from service.auth import AuthCache
from service.storage import repo
from service.storage.db import Database
from service.storage.models import ApiKey

__all__ = ["issue_key", "revoke_key"]


def issue_key(*, db: Database, name: str, role: str) -> tuple[ApiKey, str]:
    """A new key with ``role``; returns (row, plaintext key)."""
    with db.transaction() as s:
        return repo.create_api_key(session=s, name=name, role=role)


def revoke_key(*, db: Database, auth_cache: AuthCache, key_id: str) -> ApiKey | None:
    """Revoke a key (it stays listed with ``revoked_at``); None when there is no such key."""
    with db.transaction() as s:
        row = repo.revoke_api_key(session=s, key_id=key_id)
    if row is not None:
        auth_cache.clear()
    return row

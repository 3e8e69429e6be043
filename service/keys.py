"""API-key use cases (admin): issue and revoke keys in their own transactions.

The plaintext of a key exists only in the answer to its creation; the database keeps its
hash (service/auth.py). A revocation empties this process's key cache at once.
"""

from __future__ import annotations

from service.auth import AuthCache
from service.problems import ProblemError
from service.storage import repo
from service.storage.db import Database
from service.storage.models import ApiKey

__all__ = ["issue_key", "revoke_key"]


def issue_key(
    *, db: Database, name: str, role: str, station: str | None = None
) -> tuple[ApiKey, str]:
    """A new key with ``role``, bound to the registered station named ``station`` when given
    (422 when no station has that name); returns (row, plaintext key)."""
    with db.transaction() as s:
        station_id = None
        if station is not None:
            row = repo.get_station_by_name(session=s, name=station)
            if row is None:
                raise ProblemError(
                    422,
                    "validation",
                    "Request validation failed",
                    "invalid: station",
                    errors=[
                        {
                            "field": "station",
                            "pointer": "/station",
                            "message": f"no station named {station!r} is registered",
                        }
                    ],
                )
            station_id = row.id
        key_row, key = repo.create_api_key(session=s, name=name, role=role, station_id=station_id)
        s.refresh(key_row)
        return key_row, key


def revoke_key(*, db: Database, auth_cache: AuthCache, key_id: str) -> ApiKey | None:
    """Revoke a key (it stays listed with ``revoked_at``); None when there is no such key."""
    with db.transaction() as s:
        row = repo.revoke_api_key(session=s, key_id=key_id)
    if row is not None:
        auth_cache.clear()
    return row

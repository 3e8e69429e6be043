"""Shared token buckets in the database (the rate limiter's store when no Redis is configured).

One row per bucket (``rate_limit_buckets``). :func:`take_tokens` is one ``INSERT … ON
CONFLICT DO UPDATE … RETURNING`` that refills the bucket to ``now`` and takes whole tokens
from it, so concurrent processes never take the same token twice (PostgreSQL locks the row
for the statement; SQLite runs it inside the ``BEGIN IMMEDIATE`` of a write session). A
bucket without a row is full.
"""

from __future__ import annotations

import functools
from typing import Any

from sqlalchemy import Float, Integer, bindparam, case, cast, delete, func
from sqlalchemy.dialects.postgresql import insert as pg_insert
from sqlalchemy.dialects.sqlite import insert as sqlite_insert
from sqlalchemy.orm import Session

from service.storage.models import RateBucketRow

__all__ = ["delete_full_buckets", "take_tokens"]

_T = RateBucketRow.__table__


@functools.cache
def _take_statement(pg: bool) -> Any:
    """The UPSERT of :func:`take_tokens` for one dialect, built once (bind parameters)."""
    least: Any = func.least if pg else func.min  # SQLite's min/max of two arguments are scalar
    greatest: Any = func.greatest if pg else func.max
    now, rate, burst, want = (bindparam(n, type_=Float) for n in ("now", "rate", "burst", "want"))
    c = _T.c  # in ON CONFLICT DO UPDATE these name the row as it was
    avail = least(burst, c.tokens + greatest(0.0, now - c.updated_at) * rate)
    floor = func.floor(avail) if pg else cast(avail, Integer)  # avail >= 1 here: truncation
    taken = case((avail >= 1.0, least(want, floor)), else_=0.0)
    left = avail - taken
    at = greatest(c.updated_at, now)
    return (
        (pg_insert if pg else sqlite_insert)(_T)
        .values(
            bucket=bindparam("bucket"),
            taken=bindparam("first"),
            tokens=bindparam("first_left"),
            updated_at=now,
            full_at=bindparam("first_full"),
        )
        .on_conflict_do_update(
            index_elements=[c.bucket],
            set_={
                "taken": taken,
                "tokens": left,
                "updated_at": at,
                "full_at": at + (burst - left) / rate,
            },
        )
        .returning(c.taken, c.tokens)
    )


def take_tokens(
    *, session: Session, bucket: str, want: int, rate: float, burst: int, now: float
) -> tuple[int, float]:
    """Refill ``bucket`` (``rate`` tokens/s up to ``burst``) to ``now`` and take up to ``want``
    whole tokens; none when less than one is left.

    Parameters
    ----------
    want : int, >= 1
    rate : float, tokens per second, > 0
    burst : int, the bucket's capacity
    now : float, Unix seconds (a clock running behind the stored time refills nothing)

    Returns
    -------
    (taken, left) : tokens taken (0 = refused) and the tokens left in the bucket after it.
    """
    stmt = _take_statement(session.get_bind().dialect.name == "postgresql")
    first = float(min(want, burst))  # a new bucket starts full
    params = {"bucket": bucket, "now": now, "rate": rate, "burst": float(burst),
              "want": float(want), "first": first, "first_left": burst - first,
              "first_full": now + first / rate}  # fmt: skip
    got, tokens = session.execute(stmt, params).one()
    return int(got), float(tokens)


def delete_full_buckets(*, session: Session, now: float) -> int:
    """Delete the rows of buckets that are full again by ``now`` (no answer changes)."""
    result = session.execute(delete(RateBucketRow).where(RateBucketRow.full_at < now))
    return int(getattr(result, "rowcount", 0) or 0)

"""Rate limits: token buckets per API key, per client address and for failed authentications.

Each limit is a token bucket (``rate`` tokens/s, up to ``burst``) shared by every server
process of one deployment through a store: the database (table ``rate_limit_buckets``,
service/storage/rate_buckets.py) or Redis (one hash per bucket, changed by one Lua script).

The store stays off the hot path by **leasing**: a process takes up to ``lease`` tokens
(``burst // 20``, at least 1) from the shared bucket in one store call and spends them
locally; when the shared bucket is empty the process refuses locally until one token has
refilled (that wait is the ``Retry-After``), so even a flood of refused requests costs one
store call per bucket and process per refill interval. Properties:

* the shared bucket hands out every token once, so all processes together never admit more
  than ``burst + rate * t`` requests in any ``t`` seconds;
* a process may hold up to ``lease - 1`` unspent tokens, so a client at its limit may be
  refused by one process while another still holds a few: with ``W`` processes, up to
  ``(W - 1) * (lease - 1)`` fewer requests than the bucket allows (exact for bursts < 40);
* when the store fails, the process falls back to a local bucket of the same policy (per
  process limits) and counts ``jawqc_rate_limit_store_errors_total``; a broken store never
  refuses requests by itself.

Why leasing and not one store call per request: docs/decisions.md and docs/benchmarks.md.
"""

from __future__ import annotations

import hashlib
import logging
import math
import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import anyio.to_thread

from service.problems import ProblemError

if TYPE_CHECKING:
    from service.metrics import Metrics
    from service.settings import Settings
    from service.storage.db import Database

__all__ = [
    "BucketStore",
    "Decision",
    "MemoryBucketStore",
    "Policy",
    "RateLimiter",
    "RateLimits",
    "RedisBucketStore",
    "SqlBucketStore",
    "build_store",
    "client_address",
    "rate_limited",
]

_log = logging.getLogger("jawqc.service")
_LEASE_FRACTION = 20  # a lease is at most burst / 20 tokens
_SWEEP_SECONDS = 60.0  # how often a process deletes full buckets from the database


@dataclass(frozen=True, slots=True)
class Policy:
    """One limit: a token bucket of ``rate`` tokens/s up to ``burst``.

    ``name`` is the bucket family and the ``limit`` label in /metrics (``key``, ``client``,
    ``auth``); ``lease`` is how many tokens a process takes from the shared bucket at once.
    """

    name: str
    rate: float
    burst: int
    lease: int = 0

    def __post_init__(self) -> None:
        if not (self.rate > 0 and self.burst >= 1):
            raise ValueError(f"a rate limit needs rate > 0 and burst >= 1, got {self}")
        if self.lease <= 0:
            object.__setattr__(self, "lease", max(1, self.burst // _LEASE_FRACTION))


@dataclass(frozen=True, slots=True)
class Decision:
    """The answer for one request: allowed, or refused for ``retry_after`` seconds."""

    allowed: bool
    retry_after: float = 0.0


_ALLOWED = Decision(True)


@dataclass(frozen=True, slots=True)
class RateLimits:
    """The three limits of the service (None = that limit is off)."""

    key: Policy | None
    client: Policy | None
    auth: Policy | None

    @classmethod
    def from_settings(cls, s: Settings) -> RateLimits:
        def make(name: str, rate: float, burst: int) -> Policy | None:
            return Policy(name, rate, burst) if rate > 0 else None

        return cls(
            key=make("key", s.rate_limit_key_per_second, s.rate_limit_key_burst),
            client=make("client", s.rate_limit_client_per_second, s.rate_limit_client_burst),
            auth=make(
                "auth", s.rate_limit_auth_failures_per_second, s.rate_limit_auth_failures_burst
            ),
        )


class BucketStore(Protocol):
    """Where the shared buckets live."""

    def take(self, bucket: str, want: int, policy: Policy, now: float) -> tuple[int, float]:
        """Refill ``bucket`` to ``now`` (Unix s) and take up to ``want`` whole tokens (none when
        less than one is left); returns ``(taken, tokens left)``. Atomic across processes."""
        ...

    def close(self) -> None: ...


class MemoryBucketStore:
    """Buckets of this process only (the fallback when the shared store fails; tests)."""

    def __init__(self) -> None:
        self._items: dict[str, tuple[float, float]] = {}
        self._lock = threading.Lock()

    def take(self, bucket: str, want: int, policy: Policy, now: float) -> tuple[int, float]:
        with self._lock:
            if len(self._items) > 100_000:  # full buckets need no entry
                self._items.clear()
            tokens, at = self._items.get(bucket, (float(policy.burst), now))
            tokens = min(float(policy.burst), tokens + max(0.0, now - at) * policy.rate)
            taken = min(want, math.floor(tokens)) if tokens >= 1.0 else 0
            self._items[bucket] = (tokens - taken, max(at, now))
            return taken, tokens - taken

    def close(self) -> None:
        pass


class SqlBucketStore:
    """Buckets in the service database: one short write transaction per lease."""

    def __init__(self, db: Database) -> None:
        self.db = db
        self._next_sweep = 0.0

    def take(self, bucket: str, want: int, policy: Policy, now: float) -> tuple[int, float]:
        from service.storage import rate_buckets

        with self.db.transaction() as s:
            got = rate_buckets.take_tokens(
                session=s, bucket=bucket, want=want, rate=policy.rate, burst=policy.burst, now=now
            )
            if now >= self._next_sweep:
                self._next_sweep = now + _SWEEP_SECONDS
                rate_buckets.delete_full_buckets(session=s, now=now)
        return got

    def close(self) -> None:
        pass


_TAKE_LUA = """
local rate, burst = tonumber(ARGV[1]), tonumber(ARGV[2])
local now, want = tonumber(ARGV[3]), tonumber(ARGV[4])
local v = redis.call('HMGET', KEYS[1], 't', 'u')
local t, u = tonumber(v[1]), tonumber(v[2])
if t == nil or u == nil then t, u = burst, now end
if now > u then t, u = math.min(burst, t + (now - u) * rate), now end
local taken = 0
if t >= 1 then taken = math.min(want, math.floor(t)) end
t = t - taken
redis.call('HSET', KEYS[1], 't', string.format('%.17g', t), 'u', string.format('%.17g', u))
redis.call('PEXPIRE', KEYS[1], math.ceil((burst - t) / rate * 1000) + 1000)
return {taken, string.format('%.17g', t)}
"""


class RedisBucketStore:
    """Buckets in Redis: one hash ``<namespace>:<bucket>`` each, changed by one Lua script
    (atomic), expiring once full again."""

    def __init__(self, url: str, namespace: str) -> None:
        import redis

        self.namespace = namespace
        self._redis: Any = redis.Redis.from_url(url, socket_timeout=2.0, socket_connect_timeout=2.0)
        self._script = self._redis.register_script(_TAKE_LUA)

    def take(self, bucket: str, want: int, policy: Policy, now: float) -> tuple[int, float]:
        taken, left = self._script(
            keys=[f"{self.namespace}:{bucket}"],
            args=[repr(policy.rate), policy.burst, repr(now), want],
        )
        return int(taken), float(left)

    def close(self) -> None:
        self._redis.close()


def build_store(settings: Settings, db: Database) -> BucketStore:
    """Redis when configured (``JAWQC_REDIS_URL`` or a redis:// broker), else the database.

    Redis keys are namespaced by the deployment's database, so deployments (and test runs)
    sharing one Redis never share buckets."""
    url = settings.effective_redis_url
    if url is None:
        return SqlBucketStore(db)
    ident = f"{settings.effective_database_url}|{settings.database_schema or ''}"
    return RedisBucketStore(url, "jawqc:rl:" + hashlib.sha256(ident.encode()).hexdigest()[:12])


@dataclass(slots=True)
class _Pocket:
    tokens: int = 0  # leased from the shared bucket, not yet spent
    blocked_until: float = 0.0  # time.monotonic() before which the shared bucket is empty


@dataclass
class RateLimiter:
    """Decides requests against the shared buckets of ``store`` (see the module docstring).

    :meth:`hit` is the request-path entry (async: a store call runs in a worker thread);
    :meth:`blocked` only looks at what this process already knows and never spends a token.
    """

    store: BucketStore
    metrics: Metrics | None = None
    max_pockets: int = 50_000
    #: cap on every policy's lease (1 = one store call per request; benchmarks compare it)
    max_lease: int | None = None
    _pockets: dict[str, _Pocket] = field(default_factory=dict, init=False)
    _fallback: MemoryBucketStore = field(default_factory=MemoryBucketStore, init=False)
    _lock: threading.Lock = field(default_factory=threading.Lock, init=False)
    _last_error_log: float = field(default=0.0, init=False)

    def local(self, policy: Policy, ident: str) -> Decision | None:
        """A decision without the store (a leased token, or the shared bucket is known to be
        empty), else None."""
        with self._lock:
            p = self._pockets.get(f"{policy.name}:{ident}")
            if p is None:
                return None
            if p.tokens > 0:
                p.tokens -= 1
                return _ALLOWED
            wait = p.blocked_until - time.monotonic()
        return Decision(False, wait) if wait > 0 else None

    def take(self, policy: Policy, ident: str) -> Decision:
        """Lease tokens from the shared bucket and spend one (blocking: store I/O)."""
        bucket = f"{policy.name}:{ident}"
        want = policy.lease if self.max_lease is None else min(policy.lease, self.max_lease)
        try:
            taken, left = self.store.take(bucket, want, policy, time.time())
        except Exception:
            taken, left = self._fallback.take(bucket, want, policy, time.time())
            self._store_failed()
        with self._lock:
            if len(self._pockets) >= self.max_pockets:
                self._pockets.clear()  # dropping leased tokens only ever refuses more
            p = self._pockets.setdefault(bucket, _Pocket())
            if taken > 0:
                p.tokens += taken - 1
                p.blocked_until = 0.0
                return _ALLOWED
            wait = (1.0 - left) / policy.rate
            p.blocked_until = time.monotonic() + wait
        return Decision(False, wait)

    async def hit(self, policy: Policy, ident: str) -> Decision:
        """Spend one token of ``policy``'s bucket for ``ident`` (a refusal is counted)."""
        d = self.local(policy, ident)
        if d is None:
            d = await anyio.to_thread.run_sync(self.take, policy, ident)
        if not d.allowed:
            self._count(policy)
        return d

    def blocked(self, policy: Policy, ident: str) -> Decision | None:
        """The refusal when this process knows ``ident``'s bucket is empty, else None (nothing
        is spent; a refusal is counted)."""
        with self._lock:
            p = self._pockets.get(f"{policy.name}:{ident}")
            wait = 0.0 if p is None or p.tokens > 0 else p.blocked_until - time.monotonic()
        if wait <= 0:
            return None
        self._count(policy)
        return Decision(False, wait)

    def close(self) -> None:
        self.store.close()

    def _count(self, policy: Policy) -> None:
        if self.metrics is not None:
            self.metrics.rate_limited.labels(policy.name).inc()

    def _store_failed(self) -> None:
        if self.metrics is not None:
            self.metrics.rate_limit_store_errors.inc()
        now = time.monotonic()
        if now - self._last_error_log > 60:  # one line a minute, not one per request
            self._last_error_log = now
            _log.warning("rate-limit store failed; using per-process buckets", exc_info=True)


_WHAT = {
    "key": "requests of this API key",
    "client": "requests from this client address",
    "auth": "failed authentications from this client address",
}


def rate_limited(policy: Policy, decision: Decision) -> ProblemError:
    """The 429 problem for a refused request (``Retry-After`` in whole seconds, >= 1)."""
    seconds = max(1, math.ceil(decision.retry_after))
    return ProblemError(
        429,
        "rate-limited",
        "Too many requests",
        f"too many {_WHAT.get(policy.name, policy.name)} (limit {policy.rate:g}/s, burst "
        f"{policy.burst}); retry after {seconds} s",
        headers={"Retry-After": str(seconds)},
        rate_limit=policy.name,
        retry_after=seconds,
    )


def client_address(scope: Any) -> str:
    """The client address of an ASGI scope (uvicorn puts the proxied address there when
    ``FORWARDED_ALLOW_IPS`` trusts the proxy)."""
    client = scope.get("client")
    return str(client[0]) if client else "unknown"

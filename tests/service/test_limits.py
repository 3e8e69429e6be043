"""Request limits: streamed body caps, rate limits shared between apps, key revocation, CORS.

Every test runs the real app on SQLite and PostgreSQL (``backend``); "two apps sharing one
database" stand for two server processes (each app has its own key cache and its own leased
tokens, exactly like a uvicorn worker); tests/integration/test_serve_limits.py repeats the
essentials against two real ``jawqc serve`` processes. The Redis store runs against the local
Redis when it answers.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import AsyncIterator
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest
from sqlalchemy import func, select

from service.ratelimit import MemoryBucketStore, Policy, RateLimiter
from service.settings import Settings
from service.storage.models import RateBucketRow
from service.storage.rate_buckets import delete_full_buckets, take_tokens
from tests.service.conftest import Svc, install_class, make_settings, start

REDIS = "redis://127.0.0.1:6379/9"
SLOW = 0.001  # tokens/s: nothing refills during a test


def _redis_up() -> bool:
    try:
        import redis

        return bool(redis.Redis.from_url(REDIS, socket_connect_timeout=1).ping())
    except Exception:
        return False


def _pair(stack: ExitStack, settings: Settings) -> tuple[Svc, Svc]:
    """Two apps (two runtimes, key caches and limiters) on the same database."""
    a = stack.enter_context(contextmanager(start)(settings))
    b = stack.enter_context(contextmanager(start)(settings))
    b.keys = a.keys
    return a, b


def _asgi_post(svc: Svc, path: str, body: AsyncIterator[bytes], headers: dict[str, str]) -> Any:
    """POST a streamed (chunked, no Content-Length) body straight into the ASGI app."""

    async def go() -> httpx.Response:
        transport = httpx.ASGITransport(app=svc.client.app)
        async with httpx.AsyncClient(transport=transport, base_url="http://t") as c:
            return await c.post(path, content=body, headers=headers)

    return asyncio.run(go())


# --- body caps (issue 11 item 4) ----------------------------------------------------------


def test_chunked_json_body_over_the_cap_is_413_as_soon_as_it_passes(settings_factory: Any) -> None:
    for svc in start(settings_factory(max_json_bytes=1000)):
        sent = 0

        async def big() -> AsyncIterator[bytes]:
            nonlocal sent
            yield b'{"name": "'
            for _ in range(400):  # 100 kB in 256-byte chunks
                sent += 1
                yield b"x" * 256
            yield b'"}'

        h = svc.h("engineer") | {"Content-Type": "application/json"}
        r = _asgi_post(svc, "/v1/parts", big(), h)
        assert "content-length" not in {k.lower() for k in r.request.headers}
        assert r.status_code == 413, r.text
        doc = r.json()
        assert doc["type"] == "urn:jawqc:problem:payload-too-large" and doc["limit"] == 1000
        assert r.headers["content-type"] == "application/problem+json"
        assert sent <= 5  # answered at the chunk that passed 1000 bytes, the rest never read

        async def small() -> AsyncIterator[bytes]:
            for part in (b'{"name": ', b'"chunked"}'):
                yield part

        assert _asgi_post(svc, "/v1/parts", small(), h).status_code == 201
        names = [p["name"] for p in svc.client.get("/v1/parts", headers=svc.h()).json()["data"]]
        assert names == ["chunked"]
        text = svc.client.get("/metrics").text
        assert 'route="unmatched",status="413"' in text or 'route="/v1/parts",status="413"' in text


def test_the_upload_keeps_its_larger_cap_for_chunked_bodies(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    cap = len(seed_scan) + 100
    for svc in start(settings_factory(max_json_bytes=1000, max_upload_bytes=cap)):
        rev = install_class(svc.runtime, seed_tclass)
        q = f"?class_revision={rev}&side=right&format=ply"
        h = svc.h("operator") | {"Content-Type": "application/octet-stream"}

        def chunks(data: bytes) -> AsyncIterator[bytes]:
            async def gen() -> AsyncIterator[bytes]:
                for i in range(0, len(data), 8192):
                    yield data[i : i + 8192]

            return gen()

        r = _asgi_post(svc, "/v1/inspections" + q, chunks(seed_scan), h)
        assert r.status_code == 201, r.text  # far above the JSON cap, within the upload cap
        r = _asgi_post(svc, "/v1/inspections" + q, chunks(seed_scan + b"\0" * 200), h)
        assert r.status_code == 413 and r.json()["limit"] == cap
        assert r.json()["detail"] == f"uploads are limited to {cap} bytes"
        assert list(svc.runtime.blobs.tmp.iterdir()) == []  # the refused upload left nothing


# --- rate limits (issue 11 item 13) ---------------------------------------------------------


def test_500_bad_keys_in_a_row_are_cut_off_after_the_failure_burst(settings_factory: Any) -> None:
    s = settings_factory(rate_limit_auth_failures_per_second=SLOW)  # default burst: 60
    burst = s.rate_limit_auth_failures_burst
    for svc in start(s):
        assert svc.client.get("/v1/parts", headers=svc.h("operator")).status_code == 200
        codes = [
            svc.client.get("/v1/parts", headers={"X-API-Key": f"jawqc_{i:012x}_nope"}).status_code
            for i in range(500)
        ]
        assert codes == [401] * burst + [429] * (500 - burst)
        r = svc.client.get("/v1/parts", headers={"X-API-Key": "jawqc_000000000000_nope"})
        assert r.status_code == 429 and r.json()["type"] == "urn:jawqc:problem:rate-limited"
        assert r.json()["rate_limit"] == "auth" and int(r.headers["Retry-After"]) > 900
        assert r.headers["content-type"] == "application/problem+json"
        # a key this process verified before keeps working; a never-seen key waits
        assert svc.client.get("/v1/parts", headers=svc.h("operator")).status_code == 200
        assert svc.client.get("/v1/parts").status_code == 429  # no key at all: also a failure
        text = svc.client.get("/metrics").text
        assert f'jawqc_rate_limited_total{{limit="auth"}} {500 - burst + 2}.0' in text
        assert 'jawqc_rate_limited_total{limit="key"} 0.0' in text


def test_a_batch_of_500_uploads_is_not_throttled_by_the_defaults(tmp_path: Path) -> None:
    """SQLite only (the limits are the same code on every store; this one is about the
    default figures)."""
    for svc in start(make_settings(tmp_path, "sqlite", job_workers=0)[0]):
        h = svc.h("operator") | {"Content-Type": "application/octet-stream"}
        codes = {
            svc.client.post(
                "/v1/inspections?class_revision=nope&side=right&format=xyz",
                content=b"0 0 0\n",
                headers=h,
            ).status_code
            for _ in range(500)
        }
        assert codes == {422}  # each upload reached the route (an unknown class), none got 429


def test_key_limit_holds_across_two_apps_sharing_the_database(settings_factory: Any) -> None:
    s = settings_factory(rate_limit_key_burst=20, rate_limit_key_per_second=SLOW)
    with ExitStack() as stack:
        a, b = _pair(stack, s)
        codes = [
            (a if i % 2 else b).client.get("/v1/parts", headers=a.h("operator")).status_code
            for i in range(30)
        ]
        assert codes.count(200) == 20 and codes[20:] == [429] * 10  # one bucket, not two
        r = b.client.get("/v1/parts", headers=a.h("operator"))
        assert r.json()["rate_limit"] == "key" and int(r.headers["Retry-After"]) >= 1
        assert a.client.get("/v1/parts", headers=a.h("engineer")).status_code == 200  # own bucket
        with a.runtime.db.session() as session:
            assert session.scalar(select(func.count()).select_from(RateBucketRow)) >= 2


def test_client_limit_spares_the_operations_endpoints(settings_factory: Any) -> None:
    s = settings_factory(rate_limit_client_burst=5, rate_limit_client_per_second=SLOW)
    with ExitStack() as stack:
        a, b = _pair(stack, s)
        codes = [(a, b)[i % 2].client.get("/").status_code for i in range(8)]
        assert codes == [200] * 5 + [429] * 3
        r = a.client.get("/v1/parts", headers=a.h())
        assert r.status_code == 429 and r.json()["rate_limit"] == "client"
        assert r.headers["X-Request-ID"] and r.headers["Retry-After"]
        for path in ("/healthz", "/readyz", "/metrics"):
            assert {a.client.get(path).status_code for _ in range(10)} == {200}
        assert 'jawqc_rate_limited_total{limit="client"} 2.0' in a.client.get("/metrics").text


def test_revoked_key_is_refused_by_the_other_app_within_one_second(settings_factory: Any) -> None:
    with ExitStack() as stack:
        a, b = _pair(stack, settings_factory())
        created = a.client.post("/v1/api-keys", json={"name": "st", "role": "operator"},
                                headers=a.h()).json()  # fmt: skip
        h = {"X-API-Key": created["key"]}
        assert b.client.get("/v1/parts", headers=h).status_code == 200  # verified and cached in b
        assert a.client.delete(f"/v1/api-keys/{created['id']}", headers=a.h()).status_code == 200
        t0 = time.monotonic()
        assert a.client.get("/v1/parts", headers=h).status_code == 401  # at once where revoked
        while b.client.get("/v1/parts", headers=h).status_code == 200:
            assert time.monotonic() - t0 < 1.0, "the other app still accepts the revoked key"
            time.sleep(0.02)
        assert b.client.get("/v1/parts", headers=h).status_code == 401


@pytest.mark.skipif(not _redis_up(), reason="Redis at 127.0.0.1:6379 is not answering")
def test_buckets_live_in_redis_when_configured(settings_factory: Any) -> None:
    s = settings_factory(
        redis_url=REDIS, rate_limit_key_burst=10, rate_limit_key_per_second=SLOW,
        rate_limit_auth_failures_burst=3, rate_limit_auth_failures_per_second=SLOW,
    )  # fmt: skip
    with ExitStack() as stack:
        a, b = _pair(stack, s)
        codes = [
            (a, b)[i % 2].client.get("/v1/parts", headers=a.h()).status_code for i in range(14)
        ]
        assert codes == [200] * 10 + [429] * 4
        bad = {"X-API-Key": "jawqc_000000000000_nope"}
        codes = [(a, b)[i % 2].client.get("/v1/parts", headers=bad).status_code for i in range(6)]
        assert codes == [401] * 3 + [429] * 3
        with a.runtime.db.session() as session:  # nothing in the database
            assert session.scalar(select(func.count()).select_from(RateBucketRow)) == 0
        assert "jawqc_rate_limit_store_errors_total 0.0" in a.client.get("/metrics").text


def test_a_broken_store_falls_back_to_per_process_buckets(settings_factory: Any) -> None:
    """A Redis that refuses connections: requests are still served, limits hold per process
    and the failures are counted."""
    s = settings_factory(redis_url="redis://127.0.0.1:1/0", rate_limit_key_burst=5,
                         rate_limit_key_per_second=SLOW)  # fmt: skip
    for svc in start(s):
        codes = [svc.client.get("/v1/parts", headers=svc.h()).status_code for _ in range(7)]
        assert codes == [200] * 5 + [429] * 2
        text = svc.client.get("/metrics").text
        errors = [
            ln for ln in text.splitlines() if ln.startswith("jawqc_rate_limit_store_errors_total")
        ]
        assert errors and float(errors[0].split()[-1]) >= 1


def test_limits_can_be_switched_off(settings_factory: Any) -> None:
    s = settings_factory(rate_limit_key_per_second=0, rate_limit_client_per_second=0,
                         rate_limit_auth_failures_per_second=0, rate_limit_key_burst=1,
                         rate_limit_client_burst=1, rate_limit_auth_failures_burst=1)  # fmt: skip
    for svc in start(s):
        assert svc.runtime.limits.key is None and svc.runtime.limits.client is None
        assert {svc.client.get("/v1/parts", headers=svc.h()).status_code for _ in range(5)} == {200}
        bad = {"X-API-Key": "jawqc_000000000000_nope"}
        assert {svc.client.get("/v1/parts", headers=bad).status_code for _ in range(5)} == {401}


# --- the buckets themselves -----------------------------------------------------------------


def test_take_tokens_refills_and_never_overdraws(settings_factory: Any) -> None:
    for svc in start(settings_factory()):
        db = svc.runtime.db

        def take(want: int, now: float, db: Any = db) -> tuple[int, float]:
            with db.transaction() as session:
                return take_tokens(session=session, bucket="t:x", want=want, rate=2.0, burst=10,
                                   now=now)  # fmt: skip

        assert take(4, 100.0) == (4, 6.0)  # a new bucket starts full
        assert take(10, 100.0) == (6, 0.0)  # never more than is there
        assert take(1, 100.2) == (0, pytest.approx(0.4))  # less than one token: refused
        assert take(3, 101.0) == (2, pytest.approx(0.0))  # 2 tokens/s refilled
        assert take(1, 99.0) == (0, pytest.approx(0.0))  # a clock behind refills nothing
        assert take(50, 1000.0) == (10, 0.0)  # refill stops at the burst
        with db.transaction() as session:
            assert delete_full_buckets(session=session, now=1004.0) == 0  # full at 1005
            assert delete_full_buckets(session=session, now=1006.0) == 1
        assert take(1, 1006.0) == (1, 9.0)


def test_leases_spend_locally_and_refuse_locally_until_refilled() -> None:
    class Counting(MemoryBucketStore):
        calls = 0

        def take(self, bucket: str, want: int, policy: Policy, now: float) -> tuple[int, float]:
            Counting.calls += 1
            return super().take(bucket, want, policy, now)

    limiter = RateLimiter(Counting())
    policy = Policy("key", rate=SLOW, burst=200)
    assert policy.lease == 10

    async def run(n: int) -> list[bool]:
        return [(await limiter.hit(policy, "k")).allowed for _ in range(n)]

    results = asyncio.run(run(300))
    assert results == [True] * 200 + [False] * 100
    assert Counting.calls == 21  # 20 leases of 10, then one refusal remembered locally
    refused = limiter.blocked(policy, "k")
    assert refused is not None and refused.retry_after > 900  # 1 token at 0.001/s
    with pytest.raises(ValueError):
        Policy("key", rate=0, burst=5)


# --- CORS -----------------------------------------------------------------------------------


def test_no_cors_headers_are_sent(svc: Svc) -> None:
    """CORS is off (there is no CORS configuration): browsers on other origins get no grant."""
    origin = {"Origin": "https://elsewhere.example"}
    pre = svc.client.options(
        "/v1/parts",
        headers=origin | {"Access-Control-Request-Method": "GET",
                          "Access-Control-Request-Headers": "x-api-key"},
    )  # fmt: skip
    responses = [
        pre,
        svc.client.get("/v1/parts", headers=origin | svc.h()),
        svc.client.get("/", headers=origin),
    ]
    for r in responses:
        assert not [k for k in r.headers if k.lower().startswith("access-control-")], r.headers
    assert pre.status_code in (401, 405)

"""Limits over real HTTP: two ``jawqc serve`` processes on one data directory (SQLite).

Streamed (chunked) bodies are cut off by the body caps as they arrive; the rate limits and
a key revocation hold across the two processes. Each test talks from its own loopback
address (127.0.0.x), so the per-client buckets of one test never touch another's.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest

from service.runtime import Runtime
from service.settings import Settings
from service.storage import repo
from tests.integration.test_serve_e2e import _free_port, _stop, _wait_ready

ROOT = Path(__file__).resolve().parents[2]
JSON_CAP = 1000
UPLOAD_CAP = 2_000_000


@dataclass
class Pair:
    bases: tuple[str, str]
    admin: str
    operator: str
    victim: str
    victim_id: str

    def client(self, source: str) -> httpx.Client:
        return httpx.Client(transport=httpx.HTTPTransport(local_address=source), timeout=30)


@pytest.fixture(scope="module")
def pair(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Pair]:
    tmp = tmp_path_factory.mktemp("serve-limits")
    env = {
        "JAWQC_DATA_DIR": str(tmp / "var"),
        "JAWQC_SEED": "false",
        "JAWQC_JOB_WORKERS": "0",
        "JAWQC_LOG_LEVEL": "WARNING",
        "JAWQC_MAX_JSON_BYTES": str(JSON_CAP),
        "JAWQC_MAX_UPLOAD_BYTES": str(UPLOAD_CAP),
        "JAWQC_RATE_LIMIT_KEY_BURST": "30",
        "JAWQC_RATE_LIMIT_KEY_PER_SECOND": "0.001",
        "JAWQC_RATE_LIMIT_AUTH_FAILURES_BURST": "10",
        "JAWQC_RATE_LIMIT_AUTH_FAILURES_PER_SECOND": "0.001",
    }
    rt = Runtime(Settings(data_dir=tmp / "var", seed=False, job_workers=0))
    rt.prepare(announce=False)  # migrate and create the keys before the servers start
    with rt.db.transaction() as s:
        _, operator = repo.create_api_key(session=s, name="station", role="operator")
        victim_row, victim = repo.create_api_key(session=s, name="to revoke", role="operator")
        victim_id = victim_row.id
    rt.db.dispose()
    exe = Path(sys.executable).with_name("jawqc")
    procs, bases = [], []
    base_env = {k: v for k, v in os.environ.items() if not k.startswith("JAWQC_")}
    try:
        for i in range(2):
            port = _free_port()
            log = tmp / f"serve{i}.log"
            with open(log, "wb") as out:
                procs.append(
                    subprocess.Popen(
                        [str(exe), "serve"],
                        cwd=ROOT,
                        env=base_env | env | {"JAWQC_PORT": str(port)},
                        stdout=out,
                        stderr=subprocess.STDOUT,
                    )
                )
            bases.append(f"http://127.0.0.1:{port}")
        for proc, base, i in zip(procs, bases, range(2), strict=True):
            _wait_ready(proc, base, tmp / f"serve{i}.log")
        yield Pair((bases[0], bases[1]), rt.bootstrap_key or "", operator, victim, victim_id)
    finally:
        for proc in procs:
            _stop(proc)


def test_chunked_bodies_are_cut_off_at_the_caps(pair: Pair) -> None:
    sent = 0

    def stream(head: bytes, n: int) -> Iterator[bytes]:
        nonlocal sent
        sent = 0
        yield head
        for _ in range(n):  # n x 64 KiB, no Content-Length (Transfer-Encoding: chunked)
            sent += 1
            yield b"x" * 65536

    base = pair.bases[0]
    with pair.client("127.0.0.11") as c:
        h = {"X-API-Key": pair.admin, "Content-Type": "application/json"}
        r = c.post(f"{base}/v1/parts", content=stream(b'{"name": "', 1024), headers=h)
        assert r.request.headers["transfer-encoding"] == "chunked"
        assert r.status_code == 413 and r.json()["limit"] == JSON_CAP, r.text
        assert r.headers["content-type"] == "application/problem+json"
        assert sent < 1024  # answered while the client was still sending 64 MiB
        ok = c.post(f"{base}/v1/parts", content=iter([b'{"name":', b' "ok"}']), headers=h)
        assert ok.status_code == 201, ok.text
        q = "?class_revision=x&side=right&format=xyz"
        h = {"X-API-Key": pair.admin, "Content-Type": "application/octet-stream"}
        r = c.post(f"{base}/v1/inspections{q}", content=stream(b"", 1024), headers=h)
        assert (
            r.status_code == 413
            and r.json()["detail"] == f"uploads are limited to {UPLOAD_CAP} bytes"
        )
        assert sent < 1024
        assert c.get(f"{base}/v1/parts", headers=h).json()["count"] == 1  # still serving


def test_failed_authentications_share_one_bucket_across_servers(pair: Pair) -> None:
    with pair.client("127.0.0.12") as c:
        codes = [
            c.get(f"{pair.bases[i % 2]}/v1/parts", headers={"X-API-Key": f"jawqc_{i:012x}_no"}).status_code
            for i in range(40)
        ]  # fmt: skip
    assert codes == [401] * 10 + [429] * 30  # burst 10 in all, not 10 per server


def test_key_limit_holds_across_servers(pair: Pair) -> None:
    with pair.client("127.0.0.13") as c:
        answers = [
            c.get(f"{pair.bases[i % 2]}/v1/parts", headers={"X-API-Key": pair.operator})
            for i in range(40)
        ]
    codes = [r.status_code for r in answers]
    assert codes == [200] * 30 + [429] * 10
    assert answers[-1].json()["type"] == "urn:jawqc:problem:rate-limited"
    assert int(answers[-1].headers["Retry-After"]) >= 1


def test_a_revocation_reaches_the_other_server_within_one_second(pair: Pair) -> None:
    a, b = pair.bases
    h = {"X-API-Key": pair.victim}
    with pair.client("127.0.0.14") as c:
        assert c.get(f"{b}/v1/parts", headers=h).status_code == 200  # verified and cached in b
        r = c.delete(f"{a}/v1/api-keys/{pair.victim_id}", headers={"X-API-Key": pair.admin})
        assert r.status_code == 200 and r.json()["revoked_at"]
        t0 = time.monotonic()
        while (code := c.get(f"{b}/v1/parts", headers=h).status_code) == 200:
            assert time.monotonic() - t0 < 1.0, "the other server still accepts the revoked key"
            time.sleep(0.05)
        assert code == 401 and c.get(f"{a}/v1/parts", headers=h).status_code == 401

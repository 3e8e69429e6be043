"""Every route x every role: 401 without a key, 403 below the route's role, else served.

The table below is the access policy of DESIGN.md §6 / issue 5; the test fails when a
route exists that the table does not list (so new routes must state their role).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from service.auth import ROLES, role_at_least
from tests.service.conftest import Svc, start

X = "00000000-0000-0000-0000-000000000000"
POLICY: dict[tuple[str, str], str | None] = {
    ("GET", "/healthz"): None,
    ("GET", "/readyz"): None,
    ("GET", "/metrics"): None,
    ("GET", "/"): None,
    ("GET", "/v1/parts"): "operator",
    ("POST", "/v1/parts"): "engineer",
    ("GET", "/v1/parts/{part_id}"): "operator",
    ("GET", "/v1/designs"): "operator",
    ("POST", "/v1/designs"): "engineer",
    ("GET", "/v1/designs/{design_id}"): "operator",
    ("POST", "/v1/design-syntheses"): "engineer",
    ("GET", "/v1/design-syntheses/{synthesis_id}"): "engineer",
    ("GET", "/v1/tolerance-classes"): "operator",
    ("POST", "/v1/tolerance-classes"): "engineer",
    ("GET", "/v1/tolerance-classes/{revision}"): "operator",
    ("GET", "/v1/tolerance-classes/{revision}/toppling-graph.svg"): "operator",
    ("GET", "/v1/tolerance-classes/{revision}/figure.svg"): "operator",
    ("GET", "/v1/tolerance-classes/{revision}/supersession"): "operator",
    ("POST", "/v1/admissibility-checks"): "operator",
    ("GET", "/v1/inspections"): "operator",
    ("POST", "/v1/inspections"): "operator",
    ("GET", "/v1/inspections/{inspection_id}"): "operator",
    ("GET", "/v1/inspections/{inspection_id}/scan"): "operator",
    ("GET", "/v1/inspections/{inspection_id}/overlay.svg"): "operator",
    ("GET", "/v1/inspections/{inspection_id}/report.pdf"): "operator",
    ("GET", "/v1/inspections/{inspection_id}/report.csv"): "operator",
    ("GET", "/v1/inspections/{inspection_id}/report.qif"): "operator",
    ("POST", "/v1/batches"): "operator",
    ("GET", "/v1/batches"): "operator",
    ("GET", "/v1/batches/{batch_id}"): "operator",
    ("GET", "/v1/batches/{batch_id}/report.csv"): "operator",
    ("GET", "/v1/batches/{batch_id}/report.pdf"): "operator",
    ("GET", "/v1/batches/{batch_id}/report.json"): "operator",
    ("GET", "/v1/tolerance-classes/{revision}/spc.json"): "operator",
    ("GET", "/v1/tolerance-classes/{revision}/spc.csv"): "operator",
    ("GET", "/v1/tolerance-classes/{revision}/spc.pdf"): "operator",
    ("GET", "/v1/designs/{design_id}/spc.json"): "operator",
    ("GET", "/v1/designs/{design_id}/spc.csv"): "operator",
    ("GET", "/v1/designs/{design_id}/spc.pdf"): "operator",
    ("GET", "/v1/stations"): "operator",
    ("POST", "/v1/stations"): "engineer",
    ("GET", "/v1/stations/{station_id}"): "operator",
    ("PATCH", "/v1/stations/{station_id}"): "engineer",
    ("GET", "/v1/jobs"): "operator",
    ("GET", "/v1/jobs/{job_id}"): "operator",
    ("GET", "/v1/api-keys"): "admin",
    ("POST", "/v1/api-keys"): "admin",
    ("DELETE", "/v1/api-keys/{key_id}"): "admin",
    ("GET", "/v1/webhooks"): "admin",
    ("POST", "/v1/webhooks"): "admin",
    ("GET", "/v1/webhooks/{webhook_id}"): "admin",
    ("PATCH", "/v1/webhooks/{webhook_id}"): "admin",
    ("DELETE", "/v1/webhooks/{webhook_id}"): "admin",
    ("GET", "/v1/webhooks/{webhook_id}/deliveries"): "admin",
    ("GET", "/v1/webhooks/{webhook_id}/deliveries/{delivery_id}"): "admin",
    ("POST", "/v1/webhooks/{webhook_id}/deliveries/{delivery_id}/redeliver"): "admin",
}


@pytest.fixture
def svc(settings_factory: Any) -> Iterator[Svc]:
    """The app with room for two failed authentications per protected route (the
    auth-failure limit itself is tested in test_limits.py)."""
    yield from start(settings_factory(rate_limit_auth_failures_burst=1000))


def _routes(svc: Svc) -> set[tuple[str, str]]:
    spec = svc.client.app.openapi()  # type: ignore[attr-defined]
    ops = {(m.upper(), p) for p, item in spec["paths"].items() for m in item}
    return ops | {("GET", "/")}


def test_policy_covers_every_route(svc: Svc) -> None:
    assert _routes(svc) == set(POLICY)


def test_protected_operations_declare_security(svc: Svc) -> None:
    spec = svc.client.app.openapi()  # type: ignore[attr-defined]
    for (method, path), role in POLICY.items():
        if path == "/":
            continue
        op = spec["paths"][path][method.lower()]
        assert bool(op.get("security")) == (role is not None), (method, path)


def test_auth_matrix(svc: Svc) -> None:
    for who in (None, "bad", *ROLES):
        headers = (
            {}
            if who is None
            else {"X-API-Key": "jawqc_000000000000_nope" if who == "bad" else svc.keys[who]}
        )
        for (method, path), role in POLICY.items():
            url = path.format(
                part_id=X,
                design_id=X,
                revision="0" * 64,
                inspection_id=X,
                job_id=X,
                key_id=X,
                webhook_id=X,
                delivery_id=X,
                batch_id=X,
                station_id=X,
                synthesis_id=X,
            )
            r = svc.client.request(
                method, url, headers=headers, json={} if method == "POST" else None
            )
            got = r.status_code
            if role is None:
                assert got not in (401, 403), (method, path, who, got)
            elif who in (None, "bad"):
                assert got == 401, (method, path, who, got)
                assert r.headers["content-type"].startswith("application/problem+json")
                assert r.json()["type"] == "urn:jawqc:problem:unauthenticated"
                assert "WWW-Authenticate" in r.headers
            elif not role_at_least(who, role):  # type: ignore[arg-type]
                assert got == 403, (method, path, who, got)
                assert r.json()["type"] == "urn:jawqc:problem:forbidden"
            else:
                assert got not in (401, 403), (method, path, who, got)


def test_bearer_header_and_revoked_key(svc: Svc) -> None:
    c = svc.client
    key = svc.keys["operator"]
    assert c.get("/v1/parts", headers={"Authorization": f"Bearer {key}"}).status_code == 200
    keys = c.get("/v1/api-keys", headers=svc.h()).json()["data"]
    op = next(k for k in keys if k["role"] == "operator")
    assert "key" not in op and "key_hash" not in op
    assert c.delete(f"/v1/api-keys/{op['id']}", headers=svc.h()).json()["revoked_at"]
    assert c.get("/v1/parts", headers={"X-API-Key": key}).status_code == 401


def test_admin_creates_key_shown_once(svc: Svc) -> None:
    c = svc.client
    r = c.post("/v1/api-keys", json={"name": "line 3", "role": "engineer"}, headers=svc.h())
    assert r.status_code == 201
    new = r.json()["key"]
    assert c.post("/v1/parts", json={"name": "px"}, headers={"X-API-Key": new}).status_code == 201
    listed = c.get(r.headers["Location"].rsplit("/", 1)[0], headers=svc.h()).json()["data"]
    assert all(new not in str(k) for k in listed)
    bad = c.post("/v1/api-keys", json={"name": "x", "role": "root"}, headers=svc.h())
    assert bad.status_code == 422 and bad.json()["errors"][0]["field"] == "role"

"""Webhooks through the app: admin routes, signed deliveries to a real receiver on
127.0.0.1 (verified with the independent ``standardwebhooks`` package), retries, 410,
redelivery, leases, a restart — on SQLite and PostgreSQL."""

from __future__ import annotations

import datetime as dt
import itertools
import threading
import time
from collections.abc import Iterator
from typing import Any

import pytest
from sqlalchemy import func, select

from service.storage import repo
from service.storage.models import WebhookDeliveryRow, utcnow
from service.webhooks.delivery import SenderConfig, WebhookSender
from service.webhooks.events import enqueue_event
from service.webhooks.ssrf import AllowList
from tests.service.conftest import Svc, start
from tests.service.webhook_receiver import Answer, Receiver, verified

FAST: dict[str, Any] = {
    "webhook_allow": "127.0.0.1/32",
    "webhook_poll_seconds": 0.05,
    "webhook_retry_base_seconds": 0.2,
    "webhook_retry_max_seconds": 1.0,
    "webhook_timeout_seconds": 3.0,
    "webhook_connect_timeout_seconds": 1.0,
}
EVENTS = ["inspection.completed", "inspection.rejected"]


@pytest.fixture
def wsvc(settings_factory: Any) -> Iterator[Svc]:
    yield from start(settings_factory(**FAST))


@pytest.fixture
def receiver() -> Iterator[Receiver]:
    with Receiver() as r:
        yield r


def register(svc: Svc, url: str, events: list[str] = EVENTS, **kw: Any) -> dict[str, Any]:
    r = svc.client.post("/v1/webhooks", json={"url": url, "events": events, **kw}, headers=svc.h())
    assert r.status_code == 201, r.text
    return dict(r.json())


def emit(svc: Svc, type: str = "inspection.completed", **data: Any) -> list[str]:
    """An event committed the way an event source does it: in its own transaction."""
    with svc.runtime.db.transaction() as s:
        rows = enqueue_event(session=s, type=type, data={"inspection_id": "i-1", **data})
        return [r.id for r in rows]


def delivery(svc: Svc, hook_id: str, delivery_id: str) -> dict[str, Any]:
    r = svc.client.get(f"/v1/webhooks/{hook_id}/deliveries/{delivery_id}", headers=svc.h())
    assert r.status_code == 200, r.text
    return dict(r.json())


def wait_state(svc: Svc, hook_id: str, delivery_id: str, state: str, timeout: float = 15.0) -> dict[str, Any]:  # fmt: skip
    deadline = time.monotonic() + timeout
    while True:
        d = delivery(svc, hook_id, delivery_id)
        if d["state"] == state:
            return d
        assert time.monotonic() < deadline, d
        time.sleep(0.05)


# --- the admin routes -------------------------------------------------------------------------


def test_register_returns_the_secret_once_in_standard_form(wsvc: Svc, receiver: Receiver) -> None:
    from standardwebhooks import Webhook

    r = wsvc.client.post(
        "/v1/webhooks",
        json={"url": receiver.url, "events": EVENTS + EVENTS[:1], "description": "MES line 2"},
        headers=wsvc.h(),
    )
    assert r.status_code == 201, r.text
    body = r.json()
    assert r.headers["location"] == f"/v1/webhooks/{body['id']}"
    assert body["secret"].startswith("whsec_") and Webhook(body["secret"])
    assert body["events"] == EVENTS and body["enabled"] is True  # duplicates dropped
    one = wsvc.client.get(f"/v1/webhooks/{body['id']}", headers=wsvc.h()).json()
    listed = wsvc.client.get("/v1/webhooks", headers=wsvc.h()).json()
    assert "secret" not in one and "secret" not in str(listed)
    assert listed["count"] == 1 and listed["data"][0] == one
    assert one["description"] == "MES line 2" and one["links"]["deliveries"].endswith("/deliveries")


@pytest.mark.parametrize("role", ["operator", "engineer"])
def test_webhooks_are_admin_only(wsvc: Svc, receiver: Receiver, role: str) -> None:
    payload = {"url": receiver.url, "events": EVENTS}
    assert wsvc.client.post("/v1/webhooks", json=payload, headers=wsvc.h(role)).status_code == 403
    assert wsvc.client.get("/v1/webhooks", headers=wsvc.h(role)).status_code == 403
    assert wsvc.client.get("/v1/webhooks", headers=wsvc.h(None)).status_code == 401


def test_unknown_or_missing_events_are_422_naming_the_field(wsvc: Svc, receiver: Receiver) -> None:
    for events in (["inspection.finished"], []):
        r = wsvc.client.post(
            "/v1/webhooks", json={"url": receiver.url, "events": events}, headers=wsvc.h()
        )
        assert r.status_code == 422
        assert r.json()["type"] == "urn:jawqc:problem:validation"
        assert any(e["field"].startswith("events") for e in r.json()["errors"]), r.json()
    # the batch event is accepted now, before batches exist
    assert register(wsvc, receiver.url, ["batch.completed"])["events"] == ["batch.completed"]


@pytest.mark.parametrize(
    ("url", "reason"),
    [
        ("ftp://example.com/hook", "scheme 'ftp' is not allowed"),
        ("http://127.0.0.2:8080/hook", "127.0.0.2 is loopback"),
        ("http://169.254.169.254/latest/meta-data", "169.254.169.254 is link-local"),
        ("http://10.1.2.3/mes", "10.1.2.3 is private"),
        ("http://[::1]/hook", "::1 is loopback"),
        ("http://[::ffff:192.168.0.1]/hook", "is private"),
        ("http://0.0.0.0:8000/", "0.0.0.0 is unspecified"),
        ("http://admin:pw@example.com/", "credentials"),
    ],
)
def test_refused_urls_are_422_naming_the_reason(wsvc: Svc, url: str, reason: str) -> None:
    r = wsvc.client.post("/v1/webhooks", json={"url": url, "events": EVENTS}, headers=wsvc.h())
    assert r.status_code == 422, r.text
    doc = r.json()
    assert doc["type"] == "urn:jawqc:problem:webhook-url-refused"
    assert doc["errors"][0]["field"] == "url" and reason in doc["errors"][0]["message"]
    assert reason in doc["detail"]
    assert wsvc.client.get("/v1/webhooks", headers=wsvc.h()).json()["count"] == 0


def test_the_allow_list_admits_a_factory_network(settings_factory: Any) -> None:
    for svc in start(settings_factory(webhook_allow="10.20.0.0/16")):
        assert register(svc, "http://10.20.3.4:8080/mes")["url"] == "http://10.20.3.4:8080/mes"
        r = svc.client.post(
            "/v1/webhooks", json={"url": "http://10.21.0.1/", "events": EVENTS}, headers=svc.h()
        )
        assert r.status_code == 422 and "10.21.0.1 is private" in r.json()["detail"]


def test_patch_and_delete(wsvc: Svc, receiver: Receiver) -> None:
    hook = register(wsvc, receiver.url)
    path = f"/v1/webhooks/{hook['id']}"
    r = wsvc.client.patch(
        path, json={"events": ["batch.completed"], "description": "nightly"}, headers=wsvc.h()
    )
    assert r.status_code == 200, r.text
    assert r.json()["events"] == ["batch.completed"] and r.json()["url"] == receiver.url
    assert r.json()["description"] == "nightly" and "secret" not in r.json()
    assert emit(wsvc) == []  # no longer subscribed to inspection.completed
    r = wsvc.client.patch(path, json={"url": "http://10.0.0.1/"}, headers=wsvc.h())
    assert r.status_code == 422 and r.json()["type"] == "urn:jawqc:problem:webhook-url-refused"
    assert wsvc.client.get(path, headers=wsvc.h()).json()["url"] == receiver.url
    assert wsvc.client.patch(path, json={"secret": "x"}, headers=wsvc.h()).status_code == 422
    assert wsvc.client.delete(path, headers=wsvc.h()).status_code == 204
    assert wsvc.client.get(path, headers=wsvc.h()).status_code == 404
    assert wsvc.client.get(f"{path}/deliveries", headers=wsvc.h()).status_code == 404
    assert wsvc.client.delete(path, headers=wsvc.h()).status_code == 404
    assert wsvc.client.patch(path, json={}, headers=wsvc.h()).status_code == 404


# --- deliveries -----------------------------------------------------------------------------------


def test_a_delivery_is_signed_thin_and_logged(wsvc: Svc, receiver: Receiver) -> None:
    hook = register(wsvc, receiver.url)
    (did,) = emit(wsvc, verdict="pass", serial="SN-1", station="QC-2")
    (req,) = receiver.wait_for(1)
    payload = verified(hook["secret"], req)
    assert req.headers["webhook-id"] == did and did.startswith("msg_")
    assert req.headers["content-type"] == "application/json" and req.path == "/hooks/jawqc"
    assert payload["type"] == "inspection.completed" and payload["timestamp"].endswith("Z")
    assert payload["data"] == {"inspection_id": "i-1", "verdict": "pass", "serial": "SN-1",
                               "station": "QC-2"}  # fmt: skip
    d = wait_state(wsvc, hook["id"], did, "delivered")
    assert d["attempt_count"] == 1 and d["next_attempt_at"] is None and d["payload"] == payload
    (a,) = d["attempts"]
    assert a["status_code"] == 200 and a["error"] is None and a["latency_ms"] > 0
    assert a["address"] == f"127.0.0.1:{receiver.port}" and a["response_excerpt"] == "ok"
    listed = wsvc.client.get(f"/v1/webhooks/{hook['id']}/deliveries", headers=wsvc.h()).json()
    assert listed["count"] == 1 and listed["data"][0]["id"] == did


def test_only_subscribed_enabled_endpoints_get_an_event(wsvc: Svc, receiver: Receiver) -> None:
    a = register(wsvc, receiver.url, ["inspection.completed"])
    register(wsvc, receiver.url, ["inspection.rejected"])
    (did,) = emit(wsvc)
    wait_state(wsvc, a["id"], did, "delivered")
    assert len(receiver.requests) == 1
    with pytest.raises(ValueError, match="unknown webhook event type"):
        emit(wsvc, "inspection.finished")


def test_deliveries_are_written_with_the_event_or_not_at_all(wsvc: Svc, receiver: Receiver) -> None:
    register(wsvc, receiver.url)
    with pytest.raises(RuntimeError), wsvc.runtime.db.transaction() as s:
        enqueue_event(session=s, type="inspection.completed", data={"inspection_id": "x"})
        raise RuntimeError("the event's transaction fails")
    time.sleep(0.3)
    with wsvc.runtime.db.session() as s:
        assert s.scalar(select(func.count()).select_from(WebhookDeliveryRow)) == 0
    assert receiver.requests == []


def test_failed_attempts_are_retried_with_the_same_webhook_id(
    wsvc: Svc, receiver: Receiver
) -> None:
    hook = register(wsvc, receiver.url)
    receiver.script(500, Answer(503, b"busy"))
    (did,) = emit(wsvc)
    reqs = receiver.wait_for(3)
    assert {r.headers["webhook-id"] for r in reqs} == {did}
    assert [verified(hook["secret"], r)["data"]["inspection_id"] for r in reqs] == ["i-1"] * 3
    gaps = [b.at - a.at for a, b in itertools.pairwise(reqs)]
    assert gaps[0] >= 0.1 and gaps[1] >= 0.2  # back-off: base 0.2 s doubled, jitter in [d/2, d]
    d = wait_state(wsvc, hook["id"], did, "delivered")
    assert [a["status_code"] for a in d["attempts"]] == [500, 503, 200]
    assert d["attempts"][1]["error"] == "answered 503 Service Unavailable"
    assert d["attempts"][1]["response_excerpt"] == "busy" and d["attempt_count"] == 3


def test_a_pending_delivery_shows_its_next_retry(settings_factory: Any, receiver: Receiver) -> None:
    for svc in start(settings_factory(**FAST | {"webhook_retry_base_seconds": 2.0})):
        hook = register(svc, receiver.url)
        receiver.script(500)
        (did,) = emit(svc)
        receiver.wait_for(1)
        deadline = time.monotonic() + 10
        while (d := delivery(svc, hook["id"], did))["attempt_count"] < 1:
            assert time.monotonic() < deadline
            time.sleep(0.05)
        assert d["state"] == "pending" and d["last_status_code"] == 500
        assert d["next_attempt_at"] > d["attempts"][0]["started_at"]
        wait_state(svc, hook["id"], did, "delivered")


def test_retries_stop_at_the_horizon(settings_factory: Any) -> None:
    with Receiver(default=500) as receiver:
        for svc in start(settings_factory(**FAST | {"webhook_retry_horizon_seconds": 1.0})):
            hook = register(svc, receiver.url)
            (did,) = emit(svc)
            d = wait_state(svc, hook["id"], did, "failed")
            assert "gave up after" in d["last_error"] and d["attempt_count"] >= 2
            assert d["next_attempt_at"] is None
            n = len(receiver.requests)
            time.sleep(0.5)
            assert len(receiver.requests) == n == d["attempt_count"]


def test_410_disables_the_endpoint(wsvc: Svc, receiver: Receiver) -> None:
    hook = register(wsvc, receiver.url)
    receiver.script(410)
    (did,) = emit(wsvc)
    d = wait_state(wsvc, hook["id"], did, "failed")
    assert d["last_status_code"] == 410
    got = wsvc.client.get(f"/v1/webhooks/{hook['id']}", headers=wsvc.h()).json()
    assert got["enabled"] is False and "410 Gone" in got["disabled_reason"]
    assert emit(wsvc) == []  # a disabled endpoint gets no new deliveries
    path = f"/v1/webhooks/{hook['id']}/deliveries/{did}/redeliver"
    r = wsvc.client.post(path, headers=wsvc.h())
    assert r.status_code == 409 and r.json()["type"] == "urn:jawqc:problem:webhook-disabled"
    r = wsvc.client.patch(f"/v1/webhooks/{hook['id']}", json={"enabled": True}, headers=wsvc.h())
    assert r.json()["enabled"] is True and r.json()["disabled_reason"] is None
    (again,) = emit(wsvc)
    wait_state(wsvc, hook["id"], again, "delivered")


def test_disabling_fails_the_pending_deliveries(settings_factory: Any) -> None:
    with Receiver(default=500) as receiver:
        for svc in start(settings_factory(**FAST | {"webhook_retry_base_seconds": 30.0})):
            hook = register(svc, receiver.url)
            (did,) = emit(svc)
            receiver.wait_for(1)
            r = svc.client.patch(
                f"/v1/webhooks/{hook['id']}", json={"enabled": False}, headers=svc.h()
            )
            assert r.json()["enabled"] is False
            d = wait_state(svc, hook["id"], did, "failed")
            assert "disabled by an admin" in d["last_error"]


def test_redeliver_sends_again_under_the_same_id(wsvc: Svc, receiver: Receiver) -> None:
    hook = register(wsvc, receiver.url)
    (did,) = emit(wsvc)
    wait_state(wsvc, hook["id"], did, "delivered")
    r = wsvc.client.post(f"/v1/webhooks/{hook['id']}/deliveries/{did}/redeliver", headers=wsvc.h())
    assert r.status_code == 202, r.text
    first, second = receiver.wait_for(2)
    assert first.headers["webhook-id"] == second.headers["webhook-id"] == did
    assert verified(hook["secret"], second) == verified(hook["secret"], first)
    d = wait_state(wsvc, hook["id"], did, "delivered")
    while len(d["attempts"]) < 2:
        d = delivery(wsvc, hook["id"], did)
    assert [a["number"] for a in d["attempts"]] == [1, 2]
    other = wsvc.client.post(
        f"/v1/webhooks/{hook['id']}/deliveries/msg_x/redeliver", headers=wsvc.h()
    )
    assert other.status_code == 404


def test_an_address_refused_at_attempt_time_fails_with_the_reason(
    wsvc: Svc, receiver: Receiver
) -> None:
    """The host resolved to a public address at registration and to loopback later (DNS
    rebinding): the attempt is refused, nothing reaches the receiver."""
    names = {"mes.example": "93.184.216.34"}
    wsvc.runtime.webhooks.resolver = lambda host, port: [names[host]]
    hook = register(wsvc, f"http://mes.example:{receiver.port}/hook")
    names["mes.example"] = "127.0.0.5"
    (did,) = emit(wsvc)
    d = wait_state(wsvc, hook["id"], did, "failed")
    assert (
        d["last_error"]
        == "address refused: 127.0.0.5 is loopback; JAWQC_WEBHOOK_ALLOW does not list it"
    )
    assert d["attempts"][0]["address"] is None and receiver.requests == []


# --- leases and restarts -------------------------------------------------------------------------


def test_concurrent_senders_send_each_delivery_once(settings_factory: Any) -> None:
    """Four sender threads of two 'processes' (two senders on one database) race for 30
    deliveries: the lease gives each delivery to one of them."""
    with Receiver() as receiver:
        for svc in start(settings_factory(**FAST | {"webhook_workers": 0})):
            register(svc, receiver.url)
            ids = {emit(svc, n=i)[0] for i in range(30)}
            cfg = SenderConfig.from_settings(svc.runtime.settings)
            senders = [WebhookSender(db=svc.runtime.db, config=cfg, rng=i) for i in range(2)]

            def drain(sender: WebhookSender) -> None:
                while sender.run_once():
                    pass

            threads = [threading.Thread(target=drain, args=(s,)) for s in senders * 2]
            for t in threads:
                t.start()
            for t in threads:
                t.join(timeout=60)
            sent = [r.headers["webhook-id"] for r in receiver.wait_for(30)]
            time.sleep(0.2)
            assert len(receiver.requests) == 30 and set(sent) == ids


def test_a_lease_excludes_others_until_it_expires(settings_factory: Any) -> None:
    for svc in start(settings_factory(**FAST | {"webhook_workers": 0})):
        register(svc, "http://127.0.0.1:9/")
        (did,) = emit(svc)
        now = utcnow()
        db = svc.runtime.db
        with db.transaction() as s:
            lease = now + dt.timedelta(seconds=60)
            assert repo.claim_webhook_delivery(
                session=s, delivery_id=did, token="a", now=now, lease_until=lease
            )
        with db.transaction() as s:
            assert not repo.claim_webhook_delivery(
                session=s, delivery_id=did, token="b", now=now, lease_until=now
            )
            assert repo.due_webhook_deliveries(session=s, now=now, limit=5) == []
        later = now + dt.timedelta(seconds=61)  # the holder died
        with db.transaction() as s:
            assert repo.due_webhook_deliveries(session=s, now=later, limit=5) == [did]
            assert repo.claim_webhook_delivery(
                session=s, delivery_id=did, token="b", now=later, lease_until=later
            )


def test_a_pending_delivery_survives_a_restart(settings_factory: Any) -> None:
    """Stop the app while a delivery waits for its retry; a new app on the same data
    directory sends it, under the same webhook-id, signed with the same secret."""
    settings = settings_factory(**FAST | {"webhook_retry_base_seconds": 2.0})
    with Receiver(500) as receiver:
        svc_gen = start(settings)
        svc = next(svc_gen)
        hook = register(svc, receiver.url)
        (did,) = emit(svc)
        (first,) = receiver.wait_for(1)
        deadline = time.monotonic() + 10
        while delivery(svc, hook["id"], did)["attempt_count"] < 1:
            assert time.monotonic() < deadline
            time.sleep(0.05)
        svc_gen.close()  # the app stops: lifespan ends, the sender with it
        assert len(receiver.requests) == 1
        for svc2 in start(settings):
            svc2.keys["admin"] = svc.keys["admin"]  # the bootstrap key was made by the first start
            second = receiver.wait_for(2)[1]
            assert second.headers["webhook-id"] == first.headers["webhook-id"] == did
            assert verified(hook["secret"], second)["type"] == "inspection.completed"
            d = wait_state(svc2, hook["id"], did, "delivered")
            assert [a["status_code"] for a in d["attempts"]] == [500, 200]


def test_the_sender_config_follows_the_settings(settings_factory: Any) -> None:
    s = settings_factory(webhook_allow="10.0.0.0/8,mes.plant.local", webhook_timeout_seconds=4.0)
    cfg = SenderConfig.from_settings(s)
    assert cfg.allow == AllowList.parse("10.0.0.0/8,mes.plant.local")
    assert cfg.horizon == 86400.0 and cfg.connect_timeout == 4.0 and cfg.lease_seconds > 3 * 4.0

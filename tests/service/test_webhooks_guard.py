"""Webhook parts without the app: the SSRF guard, signatures, back-off, one HTTP attempt.

Attempts go to a real receiver on 127.0.0.1 (tests/service/webhook_receiver.py); the
resolver is replaced only where a test needs a name to resolve to a chosen address (DNS
rebinding), which no local resolver can be made to do.
"""

from __future__ import annotations

import base64
import datetime as dt
import ipaddress
import random
import time

import pytest
from pydantic import ValidationError
from standardwebhooks import Webhook

from service.settings import Settings
from service.webhooks.delivery import AttemptResult, SenderConfig, attempt, backoff, decide
from service.webhooks.signing import generate_secret, public_secret, signature_headers
from service.webhooks.ssrf import AddressRefused, AllowList, check_url, parse_url, refusal
from tests.service.webhook_receiver import Answer, Receiver

LOCAL = AllowList.parse("127.0.0.1/32")


@pytest.mark.parametrize(
    ("address", "why"),
    [
        ("127.0.0.1", "loopback"),
        ("127.9.9.9", "loopback"),
        ("::1", "loopback"),
        ("169.254.169.254", "link-local"),  # the cloud metadata service
        ("fe80::1", "link-local"),
        ("10.1.2.3", "private"),
        ("172.16.0.1", "private"),
        ("192.168.1.10", "private"),
        ("fd00::5", "private"),
        ("100.64.0.1", "shared address space"),
        ("0.0.0.0", "unspecified"),
        ("224.0.0.1", "multicast"),
        ("::ffff:127.0.0.1", "loopback"),  # IPv4-mapped
        ("::ffff:10.0.0.1", "private"),
        ("2002:7f00:1::", "loopback"),  # 6to4 of 127.0.0.1
        ("64:ff9b::a00:1", "private"),  # NAT64 of 10.0.0.1
        ("240.0.0.1", "reserved"),
    ],
)
def test_non_public_addresses_are_refused_with_their_kind(address: str, why: str) -> None:
    reason = refusal(ipaddress.ip_address(address))
    assert reason is not None and reason.startswith(why), reason


@pytest.mark.parametrize("address", ["93.184.216.34", "8.8.8.8", "2606:4700:4700::1111"])
def test_public_addresses_pass(address: str) -> None:
    assert refusal(ipaddress.ip_address(address)) is None


@pytest.mark.parametrize(
    ("url", "why"),
    [
        ("ftp://example.com/x", "scheme 'ftp'"),
        ("file:///etc/passwd", "scheme 'file'"),
        ("gopher://example.com/", "scheme"),
        ("//example.com/", "scheme"),
        ("http://user:pw@example.com/", "credentials"),
        ("http:///path", "no host"),
        ("http://example.com:99999/", "does not parse"),
    ],
)
def test_urls_that_are_never_sent(url: str, why: str) -> None:
    with pytest.raises(AddressRefused, match=why):
        parse_url(url)


def test_parse_url_keeps_path_query_and_host_header() -> None:
    t = parse_url("https://MES.example.com/hooks/jawqc?site=2")
    assert (t.scheme, t.host, t.port, t.path) == (
        "https",
        "mes.example.com",
        443,
        "/hooks/jawqc?site=2",
    )
    assert t.host_header == "mes.example.com"
    assert parse_url("http://[fd00::1]:8080").host_header == "[fd00::1]:8080"
    assert parse_url("http://h").path == "/"


def test_the_allow_list_admits_networks_and_names() -> None:
    allow = AllowList.parse(" 10.20.0.0/16 , mes.plant.test,.cell.test,fd00::/8")
    assert check_url("http://10.20.3.4/", allow).host == "10.20.3.4"
    assert check_url("http://[fd00::9]/", allow).port == 80
    with pytest.raises(AddressRefused, match=r"10\.21\.0\.1 is private; JAWQC_WEBHOOK_ALLOW"):
        check_url("http://10.21.0.1/", allow)
    names = {
        "mes.plant.test": ["10.99.0.1"],
        "a.cell.test": ["192.168.0.7"],
        "x.test": ["10.0.0.1"],
    }

    def resolver(host: str, port: int) -> list[str]:
        return names[host]

    assert check_url("http://mes.plant.test/", allow, resolver).host == "mes.plant.test"
    assert check_url("http://a.cell.test/", allow, resolver).host == "a.cell.test"
    with pytest.raises(AddressRefused, match="private"):
        check_url("http://x.test/", allow, resolver)
    # the unspecified address reaches this host on Linux: never allowed, even when listed
    with pytest.raises(AddressRefused, match="unspecified"):
        check_url("http://0.0.0.0/", AllowList.parse("0.0.0.0/0"))


def test_a_mixed_dns_answer_uses_only_the_checked_addresses() -> None:
    from service.webhooks.ssrf import resolve_checked

    def resolver(host: str, port: int) -> list[str]:
        return ["127.0.0.1", "93.184.216.34"]

    ips = resolve_checked(parse_url("http://x.test/"), AllowList(), resolver)
    assert [str(i) for i in ips] == ["93.184.216.34"]


def test_settings_refuse_an_allow_entry_that_is_neither_cidr_nor_name() -> None:
    with pytest.raises(ValidationError, match="webhook_allow"):
        Settings(webhook_allow="10.0.0.0/8, not a host!")
    assert Settings(webhook_allow="10.0.0.0/8,mes.plant.local").webhook_allow


def test_signatures_verify_with_the_standardwebhooks_package() -> None:
    stored = generate_secret()
    secret = public_secret(stored)
    assert secret.startswith("whsec_") and len(base64.b64decode(secret[6:])) == 32
    body = '{"type":"inspection.completed","data":{"serial":"SN-ü"}}'.encode()
    ts = int(time.time())
    headers = signature_headers(stored, "msg_0123", ts, body)
    assert Webhook(secret).verify(body, headers)["data"]["serial"] == "SN-ü"
    expected = Webhook(secret).sign("msg_0123", dt.datetime.fromtimestamp(ts, dt.UTC), body)
    assert headers["webhook-signature"] == expected
    with pytest.raises(Exception, match="signature"):
        Webhook(secret).verify(body + b" ", headers)


def test_backoff_grows_exponentially_with_bounded_jitter() -> None:
    rng = random.Random(5)
    for n in range(1, 12):
        d = min(60.0, 1.0 * 2 ** (n - 1))
        draws = [backoff(n, base=1.0, cap=60.0, rng=rng) for _ in range(200)]
        assert all(d / 2 <= w <= d for w in draws), n
        assert max(draws) - min(draws) > d / 4  # jittered, not lockstep
    a = [backoff(3, base=1.0, cap=60.0, rng=random.Random(1)) for _ in range(3)]
    assert a == [backoff(3, base=1.0, cap=60.0, rng=random.Random(1)) for _ in range(3)]


def test_decide_retries_until_the_horizon_then_fails() -> None:
    cfg = SenderConfig(allow=AllowList(), retry_base=60.0, retry_max=3600.0, horizon=86400.0)
    t0 = dt.datetime(2026, 1, 1, tzinfo=dt.UTC)
    fail = AttemptResult(503, "answered 503", "1.2.3.4:443", 5.0)
    rng = random.Random(0)
    now, n, states = t0, 0, []
    while True:
        n += 1
        d = decide(fail, number=n, scheduled_at=t0, now=now, config=cfg, rng=rng)
        states.append(d.state)
        if d.next_attempt_at is None:
            break
        assert d.next_attempt_at > now
        now = d.next_attempt_at
    assert states[-1] == "failed" and set(states[:-1]) == {"pending"}
    assert now - t0 <= dt.timedelta(days=1) and n > 10
    assert "gave up after" in (d.error or "")
    ok = decide(
        AttemptResult(204, None, "a", 1.0), number=1, scheduled_at=t0, now=t0, config=cfg, rng=rng
    )
    assert ok.state == "delivered"
    gone = decide(AttemptResult(410, "answered 410 Gone", "a", 1.0), number=1, scheduled_at=t0, now=t0, config=cfg, rng=rng)  # fmt: skip
    assert gone.state == "failed" and gone.disable is not None and "410" in gone.disable
    refused = AttemptResult(None, "address refused: 10.0.0.1 is private", None, 0.1, refused=True)
    assert decide(refused, number=1, scheduled_at=t0, now=t0, config=cfg, rng=rng).state == "failed"


# --- one attempt against a real receiver -------------------------------------------------------


def _send(url: str, cfg: SenderConfig, **kw: object) -> AttemptResult:
    return attempt(
        url=url, body=b"{}", headers={"content-type": "application/json"}, config=cfg, **kw
    )  # type: ignore[arg-type]


def test_attempt_reads_at_most_the_cap_of_a_huge_answer() -> None:
    cfg = SenderConfig(allow=LOCAL, max_response_bytes=1000, timeout=5.0)
    with Receiver(Answer(200, b"x" * 20_000_000)) as r:
        t0 = time.monotonic()
        res = _send(r.url, cfg)
        assert time.monotonic() - t0 < 3.0
    assert res.ok and res.status_code == 200 and len(res.excerpt or "") <= 200


def test_attempt_gives_up_at_the_deadline() -> None:
    cfg = SenderConfig(allow=LOCAL, timeout=0.5, connect_timeout=0.5)
    with Receiver(Answer(200, delay=3.0)) as r:
        res = _send(r.url, cfg)
    assert not res.ok and res.status_code is None
    assert "timed out" in (res.error or "") and res.duration_ms < 2500


def test_attempt_follows_no_redirect() -> None:
    cfg = SenderConfig(allow=LOCAL)
    with (
        Receiver() as target,
        Receiver(Answer(302, headers={"Location": "http://127.0.0.1:1/x"})) as r,
    ):
        r.script(Answer(307, headers={"Location": target.url}))
        res = _send(r.url, cfg)
        time.sleep(0.2)
        assert target.requests == []
    assert res.status_code == 307 and not res.ok
    assert res.error == f"redirect to {target.url} not followed"


def test_attempt_refused_connection_is_a_failed_attempt() -> None:
    with Receiver() as r:
        url = r.url
    res = _send(url, SenderConfig(allow=LOCAL, connect_timeout=1.0))
    assert res.status_code is None and res.error == "connection refused" and not res.refused


def test_every_attempt_resolves_and_checks_again() -> None:
    """DNS rebinding: the name resolved to a public address when it was registered; now it
    resolves to loopback. The attempt is refused before anything is sent."""
    answers = {"mes.test": "93.184.216.34"}

    def resolver(host: str, port: int) -> list[str]:
        return [answers[host]]

    with Receiver() as r:
        url = f"http://mes.test:{r.port}/hook"
        assert check_url(url, AllowList(), resolver).host == "mes.test"  # registration
        answers["mes.test"] = "127.0.0.1"  # the rebinding
        res = _send(url, SenderConfig(allow=AllowList()), resolver=resolver)
        assert res.refused and "127.0.0.1 is loopback" in (res.error or "")
        assert r.requests == []
        # listed: it connects to the checked address, with the name in the Host header
        res = _send(url, SenderConfig(allow=LOCAL), resolver=resolver)
        assert res.ok and res.address == f"127.0.0.1:{r.port}"
        (req,) = r.wait_for(1)
        assert req.headers["host"] == f"mes.test:{r.port}" and req.path == "/hook"

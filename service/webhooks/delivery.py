"""Sending deliveries: one guarded HTTP attempt, the retry schedule, and the sender threads.

An attempt (:func:`attempt`) resolves the endpoint's host now, checks every address
(:mod:`service.webhooks.ssrf`), connects to a checked address with the host name in
``Host``/SNI, POSTs the stored body signed for this moment (:mod:`service.webhooks.signing`)
and reads at most ``max_response_bytes`` of the answer. It follows no redirect, and gives
up after the connect timeout or the whole-attempt deadline.

What an attempt leads to (:func:`decide`):

* a 2xx answer: ``delivered``;
* 410 Gone: ``failed``, and the endpoint is disabled (its other pending deliveries fail);
* an address the guard refuses: ``failed`` with the reason (an admin fixes the URL or
  ``JAWQC_WEBHOOK_ALLOW`` and redelivers);
* anything else (another status, a redirect, a timeout, a refused connection, TLS): a
  retry after :func:`backoff` — exponential with jitter — unless it would fall after the
  retry horizon, counted from the event (or the redelivery); then ``failed``.

:class:`WebhookSender` runs ``workers`` threads in the server process, started and stopped
with the app. Each claims one due delivery at a time with a lease, exactly as job rows are
claimed (a conditional UPDATE that one claimer wins; service/jobs/queue.py), so several
threads and processes never send one delivery at the same time; a sender that dies
leaves its lease to expire and the delivery is claimed again — the same ``webhook-id``,
so receivers de-duplicate. The delivery rows are the truth: with Celery workers the
inspections' deliveries are written by the workers and sent by the servers' senders.
"""

from __future__ import annotations

import datetime as dt
import http.client
import importlib.metadata
import logging
import random
import socket
import ssl
import threading
import time
import uuid
from dataclasses import dataclass

from service.settings import Settings
from service.storage import repo
from service.storage.db import Database
from service.storage.models import WebhookDeliveryRow, utcnow
from service.webhooks.signing import signature_headers
from service.webhooks.ssrf import (
    AddressRefused,
    AllowList,
    IPAddress,
    Resolver,
    Target,
    parse_url,
    resolve,
    resolve_checked,
)

__all__ = [
    "AttemptResult",
    "Decision",
    "SenderConfig",
    "WebhookSender",
    "attempt",
    "backoff",
    "decide",
]

_log = logging.getLogger("jawqc.webhooks")
#: characters of a receiver's answer kept in the attempt log
EXCERPT_CHARS = 200


def _user_agent() -> str:
    try:
        return f"jawqc-webhooks/{importlib.metadata.version('jawqc')}"
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover
        return "jawqc-webhooks"


@dataclass(frozen=True, slots=True)
class SenderConfig:
    """How deliveries are sent (``JAWQC_WEBHOOK_*``, docs/operations.md).

    allow : what may be reached although not public
    workers : sender threads per process (0 = this process sends nothing)
    poll_seconds : idle wait between looks for due deliveries
    connect_timeout, timeout : seconds; connect, and the whole attempt
    max_response_bytes : bytes of an answer read at most
    retry_base, retry_max, horizon : seconds; first retry delay, longest delay, how long a
        delivery is retried
    """

    allow: AllowList
    workers: int = 2
    poll_seconds: float = 1.0
    connect_timeout: float = 5.0
    timeout: float = 10.0
    max_response_bytes: int = 64 * 1024
    retry_base: float = 5.0
    retry_max: float = 3600.0
    horizon: float = 86400.0

    @classmethod
    def from_settings(cls, s: Settings) -> SenderConfig:
        return cls(
            allow=AllowList.parse(s.webhook_allow),
            workers=s.webhook_workers,
            poll_seconds=s.webhook_poll_seconds,
            connect_timeout=min(s.webhook_connect_timeout_seconds, s.webhook_timeout_seconds),
            timeout=s.webhook_timeout_seconds,
            max_response_bytes=s.webhook_max_response_bytes,
            retry_base=s.webhook_retry_base_seconds,
            retry_max=s.webhook_retry_max_seconds,
            horizon=s.webhook_retry_horizon_seconds,
        )

    @property
    def lease_seconds(self) -> float:
        """A claim's lease: longer than any attempt can take (resolve + the deadline)."""
        return 3 * self.timeout + 30.0


@dataclass(frozen=True, slots=True)
class AttemptResult:
    """What one attempt saw. ``refused``: the address guard refused it (nothing was sent)."""

    status_code: int | None
    error: str | None
    address: str | None
    duration_ms: float
    excerpt: str | None = None
    refused: bool = False

    @property
    def ok(self) -> bool:
        return self.status_code is not None and 200 <= self.status_code < 300


class _PinnedHTTP(http.client.HTTPConnection):
    """HTTP to a checked address; ``host`` (the name) goes into the Host header only."""

    def __init__(self, host: str, port: int, ip: IPAddress, connect_timeout: float) -> None:
        super().__init__(host, port, timeout=connect_timeout)
        self._ip = ip

    def connect(self) -> None:
        self.sock = socket.create_connection((str(self._ip), self.port), self.timeout)


class _PinnedHTTPS(http.client.HTTPSConnection):
    """HTTPS to a checked address, with the name as SNI and for the certificate check."""

    def __init__(self, host: str, port: int, ip: IPAddress, connect_timeout: float) -> None:
        super().__init__(host, port, timeout=connect_timeout, context=ssl.create_default_context())
        self._ip = ip

    def connect(self) -> None:
        sock = socket.create_connection((str(self._ip), self.port), self.timeout)
        self.sock = self._context.wrap_socket(sock, server_hostname=self.host)  # type: ignore[attr-defined]


def _describe(exc: BaseException, timeout: float) -> str:
    if isinstance(exc, TimeoutError | socket.timeout):
        return f"timed out (deadline {timeout:g} s)"
    if isinstance(exc, ssl.SSLCertVerificationError):
        return f"TLS certificate not accepted: {exc.verify_message or exc}"
    if isinstance(exc, ssl.SSLError):
        return f"TLS failed: {exc.reason or exc}"
    if isinstance(exc, ConnectionRefusedError):
        return "connection refused"
    if isinstance(exc, http.client.HTTPException):
        return f"not a valid HTTP answer: {type(exc).__name__}"
    if isinstance(exc, OSError):
        return f"network error: {exc.strerror or exc}"
    return f"{type(exc).__name__}: {exc}"


def attempt(
    *,
    url: str,
    body: bytes,
    headers: dict[str, str],
    config: SenderConfig,
    resolver: Resolver = resolve,
) -> AttemptResult:
    """POST ``body`` once to ``url`` under the guard (see the module docstring)."""
    t0 = time.monotonic()

    def ms() -> float:
        return round((time.monotonic() - t0) * 1000.0, 3)

    try:
        target: Target = parse_url(url)
        addresses = resolve_checked(target, config.allow, resolver)
    except AddressRefused as exc:
        return AttemptResult(None, f"address refused: {exc.reason}", None, ms(), refused=True)
    deadline = t0 + config.timeout
    last_error = "no address"
    for ip in addresses:
        address = f"[{ip}]:{target.port}" if ip.version == 6 else f"{ip}:{target.port}"
        cls = _PinnedHTTPS if target.scheme == "https" else _PinnedHTTP
        conn = cls(target.host, target.port, ip, config.connect_timeout)
        try:
            conn.connect()
        except OSError as exc:  # try the next checked address
            last_error = _describe(exc, config.connect_timeout)
            conn.close()
            continue
        try:
            assert conn.sock is not None
            conn.sock.settimeout(max(deadline - time.monotonic(), 0.001))
            conn.request("POST", target.path, body=body, headers=headers)
            resp = conn.getresponse()
            data = b""
            while len(data) <= config.max_response_bytes:
                conn.sock.settimeout(max(deadline - time.monotonic(), 0.001))
                chunk = resp.read(min(8192, config.max_response_bytes + 1 - len(data)))
                if not chunk:
                    break
                data += chunk
            excerpt = data[:EXCERPT_CHARS].decode("utf-8", "replace") or None
            error = None
            if 300 <= resp.status < 400:
                where = resp.getheader("Location") or "(no Location)"
                error = f"redirect to {where[:300]} not followed"
            elif not 200 <= resp.status < 300:
                error = f"answered {resp.status} {resp.reason}"[:300]
            return AttemptResult(resp.status, error, address, ms(), excerpt)
        except (OSError, http.client.HTTPException) as exc:
            return AttemptResult(None, _describe(exc, config.timeout), address, ms())
        finally:
            conn.close()
    return AttemptResult(None, last_error, None, ms())


def backoff(number: int, *, base: float, cap: float, rng: random.Random) -> float:
    """Seconds to wait after failed attempt ``number`` (1, 2, …): ``d = min(cap, base ·
    2^(number-1))`` with equal jitter, uniform in [d/2, d] — receivers that failed together
    are not retried in lockstep, and the delay still grows."""
    d = min(cap, base * 2.0 ** min(number - 1, 60))
    return d / 2 + rng.uniform(0.0, d / 2)


@dataclass(frozen=True, slots=True)
class Decision:
    """A delivery's state after an attempt; ``disable``: the endpoint's disabling reason."""

    state: str
    next_attempt_at: dt.datetime | None
    error: str | None
    disable: str | None = None


def decide(
    result: AttemptResult,
    *,
    number: int,
    scheduled_at: dt.datetime,
    now: dt.datetime,
    config: SenderConfig,
    rng: random.Random,
) -> Decision:
    """The outcome of attempt ``number`` (see the module docstring)."""
    if result.ok:
        return Decision("delivered", None, None)
    if result.status_code == 410:
        reason = f"the endpoint answered 410 Gone at {now.isoformat(timespec='seconds')}"
        return Decision("failed", None, result.error, disable=reason)
    if result.refused:
        return Decision("failed", None, result.error)
    wait = backoff(number, base=config.retry_base, cap=config.retry_max, rng=rng)
    nxt = now + dt.timedelta(seconds=wait)
    if nxt > scheduled_at + dt.timedelta(seconds=config.horizon):
        hours = config.horizon / 3600
        why = f"{result.error}; gave up after {number} attempts (retry horizon {hours:g} h)"
        return Decision("failed", None, why)
    return Decision("pending", nxt, result.error)


@dataclass(frozen=True, slots=True)
class _Claimed:
    delivery_id: str
    token: str
    number: int
    payload: str
    scheduled_at: dt.datetime
    webhook_id: str
    url: str
    secret: str
    enabled: bool


class WebhookSender:
    """The delivery threads of one server process (see the module docstring).

    ``rng`` draws the jitter (a seed or a ``random.Random``; None = fresh entropy);
    ``resolver`` turns a host name into addresses (the system resolver by default).
    """

    def __init__(
        self,
        *,
        db: Database,
        config: SenderConfig,
        rng: random.Random | int | None = None,
        resolver: Resolver = resolve,
    ) -> None:
        self.db = db
        self.config = config
        self.resolver = resolver
        self._rng = rng if isinstance(rng, random.Random) else random.Random(rng)
        self._rng_lock = threading.Lock()
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []

    def start(self) -> None:
        self._stop.clear()
        for i in range(self.config.workers):
            t = threading.Thread(target=self._run, name=f"jawqc-webhooks-{i}", daemon=True)
            t.start()
            self._threads.append(t)

    def stop(self) -> None:
        """End the threads; an attempt in flight finishes (bounded by the deadline) or, if
        the process ends first, its lease expires and the delivery is claimed again."""
        self._stop.set()
        for t in self._threads:
            t.join(timeout=self.config.timeout + 1.0)
        self._threads.clear()

    def alive(self) -> bool:
        """True when every configured thread runs."""
        return len(self._threads) == self.config.workers and all(
            t.is_alive() for t in self._threads
        )

    def run_once(self) -> bool:
        """Claim one due delivery, attempt it and record the outcome; False when none was due."""
        claimed = self._claim()
        if claimed is None:
            return False
        started = utcnow()
        if not claimed.enabled:
            result = AttemptResult(None, "the endpoint is disabled", None, 0.0, refused=True)
        else:
            body = claimed.payload.encode("utf-8")
            headers = signature_headers(
                claimed.secret, claimed.delivery_id, int(time.time()), body
            ) | {"content-type": "application/json", "user-agent": _user_agent()}
            result = attempt(
                url=claimed.url,
                body=body,
                headers=headers,
                config=self.config,
                resolver=self.resolver,
            )
        now = utcnow()
        with self._rng_lock:
            decision = decide(
                result,
                number=claimed.number,
                scheduled_at=claimed.scheduled_at,
                now=now,
                config=self.config,
                rng=self._rng,
            )
        with self.db.transaction() as s:
            held = repo.record_webhook_attempt(
                session=s,
                delivery_id=claimed.delivery_id,
                token=claimed.token,
                number=claimed.number,
                started_at=started,
                duration_ms=result.duration_ms,
                address=result.address,
                status_code=result.status_code,
                error=decision.error,
                response_excerpt=result.excerpt,
                state=decision.state,
                next_attempt_at=decision.next_attempt_at,
            )
            if held and decision.disable is not None:
                repo.disable_webhook(
                    session=s, webhook_id=claimed.webhook_id, reason=decision.disable
                )
        log = _log.info if decision.state != "failed" else _log.warning
        log(
            "webhook attempt",
            extra={
                "delivery_id": claimed.delivery_id,
                "webhook": claimed.webhook_id,
                "attempt": claimed.number,
                "status_code": result.status_code,
                "state": decision.state,
                "error": decision.error,
                "recorded": held,
            },
        )
        return True

    def _claim(self) -> _Claimed | None:
        now = utcnow()
        lease_until = now + dt.timedelta(seconds=self.config.lease_seconds)
        token = str(uuid.uuid4())
        with self.db.session() as s:
            ids = repo.due_webhook_deliveries(session=s, now=now, limit=8)
        for delivery_id in ids:  # lost races go on to the next candidate
            with self.db.transaction() as s:
                if not repo.claim_webhook_delivery(
                    session=s,
                    delivery_id=delivery_id,
                    token=token,
                    now=now,
                    lease_until=lease_until,
                ):
                    continue
                d = s.get(WebhookDeliveryRow, delivery_id)
                assert d is not None
                w = repo.get_webhook(session=s, webhook_id=d.webhook_id)
                assert w is not None  # deliveries are deleted with their endpoint
                return _Claimed(
                    delivery_id=d.id,
                    token=token,
                    number=d.attempts + 1,
                    payload=d.payload,
                    scheduled_at=d.scheduled_at,
                    webhook_id=w.id,
                    url=w.url,
                    secret=w.secret,
                    enabled=w.enabled,
                )
        return None

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                busy = self.run_once()
            except Exception:
                _log.exception("webhook sender failed; retrying after the poll interval")
                busy = False
            if not busy:
                self._stop.wait(self.config.poll_seconds)

"""A real HTTP receiver for webhook tests: ``http.server`` on 127.0.0.1 in a thread.

It records every request (path, headers, exact body bytes) and answers from a script of
:class:`Answer` s (then ``default``), so a test can make an MES fail, redirect, answer
slowly, send a huge body or say 410 Gone. Verification is left to the tests, which use the
independent ``standardwebhooks`` package.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

from standardwebhooks import Webhook

__all__ = ["Answer", "Received", "Receiver", "verified"]


@dataclass(frozen=True)
class Answer:
    status: int = 200
    body: bytes = b"ok"
    headers: dict[str, str] = field(default_factory=dict)
    delay: float = 0.0


@dataclass(frozen=True)
class Received:
    method: str
    path: str
    headers: dict[str, str]  # lower-case names
    body: bytes
    at: float


class Receiver:
    def __init__(self, *answers: Answer | int, default: Answer | int = 200) -> None:
        self._lock = threading.Condition()
        self._script: list[Answer] = [self._answer(a) for a in answers]
        self.default = self._answer(default)
        self.requests: list[Received] = []
        recv = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, *args: Any) -> None:
                pass

            def _handle(self) -> None:
                n = int(self.headers.get("Content-Length") or 0)
                body = self.rfile.read(n) if n else b""
                item = Received(
                    self.command,
                    self.path,
                    {k.lower(): v for k, v in self.headers.items()},
                    body,
                    time.monotonic(),
                )
                with recv._lock:
                    recv.requests.append(item)
                    ans = recv._script.pop(0) if recv._script else recv.default
                    recv._lock.notify_all()
                if ans.delay:
                    time.sleep(ans.delay)
                try:
                    self.send_response(ans.status)
                    for k, v in ans.headers.items():
                        self.send_header(k, v)
                    self.send_header("Content-Length", str(len(ans.body)))
                    self.end_headers()
                    self.wfile.write(ans.body)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the sender stopped reading (size cap, deadline): as intended

            do_POST = _handle
            do_GET = _handle

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.server.daemon_threads = True
        self.port = int(self.server.server_address[1])
        self._thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self._thread.start()

    @staticmethod
    def _answer(a: Answer | int) -> Answer:
        return a if isinstance(a, Answer) else Answer(status=a)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/hooks/jawqc"

    def script(self, *answers: Answer | int) -> None:
        with self._lock:
            self._script = [self._answer(a) for a in answers]

    def wait_for(self, n: int, timeout: float = 15.0) -> list[Received]:
        """The first ``n`` requests, waiting up to ``timeout`` seconds for them."""
        deadline = time.monotonic() + timeout
        with self._lock:
            while len(self.requests) < n:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"{len(self.requests)} of {n} webhook requests arrived")
                self._lock.wait(left)
            return list(self.requests[:n])

    def close(self) -> None:
        self.server.shutdown()
        self.server.server_close()

    def __enter__(self) -> Receiver:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def verified(secret: str, req: Received) -> Any:
    """The JSON payload of ``req`` after the ``standardwebhooks`` package verified its
    signature with ``secret`` (raises ``WebhookVerificationError`` otherwise)."""
    return Webhook(secret).verify(req.body, req.headers)

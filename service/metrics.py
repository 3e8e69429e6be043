"""Prometheus metrics of one app instance (own registry, so tests can build many apps).

Exposed at ``/metrics``: request count and latency per route template, inspections by
verdict (``rejected`` for accepted scans that failed), job queue depth (read from the
job table at scrape time, so it is correct across processes), fit duration, and requests
refused by the rate limits (service/ratelimit.py).
"""

from __future__ import annotations

from collections.abc import Callable

from prometheus_client import CollectorRegistry, Counter, Gauge, Histogram, generate_latest
from prometheus_client.core import GaugeMetricFamily
from prometheus_client.registry import Collector

__all__ = ["Metrics"]


class _QueueCollector(Collector):
    def __init__(self, depth: Callable[[], dict[str, int]]) -> None:
        self._depth = depth

    def collect(self):  # type: ignore[no-untyped-def]
        g = GaugeMetricFamily("jawqc_job_queue_depth", "Unfinished jobs by state", labels=["state"])
        try:
            for state, n in self._depth().items():
                g.add_metric([state], float(n))
        except Exception:  # database down: report nothing rather than fail the scrape
            pass
        yield g


class Metrics:
    """The service's metric families."""

    def __init__(self) -> None:
        self.registry = CollectorRegistry()
        self.requests = Counter(
            "jawqc_http_requests",
            "HTTP requests",
            ["method", "route", "status"],
            registry=self.registry,
        )
        self.latency = Histogram(
            "jawqc_http_request_duration_seconds",
            "HTTP request latency",
            ["method", "route"],
            buckets=(0.002, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60),
            registry=self.registry,
        )
        self.inspections = Counter(
            "jawqc_inspections",
            "Finished inspections by verdict",
            ["verdict"],
            registry=self.registry,
        )
        self.fit_seconds = Histogram(
            "jawqc_fit_duration_seconds",
            "Duration of core.scan.pipeline.inspect_scan",
            buckets=(0.05, 0.1, 0.25, 0.5, 1, 2, 5, 10, 20, 60, 120, 300),
            registry=self.registry,
        )
        self.in_flight = Gauge("jawqc_http_in_flight", "Requests in flight", registry=self.registry)
        self.rate_limited = Counter(
            "jawqc_rate_limited",
            "Requests refused with 429 by limit (key, client, auth = failed authentications)",
            ["limit"],
            registry=self.registry,
        )
        for limit in ("key", "client", "auth"):
            self.rate_limited.labels(limit)
        self.rate_limit_store_errors = Counter(
            "jawqc_rate_limit_store_errors",
            "Shared rate-limit store calls that failed (this process fell back to local buckets)",
            registry=self.registry,
        )

    def watch_queue(self, depth: Callable[[], dict[str, int]]) -> None:
        self.registry.register(_QueueCollector(depth))

    def render(self) -> bytes:
        return generate_latest(self.registry)

"""Integration fixtures (reuse the service fixtures)."""

from tests.service.conftest import seed_scan, seed_tclass  # noqa: F401

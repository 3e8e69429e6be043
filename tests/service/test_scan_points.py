"""Uploads are counted, not parsed, in the request (issue 11 item 3): JAWQC_MAX_POINTS is a
413 naming the count and the limit; scans above ``sync_max_points`` are never read whole
before they are queued."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from core.scan import formats
from service.storage import repo
from tests.service.conftest import install_class, start, synth_scan_bytes


def test_more_points_than_max_points_is_413_and_keeps_nothing(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    for svc in start(settings_factory(max_points=1000)):
        rev = install_class(svc.runtime, seed_tclass)
        r = svc.client.post(
            "/v1/inspections", files={"scan": ("s.ply", seed_scan)},
            data={"class_revision": rev, "side": "right"}, headers=svc.h("operator"),
        )  # fmt: skip
        assert r.status_code == 413, r.text
        assert r.headers["content-type"].startswith("application/problem+json")
        body = r.json()
        assert body["type"].endswith("payload-too-large")
        assert body["points"] == 20_000 and body["limit"] == 1000
        assert "20000 points" in body["detail"] and "1000" in body["detail"]
        assert svc.runtime.blobs.files() == [] and svc.runtime.blobs.temp_files() == []
        with svc.runtime.db.session() as s:
            assert repo.list_inspections(session=s, limit=10).count == 0


def test_a_large_scan_is_queued_without_being_parsed(
    settings_factory: Any, seed_tclass: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Above ``sync_max_points`` the request only counts (here a text scan: one streaming
    pass); the stored count is the scan's point count."""
    scan = synth_scan_bytes(seed_tclass, n_points=5000, suffix=".xyz", tmp=tmp_path)

    def no_parse(*a: Any, **k: Any) -> Any:
        raise AssertionError("read_scan called in the request")

    for svc in start(settings_factory(sync_max_points=1000, job_workers=0)):
        rev = install_class(svc.runtime, seed_tclass)
        monkeypatch.setattr(formats, "read_scan", no_parse)
        r = svc.client.post(
            "/v1/inspections", files={"scan": ("s.xyz", scan)},
            data={"class_revision": rev, "side": "right"}, headers=svc.h("operator"),
        )  # fmt: skip
        assert r.status_code == 202, r.text
        assert r.json()["scan"]["n_points"] == 5000

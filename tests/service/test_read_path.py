"""The read path of one inspection (issue 11 item 14): ``GET /v1/inspections/{id}`` is encoded
once by pydantic-core from one query; its JSON is what the response-model path gives (the list
endpoint, still serialised by FastAPI), for a synchronous and a queued inspection."""

from __future__ import annotations

from typing import Any

from tests.service.conftest import install_class, start


def test_get_is_the_response_model_json(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    for svc in start(settings_factory()):
        rev = install_class(svc.runtime, seed_tclass)
        h = svc.h("operator")
        r = svc.client.post(
            "/v1/inspections", files={"scan": ("s.ply", seed_scan)},
            data={"class_revision": rev, "side": "right", "serial": "SN-ü"}, headers=h,
        )  # fmt: skip
        assert r.status_code == 201, r.text
        one = svc.client.get(f"/v1/inspections/{r.json()['id']}", headers=h)
        assert one.status_code == 200
        assert one.headers["content-type"] == "application/json"
        listed = svc.client.get("/v1/inspections", headers=h).json()["data"]
        assert [one.json()] == listed
        assert one.json() == r.json()  # and what the upload answered
        assert one.json()["result"]["verdict"] == "pass"
        missing = svc.client.get("/v1/inspections/nope", headers=h)
        assert missing.status_code == 404

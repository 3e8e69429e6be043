"""Stored tolerance classes re-checked against the running mechanics (issue 10 item 2).

The "old" revision is what the mechanics before issue 10 item 5 computed for the seed scaled by
1e-3 (absolute 0.05 mm / 1e-3 mm tolerances on a 0.1 mm part: other contacts, lambda_max
0.034696 mm, LENGTH(L1)): ``tolerance_class`` with ``relative_lengths=False``, stored as the old
service stored it (no verification record). Runs on SQLite and PostgreSQL.
"""

from __future__ import annotations

import json
import uuid
from pathlib import Path
from typing import Any

import pytest

from core.mechanics import MECHANICS_VERSION
from core.mechanics.design import parse_design
from core.mechanics.tolerance_class import tolerance_class
from core.tolerances import DEFAULT_TOL
from service.catalog import ensure_part, register_design, save_class
from service.class_verify import verify_pending
from service.cli import main
from service.storage import repo
from tests.reference.corpus import scaled_design
from tests.service.conftest import SEED, Svc, start

K = 1e-3


def _store_old_class(svc: Svc) -> tuple[str, str, list[str]]:
    """The pre-fix class of the 1e-3 seed, stored unverified, with two inspections judged
    against it. Returns (old revision, design id, inspection ids)."""
    assert svc.runtime.class_verifier.done.wait(60)  # the start-up re-check has finished
    doc = scaled_design(json.loads(SEED.read_text()), K)
    old = tolerance_class(parse_design(doc), tol=DEFAULT_TOL.replace(relative_lengths=False))
    assert old.binding == "LENGTH(L1)" and old.lambda_max == pytest.approx(0.0346964, abs=1e-6)
    ids = [str(uuid.uuid4()), str(uuid.uuid4())]
    with svc.runtime.db.transaction() as s:
        part, _ = ensure_part(session=s, name=f"small seed {uuid.uuid4().hex[:6]}")
        design, _ = register_design(session=s, part_id=part.id, name="x1e-3", doc=doc)
        row, created = save_class(
            session=s,
            design_id=design.id,
            tc=old,
            t_vertex=0.1 * K,
            t_profile=0.1 * K,
            scanner_sigma=0.02 * K,
        )
        assert created
        row.verified_mechanics = row.verified_at = None  # as computed by the old service
        sha = uuid.uuid4().hex + uuid.uuid4().hex
        repo.add_scan(session=s, sha256=sha, size=1, fmt="ply", n_points=1)
        for i, (iid, verdict) in enumerate(zip(ids, ("pass", "fail"), strict=True)):
            ins = repo.add_inspection(
                session=s,
                inspection_id=iid,
                class_revision=row.revision,
                side="right",
                serial=f"SN-{i}",
                station=None,
                operator=None,
                scan_sha256=sha,
                filename=None,
                state="done",
                idempotency_key=None,
                fingerprint="f" * 64,
                synchronous=True,
                api_key_id=None,
            )
            ins.verdict = verdict
        design_id = design.id
    return old.revision, design_id, ids


def test_verify_supersedes_a_changed_revision_and_lists_its_inspections(svc: Svc) -> None:
    old_rev, design_id, ids = _store_old_class(svc)
    out = {o.revision: o for o in verify_pending(svc.runtime.db)}
    o = out[old_rev]
    assert o.status == "superseded" and o.new_revision and o.new_revision != old_rev
    assert o.lambda_max_old == pytest.approx(0.0346964, abs=1e-6)
    assert o.lambda_max_new == pytest.approx(29.318296 * K, rel=1e-6)
    assert (o.binding_old, o.binding_new) == ("LENGTH(L1)", "LENGTH(R1)")
    assert [i[0] for i in o.inspections] == ids
    # recorded: a second run finds nothing to do
    assert old_rev not in {x.revision for x in verify_pending(svc.runtime.db)}

    c = svc.client
    got = c.get(f"/v1/tolerance-classes/{old_rev}", headers=svc.h("operator")).json()
    assert got["superseded_by"] == o.new_revision
    assert got["lambda_max"] == pytest.approx(0.0346964, abs=1e-6)  # the revision is unchanged
    assert got["links"]["superseded_by"] == f"/v1/tolerance-classes/{o.new_revision}"
    sup = c.get(got["links"]["supersession"], headers=svc.h("operator"))
    assert sup.status_code == 200, sup.text
    body = sup.json()
    assert body["new_lambda_max"] == pytest.approx(29.318296 * K, rel=1e-6)
    assert body["inspections_count"] == 2
    assert [(i["id"], i["verdict"]) for i in body["inspections"]] == list(
        zip(ids, ("pass", "fail"), strict=True)
    )
    new = c.get(f"/v1/tolerance-classes/{o.new_revision}", headers=svc.h("operator")).json()
    assert new["superseded_by"] is None and new["binding_kind"] == "LENGTH"
    assert new["verified_mechanics"] == MECHANICS_VERSION
    # the current revision is what a new create of the same parameters answers
    again = c.post(
        "/v1/tolerance-classes",
        json={"design_id": design_id, "t_vertex": 0.1 * K, "t_profile": 0.1 * K,
              "scanner_sigma": 0.02 * K},
        headers=svc.h("engineer"),
    )  # fmt: skip
    assert again.status_code == 200 and again.json()["revision"] == o.new_revision
    nope = c.get(f"/v1/tolerance-classes/{o.new_revision}/supersession", headers=svc.h("operator"))
    assert nope.status_code == 404


def test_an_unchanged_revision_is_only_recorded_as_verified(svc: Svc) -> None:
    from service.catalog import compute_class

    doc = json.loads(SEED.read_text())
    with svc.runtime.db.transaction() as s:
        part, _ = ensure_part(session=s, name="seed again")
        design, _ = register_design(session=s, part_id=part.id, name="seed", doc=doc)
        row, _ = compute_class(
            session=s, design=design, t_vertex=0.1, t_profile=0.1, scanner_sigma=None
        )
        row.verified_mechanics = None
        rev = row.revision
    out = {o.revision: o for o in verify_pending(svc.runtime.db)}
    assert out[rev].status == "verified"
    with svc.runtime.db.session() as s:
        got = repo.get_class(session=s, revision=rev)
        assert got is not None and got.superseded_by is None
        assert got.verified_mechanics == MECHANICS_VERSION


def test_the_service_rechecks_at_start_in_the_background(settings_factory: Any) -> None:
    settings = settings_factory()
    gen = start(settings)
    svc = next(gen)
    old_rev, _, _ = _store_old_class(svc)
    gen.close()
    svc2_gen = start(settings.model_copy(update={"verify_classes_seconds": 60.0}))
    svc2 = next(svc2_gen)
    try:
        assert svc2.client.get("/readyz").status_code == 200
        assert svc2.runtime.class_verifier.done.wait(120)
        got = svc2.client.get(f"/v1/tolerance-classes/{old_rev}", headers=svc2.h("operator"))
        assert got.json()["superseded_by"] is not None
    finally:
        svc2_gen.close()


def test_cli_classes_verify(
    settings_factory: Any,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    tmp_path: Path,
) -> None:
    settings = settings_factory()
    gen = start(settings)
    svc = next(gen)
    old_rev, _, ids = _store_old_class(svc)
    gen.close()
    if settings.database_schema:
        monkeypatch.setenv("JAWQC_DATABASE_SCHEMA", settings.database_schema)
    argv = ["classes", "verify", "--data-dir", str(settings.data_dir)]
    if settings.database_url:
        argv += ["--database-url", settings.database_url]
    for key in ("JAWQC_DATA_DIR", "JAWQC_DATABASE_URL"):
        monkeypatch.delenv(key, raising=False)
    capsys.readouterr()
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert f"{old_rev} SUPERSEDED by " in out
    assert "lambda_max 0.034696 mm (LENGTH(L1)) -> 0.029318 mm (LENGTH(R1))" in out
    assert all(f"inspection {i}" in out for i in ids)
    assert main([*argv, "--format", "json"]) == 0  # nothing left to re-check
    assert json.loads(capsys.readouterr().out)["revisions"] == []
    assert main([*argv, "--all", "--format", "json"]) == 0  # the current revisions again
    again = json.loads(capsys.readouterr().out)["revisions"]
    assert again and all(r["status"] == "verified" for r in again)


def test_a_class_failing_its_self_check_is_refused_and_not_stored(
    svc: Svc, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 10 item 2: the self-check is enforced by the service too. Fault injection: the
    item-1 defect is put back (a group's first member identifies the contact) and the re-check
    gets no refinement round, so J(lambda) below lambda_max still fails."""
    import core.mechanics._recheck as recheck_mod
    import core.mechanics.contacts as contacts_mod

    doc = json.loads(SEED.read_text())
    doc["jaws"]["right"]["segments"][1] = [[14.503211, 90.462045], [5.905, 95.568]]
    with svc.runtime.db.transaction() as s:
        part, _ = ensure_part(session=s, name="short R2")
        design, _ = register_design(session=s, part_id=part.id, name="short R2", doc=doc)
        design_id = design.id
    monkeypatch.setattr(contacts_mod, "_group_winner", lambda group, gaps, k: group[0])
    monkeypatch.setattr(recheck_mod, "_ROUNDS", 0)
    res = svc.client.post(
        "/v1/tolerance-classes", json={"design_id": design_id}, headers=svc.h("engineer")
    )
    assert res.status_code == 422, res.text
    assert res.headers["content-type"].startswith("application/problem+json")
    assert res.json()["type"].endswith("class-self-check")
    assert "self-check failed" in res.json()["detail"]
    listed = svc.client.get(
        f"/v1/tolerance-classes?design_id={design_id}", headers=svc.h("operator")
    ).json()
    assert listed["count"] == 0

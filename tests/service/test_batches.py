"""Batches through the real app: manifest + scans or a zip, refusals that keep nothing,
idempotent retries, restart and resume, the batch reports.

Runs on SQLite and, when it answers, on the real PostgreSQL (own schema per test).
"""

from __future__ import annotations

import csv
import io
import json
import shutil
import subprocess
import time
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest
from sqlalchemy import func, select

from service.storage.models import BatchItemRow, BatchRow, InspectionRow, JobRow, ScanRow
from tests.service.conftest import Svc, install_class, start

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

Classed = tuple[Svc, str]


def scan(
    tc: ToleranceClass,
    tmp: Path,
    *,
    side: str = "right",
    seed: int = 1,
    offsets: dict[str, tuple[float, float]] | None = None,
    n: int = 20_000,
) -> bytes:
    """A synthetic PLY scan of J(lambda_max / 2), faces moved by ``offsets`` (mm, deg)."""
    from core.scan.formats import write_scan
    from core.scan.nominal import nominal_from_class
    from core.scan.synth import SampleOptions, sample_scan, synth_jaw

    nominal = nominal_from_class(tc, side)  # type: ignore[arg-type]
    jaw = synth_jaw(nominal, (tc.lambda_max or 0.0) / 2, offsets)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=n), rng=seed)
    path = tmp / f"s-{side}-{seed}-{sorted((offsets or {}).items())}.ply"
    write_scan(pts, path)
    return path.read_bytes()


@pytest.fixture(scope="module")
def scans(
    seed_tclass: ToleranceClass, tmp_path_factory: pytest.TempPathFactory
) -> dict[str, bytes]:
    tmp = tmp_path_factory.mktemp("batch-scans")
    return {
        "good-r": scan(seed_tclass, tmp, seed=1),
        "proud-r": scan(seed_tclass, tmp, seed=2, offsets={"R1": (0.4, 0.0)}),
        "good-l": scan(seed_tclass, tmp, side="left", seed=3),
    }


MANIFEST = (
    "file,side,serial,station,operator,lot\n"
    "a.ply,right,SN-1,QC-1,ann,L-7\n"
    "b.ply,right,SN-2,QC-1,ann,L-7\n"
    "c.ply,left,SN-1,QC-2,bob,L-7\n"
    "d.ply,right,SN-3,QC-2,bob,L-8\n"
)

#: the manifest of the three readable scans
THREE = "\n".join(MANIFEST.splitlines()[:4]) + "\n"


def parts(scans: dict[str, bytes], manifest: str = MANIFEST) -> list[tuple[str, tuple[str, bytes]]]:
    return [
        ("scan", ("a.ply", scans["good-r"])),
        ("scan", ("b.ply", scans["proud-r"])),
        ("scan", ("c.ply", scans["good-l"])),
        ("scan", ("d.ply", b"ply\nformat ascii 1.0\n")),
        ("manifest", ("manifest.csv", manifest.encode())),
    ]


def post(svc: Svc, rev: str, files: Any, key: str | None = None, **data: str) -> Any:
    headers = svc.h("operator") | ({"Idempotency-Key": key} if key else {})
    return svc.client.post(
        "/v1/batches", files=files, data={"class_revision": rev} | data, headers=headers
    )


def wait(svc: Svc, location: str, timeout: float = 120.0) -> dict[str, Any]:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        body = svc.client.get(location, headers=svc.h()).json()
        assert 0.0 <= body["progress"] <= 1.0
        if body["state"] == "completed":
            return dict(body)
        time.sleep(0.2)
    raise AssertionError(f"batch not completed: {body}")


def counts(svc: Svc) -> dict[str, int]:
    with svc.runtime.db.session() as s:
        return {
            m.__tablename__: int(s.scalar(select(func.count()).select_from(m)) or 0)
            for m in (BatchRow, BatchItemRow, InspectionRow, ScanRow, JobRow)
        }


def assert_nothing_kept(svc: Svc) -> None:
    assert set(counts(svc).values()) == {0}
    assert svc.runtime.blobs.files() == []
    assert svc.runtime.blobs.temp_files() == []


def test_batch_of_scans_end_to_end(
    classed: Classed, scans: dict[str, bytes], tmp_path: Path
) -> None:
    """Four manifest rows: a good right jaw, a right jaw with a proud face, a good left jaw
    and an unreadable file. 202 at once; the items become ordinary inspections; the unreadable
    one is refused with its problem; the reports list every item."""
    svc, rev = classed
    r = post(svc, rev, parts(scans), key="shift-42")
    assert r.status_code == 202, r.text
    loc = r.headers["Location"]
    assert loc == f"/v1/batches/{r.json()['id']}"
    body = wait(svc, loc)
    assert body["progress"] == 1.0 and body["n_items"] == 4 and body["source"] == "multipart"
    assert body["counts"]["by_state"] == {
        "queued": 0,
        "running": 0,
        "completed": 3,
        "rejected": 0,
        "refused": 1,
    }
    assert body["counts"]["by_verdict"]["fail"] == 1
    items = {it["file"]: it for it in body["items"]}
    assert [it["file"] for it in body["items"]] == ["a.ply", "b.ply", "c.ply", "d.ply"]
    assert items["b.ply"]["verdict"] == "fail" and items["a.ply"]["verdict"] != "fail"
    assert items["d.ply"]["state"] == "refused" and items["d.ply"]["inspection_id"] is None
    assert items["d.ply"]["problem"]["type"] == "urn:jawqc:problem:scan-format"
    assert items["d.ply"]["problem"]["row"] == 4
    insp = svc.client.get(items["c.ply"]["links"]["inspection"], headers=svc.h()).json()
    assert (insp["serial"], insp["side"], insp["station"], insp["operator"], insp["lot"]) == (
        "SN-1",
        "left",
        "QC-2",
        "bob",
        "L-7",
    )
    assert insp["synchronous"] is False  # items are jobs, whatever their size
    lot = svc.client.get("/v1/inspections", params={"lot": "L-7"}, headers=svc.h()).json()
    assert lot["count"] == 3
    listed = svc.client.get("/v1/batches", headers=svc.h()).json()
    assert listed["count"] == 1 and listed["data"][0]["state"] == "completed"
    assert "items" not in listed["data"][0]

    # a retry with the same key and content creates nothing new
    before = counts(svc)
    again = post(svc, rev, parts(scans), key="shift-42")
    assert again.status_code == 200 and again.json()["id"] == body["id"]
    assert again.headers["Idempotency-Replayed"] == "true"
    assert counts(svc) == before
    other = post(svc, rev, parts(scans, MANIFEST.replace("L-8", "L-9")), key="shift-42")
    assert other.status_code == 422 and other.json()["type"].endswith("idempotency-key-mismatch")
    assert counts(svc) == before

    # CSV: one row per item with the columns, each lambda and profile, the worst one
    rep = svc.client.get(f"{loc}/report.csv", headers=svc.h())
    assert rep.status_code == 200 and rep.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(rep.text)))
    head = list(rows[0])
    assert head[:12] == [
        "batch",
        "inspection",
        "file",
        "serial",
        "side",
        "station",
        "operator",
        "lot",
        "created_at",
        "state",
        "verdict",
        "problem",
    ]
    assert head[-3:] == ["worst", "worst_value", "worst_limit"]
    assert {"lambda:R1.p", "lambda:L1.p", "profile:R1", "profile:L2"} <= set(head)
    assert [r["file"] for r in rows] == ["a.ply", "b.ply", "c.ply", "d.ply"]
    b = rows[1]
    assert b["verdict"] == "fail" and b["worst"] == "profile:R1"
    assert float(b["worst_value"]) > float(b["worst_limit"]) == 0.05
    assert rows[3]["state"] == "refused" and rows[3]["verdict"] == ""
    assert rows[3]["problem"].startswith("scan-format:")
    assert rows[2]["lambda:R1.p"] == "" and rows[2]["lambda:L1.p"] != ""
    doc = svc.client.get(f"{loc}/report.json", headers=svc.h()).json()
    assert doc["counts"] == body["counts"] | {} and doc["items"][1]["worst"]["name"] == "profile:R1"
    assert doc["items"][1]["disposition"]["overall"] == "rework"
    pdf = svc.client.get(f"{loc}/report.pdf", headers=svc.h())
    assert pdf.status_code == 200 and pdf.content.startswith(b"%PDF")
    if shutil.which("pdftotext"):
        (tmp_path / "b.pdf").write_bytes(pdf.content)
        text = subprocess.run(
            ["pdftotext", "-layout", str(tmp_path / "b.pdf"), "-"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        for needle in (
            "Batch inspection report",
            body["id"],
            "Failures (1)",
            "SN-2",
            "profile:R1",
            "Yield",
            "Without a verdict (1)",
            "d.ply",
            "Sign-off",
            "SN-3",
        ):
            assert needle in text, needle


def test_manifest_errors_name_each_row_and_keep_nothing(
    classed: Classed, scans: dict[str, bytes]
) -> None:
    svc, rev = classed
    bad = (
        "file,side,serial\n"
        "a.ply,right,SN-1\n"  # row 1 fine
        "b.ply,,SN-2\n"  # row 2: no side
        "x.ply,right,SN-3\n"  # row 3: unknown file
        "c.ply,right,SN-1\n"
    )  # row 4: (SN-1, right) again
    files = [
        ("scan", ("a.ply", scans["good-r"])),
        ("scan", ("b.ply", scans["good-r"])),
        ("scan", ("c.ply", scans["good-l"])),
        ("scan", ("orphan.ply", scans["good-l"])),
        ("manifest", ("m.csv", bad.encode())),
    ]
    r = post(svc, rev, files)
    assert r.status_code == 422 and r.json()["type"] == "urn:jawqc:problem:batch-manifest"
    assert [(e.get("row"), e.get("field")) for e in r.json()["errors"]] == [
        (2, "side"),
        (4, "serial"),
    ]
    fixed = bad.replace("b.ply,,", "b.ply,left,").replace("c.ply,right,SN-1", "c.ply,right,SN-4")
    r = post(svc, rev, [*files[:4], ("manifest", ("m.csv", fixed.encode()))])
    assert r.status_code == 422
    errs = {(e.get("row"), e.get("file")): e["message"] for e in r.json()["errors"]}
    assert errs == {
        (3, "x.ply"): "unknown file: no scan of this name was sent",
        (None, "orphan.ply"): "a scan with no manifest row",
    }
    r = post(svc, rev, files[:1])
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "manifest"
    r = post(
        svc, "0" * 64, [files[0], ("manifest", ("m.csv", b"file,side,serial\na.ply,right,1\n"))]
    )
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "class_revision"
    assert_nothing_kept(svc)


def _zip(entries: dict[str, bytes], *, link: str | None = None) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in entries.items():
            zf.writestr(name, data)
        if link:
            info = zipfile.ZipInfo(link)
            info.create_system, info.external_attr = 3, (0o120777 << 16)
            zf.writestr(info, "/etc/passwd")
    return buf.getvalue()


def test_archive_batch_and_unsafe_archives(classed: Classed, scans: dict[str, bytes]) -> None:
    svc, rev = classed
    man = b"file,side,serial,lot\nscans/a.ply,right,Z-1,L-1\nscans/c.ply,left,Z-1,L-1\n"
    ok = _zip(
        {
            "shift/manifest.csv": man,
            "shift/scans/a.ply": scans["good-r"],
            "shift/scans/c.ply": scans["good-l"],
        }
    )
    for name, data, code, kind in (
        (
            "bomb.zip",
            _zip(
                {
                    "manifest.csv": man,
                    "scans/a.ply": b"\0" * (40 << 20),
                    "scans/c.ply": scans["good-l"],
                }
            ),
            413,
            "payload-too-large",
        ),
        (
            "nested.zip",
            _zip(
                {
                    "manifest.csv": man,
                    "scans/a.ply": scans["good-r"],
                    "scans/c.ply": scans["good-l"],
                    "more.zip": ok,
                }
            ),
            422,
            "archive-unsafe",
        ),
        (
            "link.zip",
            _zip({"manifest.csv": man, "scans/c.ply": scans["good-l"]}, link="scans/a.ply"),
            422,
            "archive-unsafe",
        ),
        ("none.zip", _zip({"scans/a.ply": scans["good-r"]}), 422, "batch-manifest"),
        ("junk.zip", b"this is not a zip", 422, "archive-unsafe"),
    ):
        r = post(svc, rev, [("archive", (name, data))])
        assert r.status_code == code and r.json()["type"] == f"urn:jawqc:problem:{kind}", (
            name,
            r.text,
        )
    assert_nothing_kept(svc)
    r = post(svc, rev, [("archive", ("shift.zip", ok))])
    assert r.status_code == 202, r.text
    body = wait(svc, r.headers["Location"])
    assert body["source"] == "archive" and body["counts"]["by_state"]["completed"] == 2
    assert [(it["file"], it["serial"], it["side"]) for it in body["items"]] == [
        ("scans/a.ply", "Z-1", "right"),
        ("scans/c.ply", "Z-1", "left"),
    ]
    assert svc.runtime.blobs.temp_files() == []


def test_caps_answer_413_and_keep_nothing(
    settings_factory: Any, seed_tclass: ToleranceClass, scans: dict[str, bytes], tmp_path: Path
) -> None:
    size = len(scans["good-r"])
    for cap, kw in (
        ("items", {"max_batch_items": 2}),
        ("scan", {"max_upload_bytes": size - 1}),
        ("body", {"max_batch_bytes": 2 * size}),
    ):
        for svc in start(settings_factory(data_dir=tmp_path / cap, **kw)):
            rev = install_class(svc.runtime, seed_tclass)
            r = post(svc, rev, parts(scans))
            assert r.status_code == 413, (cap, r.text)
            assert r.json()["type"] == "urn:jawqc:problem:payload-too-large" and r.json()["limit"]
            assert counts(svc)["batches"] == 0 and counts(svc)["inspections"] == 0
            assert svc.runtime.blobs.files() == [] and svc.runtime.blobs.temp_files() == []


def test_batch_survives_a_restart_and_each_item_is_inspected_once(
    settings_factory: Any, seed_tclass: ToleranceClass, scans: dict[str, bytes]
) -> None:
    """Accepted with no job worker running (the process then stops); a new process with a
    pool resumes the queued items from the durable job rows; every job ran exactly once."""
    settings = settings_factory(job_workers=0)
    for svc in start(settings):
        rev = install_class(svc.runtime, seed_tclass)
        r = post(
            svc,
            rev,
            [*parts(scans)[:3], ("manifest", ("m.csv", THREE.encode()))],
        )
        assert r.status_code == 202, r.text
        loc = r.headers["Location"]
        assert r.json()["state"] == "running" and r.json()["counts"]["by_state"]["queued"] == 3
    for svc in start(settings.model_copy(update={"job_workers": 1, "bootstrap_admin": False})):
        svc.keys["admin"] = svc.keys["operator"]
        body = wait(svc, loc)
        assert body["counts"]["by_state"]["completed"] == 3
        with svc.runtime.db.session() as s:
            assert [j.attempts for j in s.scalars(select(JobRow))] == [1, 1, 1]
            assert int(s.scalar(select(func.count()).select_from(InspectionRow)) or 0) == 3


def test_interrupted_acceptance_is_completed_by_the_retry(
    classed: Classed, scans: dict[str, bytes], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The database fails while the second item is accepted (503); the client's retry with
    the same Idempotency-Key completes the batch: three inspections, none twice."""
    from service import batches
    from service.storage.faults import StorageUnwritable

    svc, rev = classed
    real = batches.accept_scan
    calls = {"n": 0}

    def flaky(**kw: Any) -> Any:
        calls["n"] += 1
        if calls["n"] == 2:
            raise StorageUnwritable("simulated: the disk went read-only")
        return real(**kw)

    monkeypatch.setattr(batches, "accept_scan", flaky)
    files = [*parts(scans)[:3], ("manifest", ("m.csv", THREE.encode()))]
    r = post(svc, rev, files, key="retry-me")
    assert r.status_code == 503, r.text
    assert counts(svc)["inspections"] == 1
    accepting = svc.client.get("/v1/batches", headers=svc.h()).json()["data"][0]
    assert accepting["state"] == "accepting"
    r = post(svc, rev, files, key="retry-me")
    assert r.status_code == 202 and r.json()["id"] == accepting["id"], r.text
    body = wait(svc, r.headers["Location"])
    assert body["counts"]["by_state"]["completed"] == 3 and counts(svc)["inspections"] == 3
    assert len({it["inspection_id"] for it in body["items"]}) == 3
    assert json.loads(json.dumps(body))["n_items"] == 3


def test_a_station_bound_key_cannot_send_rows_of_another_station(
    classed: Classed, scans: dict[str, bytes]
) -> None:
    """As for one upload: rows naming another station are refused, each named, nothing kept;
    rows without a station become the key's station."""
    svc, rev = classed
    made = svc.client.post("/v1/stations", json={"name": "QC-1"}, headers=svc.h("engineer"))
    assert made.status_code == 201, made.text
    key = svc.client.post(
        "/v1/api-keys", json={"name": "bay", "role": "operator", "station": "QC-1"}, headers=svc.h()
    )
    assert key.status_code == 201, key.text
    svc.keys["bay"] = key.json()["key"]
    r = svc.client.post(
        "/v1/batches",
        files=[*parts(scans)[:3], ("manifest", ("m.csv", THREE.encode()))],
        data={"class_revision": rev},
        headers=svc.h("bay"),
    )
    assert r.status_code == 422 and r.json()["type"] == "urn:jawqc:problem:batch-manifest"
    assert [(e["row"], e["field"]) for e in r.json()["errors"]] == [(3, "station")]
    assert counts(svc)["batches"] == 0 and counts(svc)["inspections"] == 0
    only_qc1 = "file,side,serial,station\na.ply,right,SN-1,QC-1\nc.ply,left,SN-1,\n"
    files = [
        ("scan", ("a.ply", scans["good-r"])),
        ("scan", ("c.ply", scans["good-l"])),
        ("manifest", ("m.csv", only_qc1.encode())),
    ]
    r = svc.client.post(
        "/v1/batches", files=files, data={"class_revision": rev}, headers=svc.h("bay")
    )
    assert r.status_code == 202, r.text
    body = wait(svc, r.headers["Location"])
    for it in body["items"]:
        insp = svc.client.get(it["links"]["inspection"], headers=svc.h()).json()
        assert insp["station"] == "QC-1"


def test_batch_completed_is_pushed_once_when_the_last_item_finishes(
    settings_factory: Any, seed_tclass: ToleranceClass, scans: dict[str, bytes]
) -> None:
    """The MES subscribed to batch.completed gets one signed event with the counts and the
    report links once every item is final (a refused item counts as final)."""
    from service.batch_events import complete_if_done
    from tests.service.test_webhooks import FAST, register
    from tests.service.webhook_receiver import Receiver, verified

    with Receiver() as receiver:
        for svc in start(settings_factory(**FAST)):
            rev = install_class(svc.runtime, seed_tclass)
            hook = register(svc, receiver.url, events=["batch.completed"])
            two = "file,side,serial\na.ply,right,SN-1\nd.ply,right,SN-3\n"
            files = [
                ("scan", ("a.ply", scans["good-r"])),
                ("scan", ("d.ply", b"ply\n")),
                ("manifest", ("m.csv", two.encode())),
            ]
            r = post(svc, rev, files)
            assert r.status_code == 202, r.text
            body = wait(svc, r.headers["Location"])
            (req,) = receiver.wait_for(1)
            event = verified(hook["secret"], req)
            assert event["type"] == "batch.completed"
            data = event["data"]
            assert data["batch_id"] == body["id"] and data["n_items"] == 2
            assert data["refused"] == 1 and sum(data["by_verdict"].values()) == 1
            assert data["links"]["report_pdf"] == f"/v1/batches/{body['id']}/report.pdf"
            got = svc.client.get(r.headers["Location"], headers=svc.h()).json()
            assert got["completed_at"] is not None
            with svc.runtime.db.transaction() as s:  # a second check enqueues nothing
                assert complete_if_done(session=s, batch_id=body["id"]) is False
            time.sleep(0.5)
            assert len(receiver.requests) == 1

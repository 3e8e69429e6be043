"""SPC over HTTP: a class's and a design's statistics from the stored characteristic rows,
the list filters, the three formats, 404s. Runs on SQLite and PostgreSQL.

The inspections are written through the repository (as a completed job writes them), so the
values are known exactly and the statistics can be compared with core.spc.
"""

from __future__ import annotations

import csv
import datetime as dt
import io
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from core.spc import series_stats
from service.reports.context import characteristic_records
from service.runtime import Runtime
from service.storage import repo
from tests.service.conftest import Svc

Classed = tuple[Svc, str]
T0 = dt.datetime(2026, 11, 2, 6, 0, tzinfo=dt.UTC)


def add_inspection(
    rt: Runtime,
    rev: str,
    *,
    t: dt.datetime,
    station: str,
    lot: str,
    lam: float | None,
    prof: float,
    verdict: str | None = "pass",
) -> str:
    """A finished inspection with a lambda, a profile and an admissibility characteristic."""
    chars = [
        {
            "name": "lambda:R1.p",
            "kind": "lambda",
            "feature": "R1.p",
            "value": lam,
            "lower": 0.0,
            "upper": 29.3,
            "U": 0.03,
            "decision": "conform",
            "reason": "",
        },
        {
            "name": "profile:R1",
            "kind": "profile",
            "feature": "R1",
            "value": prof,
            "lower": None,
            "upper": 0.05,
            "U": 0.01,
            "decision": "conform" if prof < 0.04 else "nonconform",
            "reason": "",
        },
        {
            "name": "admissibility",
            "kind": "admissibility",
            "feature": "jaw",
            "value": 1.0,
            "lower": 1.0,
            "upper": None,
            "U": 0.0,
            "decision": "conform",
            "reason": "",
        },
    ]
    ident = repo.new_id()
    with rt.db.transaction() as s:
        repo.add_scan(session=s, sha256="0" * 64, size=1, fmt="ply", n_points=1)
        row = repo.add_inspection(
            session=s,
            inspection_id=ident,
            class_revision=rev,
            side="right",
            serial=f"SN-{ident[:6]}",
            station=station,
            operator=None,
            lot=lot,
            scan_sha256="0" * 64,
            filename=None,
            state="completed",
            idempotency_key=None,
            fingerprint="x",
            synchronous=False,
            api_key_id=None,
        )
        row.created_at = t
        if verdict is None:
            row.state = "rejected"
        else:
            row.verdict, row.result = verdict, {"characteristics": chars}
            repo.add_characteristics(
                session=s,
                inspection_id=ident,
                rows=characteristic_records({"characteristics": chars}),
            )
    return ident


@pytest.fixture
def populated(classed: Classed) -> tuple[Svc, str, str, dict[str, Any]]:
    """40 inspections on the class (2 stations, 2 lots, 4 days, one rejected) and 10 on a
    second revision of the same design with a tighter profile limit."""
    svc, rev = classed
    rng = np.random.default_rng(3)
    truth: dict[str, Any] = {"lam": [], "lam_qc1": [], "lam_l2": [], "lam_day2": [], "b": []}
    for i in range(40):
        t = T0 + dt.timedelta(hours=2.4 * i)
        station, lot = ("QC-1" if i % 2 else "QC-2"), ("L1" if i < 20 else "L2")
        lam = float(rng.normal(14.6, 0.3))
        rejected = i == 5
        add_inspection(
            svc.runtime,
            rev,
            t=t,
            station=station,
            lot=lot,
            lam=lam,
            prof=float(abs(rng.normal(0.02, 0.01))),
            verdict=None if rejected else ("pass" if i % 7 else "fail"),
        )
        if not rejected:
            truth["lam"].append(lam)
            truth["lam_qc1"] += [lam] if station == "QC-1" else []
            truth["lam_l2"] += [lam] if lot == "L2" else []
            truth["lam_day2"] += [lam] if t.date() == dt.date(2026, 11, 3) else []
    with svc.runtime.db.transaction() as s:
        design_id = repo.get_class(session=s, revision=rev).design_id  # type: ignore[union-attr]
        rev_b = "b" * 64
        repo.store_class(
            session=s,
            design_id=design_id,
            revision=rev_b,
            t_vertex=0.1,
            t_profile=0.06,
            scanner_sigma=0.02,
            lambda_max=29.3,
            binding=None,
            document={},
        )
    for i in range(10):
        lam = float(rng.normal(14.0, 0.2))
        add_inspection(
            svc.runtime,
            rev_b,
            t=T0 + dt.timedelta(days=5, hours=i),
            station="QC-1",
            lot="L3",
            lam=lam,
            prof=0.01,
        )
        truth["b"].append(lam)
    return svc, rev, design_id, truth


def _get(svc: Svc, url: str, **params: Any) -> Any:
    r = svc.client.get(url, params=params, headers=svc.h("operator"))
    assert r.status_code == 200, r.text
    return r


def _series(doc: dict[str, Any], name: str, revision: str | None = None) -> dict[str, Any]:
    return next(
        s
        for s in doc["series"]
        if s["name"] == name and (revision is None or s["revision"] == revision)
    )


def test_class_spc_statistics_and_yields(populated: tuple[Svc, str, str, dict[str, Any]]) -> None:
    svc, rev, _, truth = populated
    doc = _get(svc, f"/v1/tolerance-classes/{rev}/spc.json").json()
    assert doc["scope"]["kind"] == "class" and doc["scope"]["part_name"] == "seed"
    lam = _series(doc, "lambda:R1.p")
    ref = series_stats(truth["lam"], lower=0.0, upper=29.3)
    assert lam["method"] == "lambda/fit-1" and lam["stats"]["n"] == 39
    assert lam["stats"]["mean"] == pytest.approx(ref.mean, rel=1e-12)
    assert lam["stats"]["cpk"]["value"] == pytest.approx(ref.cpk.value, rel=1e-12)
    assert lam["stats"]["ppk"]["value"] == pytest.approx(ref.ppk.value, rel=1e-12)
    assert lam["stats"]["individuals"]["ucl"] == pytest.approx(ref.individuals.ucl, rel=1e-12)  # type: ignore[union-attr]
    prof = _series(doc, "profile:R1")
    assert prof["stats"]["cp"]["value"] is None and prof["stats"]["cpk"]["value"] is not None
    assert _series(doc, "admissibility")["stats"] is None
    assert {s["revision"] for s in doc["series"]} == {rev}  # the class only
    y = doc["yield"]
    assert y["total"]["rejected"] == 1 and y["total"]["judged"] == 39
    assert [r["key"] for r in y["by_station"]] == ["QC-1", "QC-2"]
    assert [r["key"] for r in y["by_day"]] == [
        "2026-11-02",
        "2026-11-03",
        "2026-11-04",
        "2026-11-05",
        "2026-11-06",
    ]
    assert sum(r["fail"] for r in y["by_day"]) == y["total"]["fail"] > 0
    pts = _get(svc, f"/v1/tolerance-classes/{rev}/spc.json", points="true").json()
    assert _series(pts, "lambda:R1.p")["points"]["value"] == truth["lam"]


def test_filters_are_the_list_filters(populated: tuple[Svc, str, str, dict[str, Any]]) -> None:
    svc, rev, _, truth = populated
    url = f"/v1/tolerance-classes/{rev}/spc.json"
    qc1 = _get(svc, url, station="QC-1").json()
    assert _series(qc1, "lambda:R1.p")["stats"]["n"] == len(truth["lam_qc1"])
    assert [r["key"] for r in qc1["yield"]["by_station"]] == ["QC-1"]
    l2 = _get(svc, url, lot="L2").json()
    assert _series(l2, "lambda:R1.p")["stats"]["n"] == len(truth["lam_l2"]) == 20
    day2 = _get(
        svc, url, created_after="2026-11-03T00:00:00", created_before="2026-11-04T00:00:00Z"
    ).json()
    assert _series(day2, "lambda:R1.p")["stats"]["n"] == len(truth["lam_day2"])
    assert day2["filters"]["created_after"] == "2026-11-03T00:00:00Z"
    assert _series(day2, "lambda:R1.p")["stats"]["cpk"]["reason"].startswith("n = ")
    assert _get(svc, url, station="nowhere").json()["series"] == []


def test_design_spc_reports_every_revision_with_its_limits(
    populated: tuple[Svc, str, str, dict[str, Any]], tmp_path: Path
) -> None:
    svc, rev, design_id, truth = populated
    doc = _get(svc, f"/v1/designs/{design_id}/spc.json").json()
    assert [r["revision"] for r in doc["revisions"]] == [rev, "b" * 64]
    b = _series(doc, "lambda:R1.p", "b" * 64)
    assert b["stats"]["n"] == 10 and b["stats"]["mean"] == pytest.approx(np.mean(truth["b"]))
    assert b["stats"]["cpk"]["reason"].startswith("n = 10 < 25")
    assert _series(doc, "lambda:R1.p", rev)["stats"]["n"] == 39  # never mixed across revisions
    rows = list(csv.DictReader(io.StringIO(_get(svc, f"/v1/designs/{design_id}/spc.csv").text)))
    assert {(r["revision"][:1], r["name"]) for r in rows} >= {
        (rev[:1], "lambda:R1.p"),
        ("b", "lambda:R1.p"),
    }
    pdf = _get(svc, f"/v1/designs/{design_id}/spc.pdf")
    assert pdf.headers["content-type"] == "application/pdf"
    if shutil.which("pdftotext"):
        (tmp_path / "s.pdf").write_bytes(pdf.content)
        text = subprocess.run(
            ["pdftotext", "-layout", str(tmp_path / "s.pdf"), "-"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        for needle in (
            "SPC report",
            "every class revision of the design (2)",
            "b" * 64,
            "Individuals: lambda:R1.p",
            "Moving range: profile:R1",
            "Yield by day",
        ):
            assert needle in text, needle


def test_unknown_class_or_design_is_404(classed: Classed) -> None:
    svc, _ = classed
    for url in ("/v1/tolerance-classes/" + "9" * 64 + "/spc.json", "/v1/designs/nope/spc.pdf"):
        r = svc.client.get(url, headers=svc.h("operator"))
        assert r.status_code == 404 and r.json()["type"] == "urn:jawqc:problem:not-found"

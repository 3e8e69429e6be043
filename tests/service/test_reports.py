"""Per-inspection reports (issue 13): PDF (text via pdftotext), CSV, QIF 3 (official schema),
and the routes ``GET /v1/inspections/{id}/report.pdf|csv|qif`` on the real app."""

from __future__ import annotations

import csv
import dataclasses
import datetime as dt
import io
import shutil
import subprocess
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

from core.scan.formats import scan_from_points
from core.scan.nominal import nominal_from_class
from core.scan.pipeline import inspect_scan
from core.scan.synth import SampleOptions, sample_scan, synth_jaw
from service.reports.context import REPORT_FORMATS, ReportContext, method_of, offline_context
from service.reports.to_csv import CSV_COLUMNS, inspection_csv
from service.reports.to_pdf import inspection_pdf
from service.reports.to_qif import QIF_NAMESPACE, inspection_qif
from tests.service.conftest import Svc, synth_scan_bytes

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

QIF_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "qif3"
WHEN = dt.datetime(2026, 12, 21, 10, 30, tzinfo=dt.UTC)


def _context(tc: ToleranceClass, side: str, lam: float, offsets: Any = None, **meta: Any):
    jaw = synth_jaw(nominal_from_class(tc, side), lam, offsets)  # type: ignore[arg-type]
    pts, _ = sample_scan(jaw, SampleOptions(n_points=20000, sigma=0.02), rng=11)
    result = inspect_scan(scan_from_points(pts), tc, side)  # type: ignore[arg-type]
    return offline_context(result, tc, inspected_at=WHEN, **meta)


@pytest.fixture(scope="module")
def named_class(seed_tclass: ToleranceClass) -> ToleranceClass:
    return seed_tclass.labelled(part_name="Seed part 5-gon", design_name="Seed J_max (Table 1)")


@pytest.fixture(scope="module")
def passing(named_class: ToleranceClass) -> ReportContext:
    ctx = _context(named_class, "right", named_class.lambda_max / 2, serial="SN-PASS-1",
                   station="QC-2", operator="Ana Lima", lot="LOT-2026-51")  # fmt: skip
    assert ctx.verdict == "pass"
    return ctx


@pytest.fixture(scope="module")
def failing(named_class: ToleranceClass) -> ReportContext:
    # R1 0.2 mm proud: a rework of face R1
    ctx = _context(named_class, "right", named_class.lambda_max / 2, {"R1": (0.2, 0.0)},
                   serial="SN-FAIL-7", station="QC-2", operator="Ana Lima")  # fmt: skip
    assert ctx.verdict == "fail"
    return ctx


# --- PDF ----------------------------------------------------------------------------------


def _pdf_text(pdf: bytes, tmp_path: Path) -> str:
    assert shutil.which("pdftotext"), "pdftotext is missing: apt-get install poppler-utils"
    path = tmp_path / "report.pdf"
    path.write_bytes(pdf)
    out = subprocess.run(["pdftotext", "-layout", str(path), "-"], capture_output=True, check=True)
    return out.stdout.decode("utf-8")


def _pdf_pages(pdf: bytes, tmp_path: Path) -> tuple[int, str]:
    path = tmp_path / "info.pdf"
    path.write_bytes(pdf)
    info = subprocess.run(["pdfinfo", str(path)], capture_output=True, check=True, text=True)
    fields = dict(line.split(":", 1) for line in info.stdout.splitlines() if ":" in line)
    return int(fields["Pages"]), fields["Page size"].strip()


@pytest.mark.parametrize("which", ["passing", "failing"])
def test_pdf_text_has_serial_verdict_and_every_characteristic(
    which: str, request: pytest.FixtureRequest, tmp_path: Path
) -> None:
    ctx: ReportContext = request.getfixturevalue(which)
    pdf = inspection_pdf(ctx)
    assert pdf.startswith(b"%PDF-")
    text = _pdf_text(pdf, tmp_path)
    assert ctx.serial and ctx.serial in text
    assert ctx.verdict.upper() in text
    for c in ctx.characteristics:
        assert c["name"] in text, c["name"]
    for field in ("Seed part 5-gon", "Seed J_max (Table 1)", "QC-2", "Ana Lima", "datum",
                  "2026-12-21 10:30:00 UTC", ctx.result["class_revision"][:40], "Sign-off",
                  "Reviewed by (metrology engineer)", "0.02 mm"):  # fmt: skip
        assert field in text, field
    pages, size = _pdf_pages(pdf, tmp_path)
    assert pages == 1 and "(A4)" in size  # one A4 page


def test_pdf_of_a_failure_marks_the_rows_and_prints_the_disposition(
    failing: ReportContext, tmp_path: Path
) -> None:
    text = _pdf_text(inspection_pdf(failing), tmp_path)
    row = next(line for line in text.splitlines() if "profile:R1" in line)
    assert "NONCONFORM" in row and "REWORK" in row and row.lstrip().startswith("X")
    assert "remove 0.2" in " ".join(text.split())  # the amount of the rework
    assert "Disposition approved" in text  # a FAIL gets a disposition sign-off line
    assert "Lot" in text and "—" in text  # no lot given: shown as a dash


def test_pdf_continues_on_more_pages_when_needed(failing: ReportContext, tmp_path: Path) -> None:
    many = dict(failing.result)
    many["notes"] = [f"note {i}: " + "a long remark about the scan set-up " * 6 for i in range(40)]
    ctx = dataclasses.replace(failing, result=many)
    pdf = inspection_pdf(ctx)
    pages, _ = _pdf_pages(pdf, tmp_path)
    text = _pdf_text(pdf, tmp_path)
    assert pages >= 2 and f"page 1 of {pages}" in text and f"page {pages} of {pages}" in text
    assert "note 39" in text and "Sign-off" in text


@pytest.mark.parametrize("size_mm", [(40, 34), (90, 74)])  # batch thumbnail, report figure
def test_overlay_text_stays_inside_the_figure(failing: ReportContext, size_mm: Any) -> None:
    """No label or legend line of the overlay runs past the figure's edge (it was clipped in
    the batch report's 40 mm thumbnails)."""
    from reportlab.graphics.shapes import String
    from reportlab.lib.units import mm
    from reportlab.pdfbase.pdfmetrics import stringWidth

    from service.reports.to_pdf import overlay_figure

    assert failing.overlay is not None
    w, h = size_mm[0] * mm, size_mm[1] * mm
    fig = overlay_figure(failing.overlay, w, h)
    texts = [e for e in fig.front.contents if isinstance(e, String)]
    assert any("J_max" in t.text for t in texts)
    for t in texts:
        width = stringWidth(t.text, t.fontName, t.fontSize)
        left = t.x - (width / 2 if t.textAnchor == "middle" else 0)
        inside = left >= 0 and left + width <= w + 0.01
        assert t.text.startswith(("R", "L")) or inside, t.text
        assert 0 <= t.y <= h, t.text


def test_pdf_is_reproducible(passing: ReportContext) -> None:
    assert inspection_pdf(passing) == inspection_pdf(passing)


# --- CSV ----------------------------------------------------------------------------------


def _rows(data: bytes) -> tuple[list[str], list[dict[str, str]]]:
    reader = csv.DictReader(io.StringIO(data.decode("utf-8"), newline=""))
    rows = list(reader)
    return list(reader.fieldnames or []), rows


def test_csv_has_one_row_per_characteristic_with_the_documented_columns(
    failing: ReportContext,
) -> None:
    header, rows = _rows(inspection_csv(failing))
    assert tuple(header) == CSV_COLUMNS
    assert {"inspection", "serial", "side", "class_revision", "name", "kind", "feature",
            "method", "value", "lower", "upper", "U", "decision", "reason",
            "disposition"} <= set(header)  # fmt: skip
    chars = failing.characteristics
    assert [r["name"] for r in rows] == [c["name"] for c in chars]
    for r, c in zip(rows, chars, strict=True):
        assert r["serial"] == "SN-FAIL-7" and r["side"] == "right" and r["verdict"] == "fail"
        assert r["class_revision"] == failing.result["class_revision"]
        assert r["decision"] == c["decision"] and r["method"] == method_of(c)
        assert (float(r["value"]) if r["value"] else None) == c["value"]  # exact, no rounding
        assert (float(r["upper"]) if r["upper"] else None) == c["upper"]
    by_name = {r["name"]: r for r in rows}
    assert by_name["profile:R1"]["disposition"] == "rework"
    assert "remove" in by_name["profile:R1"]["disposition_action"]
    assert by_name["lambda:R1.p"]["method"] == "lambda/fit-1"
    assert by_name["profile:R2"]["method"] == "profile/filtered-1"  # issue 12
    old = {k: v for k, v in chars[0].items() if k != "method"}  # stored before issue 12
    assert method_of(old) == "lambda/fit-1"
    assert all(r["disposition"] == "" for r in rows if r["decision"] != "nonconform")


def test_csv_cells_never_run_as_spreadsheet_formulas(passing: ReportContext) -> None:
    ctx = dataclasses.replace(passing, serial='=HYPERLINK("http://x","y")')
    _, rows = _rows(inspection_csv(ctx))
    assert rows[0]["serial"] == '\'=HYPERLINK("http://x","y")'
    assert rows[0]["lower"] == "0.0"  # numbers stay numbers


def test_a_result_stored_without_disposition_still_gets_one(failing: ReportContext) -> None:
    old = {k: v for k, v in failing.result.items() if k != "disposition"}
    ctx = dataclasses.replace(failing, result=old)
    assert ctx.disposition == failing.result["disposition"]
    _, rows = _rows(inspection_csv(ctx))
    assert {r["name"]: r["disposition"] for r in rows}["profile:R1"] == "rework"


# --- QIF ----------------------------------------------------------------------------------


@pytest.fixture(scope="session")
def qif_schema() -> Any:
    """The official QIF 3.0 schema (ISO 23952), loaded once per test session."""
    if not (QIF_DIR / "QIFApplications" / "QIFDocument.xsd").is_file():
        pytest.skip(f"the QIF 3.0 schema folder {QIF_DIR} is absent (shared/qif3)")
    from lxml import etree

    return etree.XMLSchema(etree.parse(str(QIF_DIR / "QIFApplications" / "QIFDocument.xsd")))


def _qif(ctx: ReportContext, schema: Any) -> Any:
    from lxml import etree

    doc = etree.fromstring(inspection_qif(ctx))
    assert schema.validate(doc), "\n".join(str(e) for e in schema.error_log)
    return doc


@pytest.mark.parametrize("which", ["passing", "failing"])
def test_qif_validates_against_the_official_schema(
    which: str, request: pytest.FixtureRequest, qif_schema: Any
) -> None:
    ctx: ReportContext = request.getfixturevalue(which)
    doc = _qif(ctx, qif_schema)
    ns = {"q": QIF_NAMESPACE}
    assert doc.findtext(".//q:ActualComponent/q:SerialNumber", namespaces=ns) == ctx.serial
    status = ctx.verdict.upper()
    assert doc.findtext(".//q:MeasurementResults/q:InspectionStatus/q:InspectionStatusEnum",
                        namespaces=ns) == status  # fmt: skip
    assert doc.find(".//q:Part", ns).get("label") == "Seed part 5-gon"
    assert doc.findtext(".//q:Part/q:ModelNumber", namespaces=ns) == "Seed J_max (Table 1)"
    # every characteristic: a definition with its limits, a nominal, an item, a measurement
    n = len(ctx.characteristics)
    for block in ("CharacteristicDefinitions", "CharacteristicNominals", "CharacteristicItems"):
        assert doc.find(f".//q:{block}", ns).get("n") == str(n)
    meas = doc.find(".//q:CharacteristicMeasurements", ns)
    assert len(meas) == n
    statuses = [m.findtext("q:Status/q:CharacteristicStatusEnum", namespaces=ns) for m in meas]
    expected = {"conform": "PASS", "nonconform": "FAIL", "inconclusive": "INDETERMINATE"}
    assert statuses == [expected[c["decision"]] for c in ctx.characteristics]
    names = [
        d.findtext("q:Name", namespaces=ns) for d in doc.find(".//q:CharacteristicDefinitions", ns)
    ]
    assert names == [c["name"] for c in ctx.characteristics]
    lam = next(d for d in doc.find(".//q:CharacteristicDefinitions", ns)
               if d.findtext("q:Name", namespaces=ns) == "lambda:R1.p")  # fmt: skip
    assert float(lam.findtext("q:Tolerance/q:MaxValue", namespaces=ns)) == ctx.tclass.lambda_max
    assert float(lam.findtext("q:Tolerance/q:MinValue", namespaces=ns)) == 0.0
    # the measured features: the fitted faces and the measured vertices
    assert len(doc.findall(".//q:MeasuredFeatures/q:LineFeatureMeasurement", ns)) == 2
    assert len(doc.findall(".//q:MeasuredFeatures/q:PointFeatureMeasurement", ns)) == 4


def test_qif_of_a_failure_carries_the_disposition_and_escapes_user_text(
    failing: ReportContext, qif_schema: Any
) -> None:
    ctx = dataclasses.replace(failing, serial='SN <7> & "co"')
    doc = _qif(ctx, qif_schema)
    ns = {"q": QIF_NAMESPACE}
    assert doc.findtext(".//q:ActualComponent/q:SerialNumber", namespaces=ns) == 'SN <7> & "co"'
    prof = next(m for m in doc.find(".//q:CharacteristicMeasurements", ns)
                if m.findtext("q:Status/q:CharacteristicStatusEnum", namespaces=ns) == "FAIL")  # fmt: skip
    attrs = {a.get("name"): a.get("value") for a in prof.find("q:Attributes", ns)}
    assert attrs["disposition"] == "rework" and "remove" in attrs["disposition_action"]
    # ISO 1101 profile value = twice the largest distance from the nominal line
    value = next(c["value"] for c in ctx.characteristics if c["name"] == "profile:R1")
    assert float(prof.findtext("q:Value", namespaces=ns)) == pytest.approx(2 * value)
    assert float(prof.findtext("q:WorstPositiveDeviation", namespaces=ns)) == pytest.approx(
        0.2, abs=0.01
    )


def test_every_registered_format_renders(passing: ReportContext) -> None:
    assert [f.name for f in REPORT_FORMATS] == ["pdf", "csv", "qif"]
    for f in REPORT_FORMATS:
        assert f.render(passing)


# --- routes -------------------------------------------------------------------------------


def _upload(svc: Svc, rev: str, data: bytes, **fields: str) -> dict[str, Any]:
    form = {"class_revision": rev, "side": "right"} | fields
    r = svc.client.post("/v1/inspections", files={"scan": ("jaw.ply", data)}, data=form,
                        headers=svc.h("operator"))  # fmt: skip
    assert r.status_code == 201, r.text
    return dict(r.json())


def test_report_routes_serve_the_three_formats(
    classed: tuple[Svc, str], seed_tclass: ToleranceClass, tmp_path: Path, qif_schema: Any
) -> None:
    from lxml import etree

    svc, rev = classed
    scan = synth_scan_bytes(seed_tclass, lam=-0.5, tmp=tmp_path)  # tips beyond J_max: FAIL
    body = _upload(svc, rev, scan, serial="SN-ROUTE-3", operator="Ana Lima", station="QC-9")
    assert body["verdict"] == "fail"
    base = f"/v1/inspections/{body['id']}/report"
    pdf = svc.client.get(f"{base}.pdf", headers=svc.h("operator"))
    assert pdf.status_code == 200 and pdf.headers["content-type"] == "application/pdf"
    assert pdf.headers["content-disposition"] == 'attachment; filename="SN-ROUTE-3.pdf"'
    text = _pdf_text(pdf.content, tmp_path)
    assert "SN-ROUTE-3" in text and "FAIL" in text and body["id"] in text
    assert "seed" in text  # part and design names from the service's records
    got = svc.client.get(f"{base}.csv", headers=svc.h("operator"))
    assert got.status_code == 200 and got.headers["content-type"].startswith("text/csv")
    _, rows = _rows(got.content)
    assert len(rows) == len(body["result"]["characteristics"])
    assert {r["inspection"] for r in rows} == {body["id"]}
    assert {r["disposition"] for r in rows if r["decision"] == "nonconform"} == {"rework"}
    qif = svc.client.get(f"{base}.qif", headers=svc.h("operator"))
    assert qif.status_code == 200 and qif.headers["content-type"] == "application/xml"
    assert qif_schema.validate(etree.fromstring(qif.content)), qif_schema.error_log


def test_a_download_is_the_same_bytes_as_octet_stream_when_only_that_is_accepted(
    classed: tuple[Svc, str], seed_tclass: ToleranceClass, tmp_path: Path
) -> None:
    """Downloads are published as their own type and as octet-stream (generated clients):
    a client accepting octet-stream alone gets the same bytes under that type; a browser's
    Accept, a wildcard or the real type keep the real type."""
    svc, rev = classed
    body = _upload(svc, rev, synth_scan_bytes(seed_tclass, lam=5.0, tmp=tmp_path))
    url = f"/v1/inspections/{body['id']}/report.pdf"
    real = svc.client.get(url, headers=svc.h("operator"))
    octet = svc.client.get(url, headers=svc.h("operator") | {"Accept": "application/octet-stream"})
    assert octet.status_code == 200
    assert octet.headers["content-type"] == "application/octet-stream"
    assert octet.content == real.content and octet.content.startswith(b"%PDF")
    assert octet.headers["content-disposition"] == real.headers["content-disposition"]
    for accept in ("*/*", "application/pdf, application/octet-stream;q=0.5",
                   "text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8"):  # fmt: skip
        r = svc.client.get(url, headers=svc.h("operator") | {"Accept": accept})
        assert r.headers["content-type"] == "application/pdf", accept
    svg = svc.client.get(
        f"/v1/inspections/{body['id']}/overlay.svg",
        headers=svc.h("operator") | {"Accept": "application/octet-stream"},
    )
    assert svg.headers["content-type"] == "application/octet-stream"
    assert svg.content.lstrip().startswith(b"<")


def test_report_routes_answer_404_and_409_as_problems(
    classed: tuple[Svc, str], seed_tclass: ToleranceClass, tmp_path: Path
) -> None:
    svc, rev = classed
    for f in REPORT_FORMATS:
        r = svc.client.get(
            f"/v1/inspections/00000000-0000-0000-0000-000000000000/report.{f.extension}",
            headers=svc.h("operator"),
        )
        assert r.status_code == 404 and r.headers["content-type"] == "application/problem+json"
    metres = synth_scan_bytes(seed_tclass, scale=0.001, tmp=tmp_path)  # accepted, then rejected
    body = _upload(svc, rev, metres)
    assert body["state"] == "rejected"
    for f in REPORT_FORMATS:
        r = svc.client.get(f"/v1/inspections/{body['id']}/report.{f.extension}",
                           headers=svc.h("operator"))  # fmt: skip
        assert r.status_code == 409, r.text
        assert r.headers["content-type"] == "application/problem+json"
        assert r.json()["type"].endswith("inspection-not-completed")

"""SPC report from stored rows: series per (revision, name, method), yields, JSON, CSV, PDF."""

from __future__ import annotations

import csv
import datetime as dt
import io
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from core.spc import series_stats
from service.reports.spc_pdf import spc_pdf
from service.reports.spc_report import SPC_CSV_COLUMNS, RevisionInfo, build_spc, spc_csv, spc_json

T0 = dt.datetime(2026, 12, 1, 8, 0, tzinfo=dt.UTC)
REV_A, REV_B = "a" * 64, "b" * 64


def _rows(rng: np.random.Generator) -> tuple[list[tuple], list[tuple], dict[str, list[float]]]:
    """40 inspections over 4 days at two stations on class A, then 10 on class B; one
    rejected scan; lambda:R1.p measured by fit-1 then (last 5 of A) by a new method fit-2."""
    values, insp = [], []
    truth: dict[str, list[float]] = {"fit-1": [], "fit-2": [], "profile": [], "B": []}
    for i in range(50):
        t = T0 + dt.timedelta(hours=2.4 * i)
        ident, rev = f"i{i:03d}", REV_A if i < 40 else REV_B
        station = "QC-1" if i % 2 else "QC-2"
        lam = float(rng.normal(14.6, 0.4))
        prof = float(abs(rng.normal(0.02, 0.008)))
        verdict = "pass" if prof < 0.04 else "fail"
        if i == 7:
            insp.append((ident, t, station, rev, "rejected", None))
            continue
        method = "lambda/fit-2" if 35 <= i < 40 else "lambda/fit-1"
        upper = 29.3 if rev == REV_A else 28.0
        values.append(
            (ident, rev, "lambda:R1.p", "lambda", "R1.p", method, lam, 0.0, upper, "conform")
        )
        values.append(
            (
                ident,
                rev,
                "profile:R1",
                "profile",
                "R1",
                "profile/fit-1",
                prof,
                None,
                0.05,
                "conform" if prof < 0.04 else "nonconform",
            )
        )
        values.append(
            (
                ident,
                rev,
                "vertex:R2.q",
                "vertex_position",
                "R2.q",
                "vertex/fit-1",
                None if i % 10 == 3 else 0.01,
                None,
                0.1,
                "conform",
            )
        )
        values.append(
            (
                ident,
                rev,
                "admissibility",
                "admissibility",
                "jaw",
                "admissibility/problem1-1",
                1.0,
                1.0,
                None,
                "conform",
            )
        )
        insp.append((ident, t, station, rev, "completed", verdict))
        if rev == REV_B:
            truth["B"].append(lam)
        else:
            truth["fit-2" if method.endswith("2") else "fit-1"].append(lam)
            truth["profile"].append(prof)
    return values, insp, truth


@pytest.fixture(scope="module")
def report():  # type: ignore[no-untyped-def]
    values, insp, truth = _rows(np.random.default_rng(13))
    revs = [RevisionInfo(REV_A, T0, 29.3, 0.1, 0.1), RevisionInfo(REV_B, T0, 28.0, 0.1, 0.1)]
    rep = build_spc(
        scope={
            "kind": "design",
            "design_id": "d1",
            "design_name": "seed",
            "part_name": "seed part",
        },
        filters={"station": None, "created_after": T0},
        revisions=revs,
        values=values,
        inspections=insp,
        now=T0,
    )
    return rep, truth


def test_series_never_mix_methods_or_revisions(report) -> None:  # type: ignore[no-untyped-def]
    rep, truth = report
    keys = [(s.revision[:1], s.name, s.method) for s in rep.series]
    assert keys == [
        ("a", "lambda:R1.p", "lambda/fit-1"),
        ("a", "profile:R1", "profile/fit-1"),
        ("a", "vertex:R2.q", "vertex/fit-1"),
        ("a", "admissibility", "admissibility/problem1-1"),
        ("a", "lambda:R1.p", "lambda/fit-2"),
        ("b", "lambda:R1.p", "lambda/fit-1"),
        ("b", "profile:R1", "profile/fit-1"),
        ("b", "vertex:R2.q", "vertex/fit-1"),
        ("b", "admissibility", "admissibility/problem1-1"),
    ]
    by = {(s.revision[:1], s.name, s.method): s for s in rep.series}
    fit1 = by[("a", "lambda:R1.p", "lambda/fit-1")]
    assert fit1.values == truth["fit-1"] and (fit1.lower, fit1.upper) == (0.0, 29.3)
    ref = series_stats(truth["fit-1"], lower=0.0, upper=29.3)
    assert fit1.stats is not None and fit1.stats.cpk == ref.cpk and fit1.stats.pp == ref.pp
    assert fit1.stats.cpk.value is not None  # 34 values >= 25
    fit2 = by[("a", "lambda:R1.p", "lambda/fit-2")]
    assert fit2.values == truth["fit-2"] and fit2.stats is not None
    assert fit2.stats.cpk.value is None and fit2.stats.cpk.reason.startswith("n = 5 < 25")
    b = by[("b", "lambda:R1.p", "lambda/fit-1")]
    assert b.upper == 28.0 and b.values == truth["B"]  # limits per revision
    vertex = by[("a", "vertex:R2.q", "vertex/fit-1")]
    assert vertex.n_missing == 4 and len(vertex.values) == 35
    adm = by[("a", "admissibility", "admissibility/problem1-1")]
    assert adm.stats is None and adm.decisions["conform"] == 39
    assert any("more than one method" in n for n in rep.notes)


def test_yield_by_station_and_day(report) -> None:  # type: ignore[no-untyped-def]
    rep, _ = report
    tot = rep.yield_total
    assert tot.rejected == 1 and tot.judged == 49
    assert sum(r.judged for r in rep.yield_by_station) == 49
    assert [r.key for r in rep.yield_by_station] == ["QC-1", "QC-2"]
    days = [r.key for r in rep.yield_by_day]
    assert days == [
        "2026-12-01",
        "2026-12-02",
        "2026-12-03",
        "2026-12-04",
        "2026-12-05",
        "2026-12-06",
    ]
    assert sum(r.passed for r in rep.yield_by_day) == tot.passed
    assert tot.yield_ == pytest.approx(tot.passed / 49)


def test_json_and_csv_carry_the_statistics(report) -> None:  # type: ignore[no-untyped-def]
    rep, truth = report
    doc = json.loads(spc_json(rep))
    assert doc["rules"] == {"min_n_index": 25, "min_n_limits": 20}
    assert "Cpk" in doc["formulas"] and doc["yield"]["total"]["rejected"] == 1
    s0 = doc["series"][0]
    assert s0["stats"]["n"] == len(truth["fit-1"]) and "points" not in s0
    assert s0["stats"]["cp"]["value"] == pytest.approx(rep.series[0].stats.cp.value)
    with_points = json.loads(spc_json(rep, points=True))["series"][0]["points"]
    assert with_points["value"] == truth["fit-1"] and len(with_points["inspection"]) == 34
    rows = list(csv.DictReader(io.StringIO(spc_csv(rep).decode())))
    assert tuple(rows[0]) == SPC_CSV_COLUMNS and len(rows) == len(rep.series)
    assert rows[0]["name"] == "lambda:R1.p" and rows[0]["n"] == "34"
    assert float(rows[0]["cpk"]) == pytest.approx(rep.series[0].stats.cpk.value)
    assert rows[1]["cp"] == "" and rows[1]["cpu"] == rows[1]["cpk"] != ""  # profile: one-sided
    assert rows[4]["cpk"] == "" and rows[4]["index_note"].startswith("n = 5 < 25")
    assert rows[3]["index_note"] == "attribute (0/1): no index"


@pytest.mark.skipif(shutil.which("pdftotext") is None, reason="pdftotext (poppler-utils) absent")
def test_pdf_has_yields_capability_and_charts(report, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    rep, _ = report
    body = spc_pdf(rep)
    assert body.startswith(b"%PDF")
    (tmp_path / "spc.pdf").write_bytes(body)
    text = subprocess.run(
        ["pdftotext", "-layout", str(tmp_path / "spc.pdf"), "-"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    for needle in (
        "SPC report",
        "seed part",
        "Yield by station",
        "Yield by day",
        "QC-1",
        "Capability per characteristic",
        "lambda/fit-2",
        "profile:R1",
        "lambda per tip",
        "profile per contact face",
        "Individuals: lambda:R1.p",
        "Moving range: profile:R1",
        "n >= 25",
        "Cpk = min(Cpu, Cpl)",
        REV_B,
    ):
        assert needle in text, needle
    assert "n = 5 < 25 values" in text  # the reason an index is absent
    assert "page 1 of" in text

"""QIF 3.0 Results document (ISO 23952) of one inspection, valid against the official schema.

Written with the standard library's ElementTree; nothing user-supplied is ever parsed as XML
(serials and names are only ever element text or attribute values, escaped by the writer).
The mapping (docs/formats.md "QIF 3 Results"):

* ``Product``: one ``Part`` labelled with the part name, ``ModelNumber`` = the design name,
  ``Version`` = the class revision; ``ActualComponent``: the serial, the lot, the operator and
  the inspection's status.
* ``DatumDefinitions`` D1 (plate back), D2 (plate bottom), D3 (side face y = 0) and one
  datum reference frame D1|D2|D3 (DESIGN.md §2).
* ``Features``: each contact face is a line feature (nominal = the J_max segment, its
  location the segment's p, direction p -> q, length); each segment endpoint is a point
  feature (nominal = the J_max endpoint). Points are in the W frame at the final grasp, mm,
  in the profile plane y = 0 (the jaw is an extrusion along y).
* ``Characteristics``: ``profile:F`` is a ``LineProfileCharacteristic`` (tolerance value =
  the zone width t_profile, to D1|D2|D3); ``lambda:T`` and ``vertex:V`` are
  ``UserDefinedLinearCharacteristic`` s with their limits (lambda in [0, lambda_max], target
  lambda_max / 2; vertex distance <= t_vertex) and ``WhatToMeasure`` saying what the number
  is; ``admissibility`` is a ``UserDefinedAttributeCharacteristic`` (Problem (1)).
* ``Results``: the measured features (fitted face lines and measured vertices), one
  measurement per characteristic with its status (conform = PASS, nonconform = FAIL,
  inconclusive = INDETERMINATE), its value with ``combinedUncertainty`` = U / 2 (the standard
  uncertainty; U is expanded with k = 2) and, on a FAIL, the disposition as attributes; the
  overall ``InspectionStatus`` (PASS / FAIL; an inconclusive verdict is ``UNKNOWN``, with the
  verdict spelled out in the results' attributes).

A profile measurement's ``Value`` is the ISO 1101 profile value, i.e. twice the largest
distance of the fitted line from the nominal (the jawqc characteristic's value is that
distance, limit t_profile / 2); ``WorstPositiveDeviation`` / ``WorstNegativeDeviation``
are the signed end deviations along the outward normal (+ = proud, material in excess).
"""

from __future__ import annotations

import math
import uuid
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from decimal import Decimal
from typing import Any

import numpy as np

from service.reports.context import ReportContext, method_of

__all__ = ["QIF_NAMESPACE", "inspection_qif"]

QIF_NAMESPACE = "http://qifstandards.org/xsd/qif3"
_XSI = "http://www.w3.org/2001/XMLSchema-instance"
_NS_UUID = uuid.UUID("6f1f5b52-6a3e-4a8e-9c61-0c8f3d2a7b11")  # jawqc's namespace for QPIds

_CHAR_STATUS = {"conform": "PASS", "nonconform": "FAIL", "inconclusive": "INDETERMINATE"}
_INSPECTION_STATUS = {"pass": "PASS", "fail": "FAIL", "inconclusive": "UNKNOWN"}


def _dec(x: float) -> str:
    """xs:decimal text (fixed point, shortest round-trip digits; never an exponent)."""
    return format(Decimal(repr(float(x))), "f")


def _q(tag: str) -> str:
    return f"{{{QIF_NAMESPACE}}}{tag}"


def _point(xz: Sequence[float] | np.ndarray) -> str:
    return f"{_dec(xz[0])} 0 {_dec(xz[1])}"


def _vector(xz: Sequence[float] | np.ndarray) -> str:
    n = math.hypot(float(xz[0]), float(xz[1]))
    return f"{_dec(float(xz[0]) / n)} 0 {_dec(float(xz[1]) / n)}"


class _Doc:
    """Element builder that hands out QIF ids (1, 2, ...) and remembers the largest."""

    def __init__(self) -> None:
        self.next_id = 1

    def new_id(self) -> str:
        i = self.next_id
        self.next_id += 1
        return str(i)

    @staticmethod
    def sub(parent: ET.Element, tag: str, text: str | None = None, **attrib: str) -> ET.Element:
        el = ET.SubElement(parent, _q(tag), attrib)
        if text is not None:
            el.text = text
        return el

    def with_id(self, parent: ET.Element, tag: str, **attrib: str) -> tuple[ET.Element, str]:
        ident = self.new_id()
        return self.sub(parent, tag, id=ident, **attrib), ident

    def ids(self, parent: ET.Element, tag: str, ids: Sequence[str]) -> ET.Element:
        el = self.sub(parent, tag, n=str(len(ids)))
        for i in ids:
            self.sub(el, "Id", i)
        return el


def _attributes(b: _Doc, parent: ET.Element, values: Mapping[str, Any]) -> None:
    items = [(k, v) for k, v in values.items() if v is not None and v != ""]
    if not items:
        return
    el = b.sub(parent, "Attributes", n=str(len(items)))
    for k, v in items:
        b.sub(el, "AttributeStr", name=k, value=str(v))


def _measured_value(b: _Doc, parent: ET.Element, tag: str, value: float, U: float) -> None:
    attrs = {"combinedUncertainty": _dec(U / 2)} if U > 0 else {}
    b.sub(parent, tag, _dec(value), **attrs)


def inspection_qif(ctx: ReportContext) -> bytes:
    """The QIF 3.0 Results document (UTF-8 XML bytes) of the inspection in ``ctx``."""
    ET.register_namespace("", QIF_NAMESPACE)
    ET.register_namespace("xsi", _XSI)
    b = _Doc()
    res, nom = ctx.result, ctx.nominal
    seed = f"{ctx.inspection_id or ''}|{res.get('class_revision', '')}|{ctx.serial or ''}|{ctx.timestamp}"
    root = ET.Element(
        _q("QIFDocument"),
        {
            "versionQIF": "3.0.0",
            "idMax": "0",
            f"{{{_XSI}}}schemaLocation": f"{QIF_NAMESPACE} ../QIFApplications/QIFDocument.xsd",
        },
    )
    b.sub(root, "QPId", str(uuid.uuid5(_NS_UUID, "doc|" + seed)))
    version = b.sub(root, "Version")
    b.sub(version, "TimeCreated", ctx.timestamp)
    header = b.sub(root, "Header")
    app = b.sub(header, "Application")
    b.sub(app, "Name", f"jawqc {ctx.version}".strip())
    b.sub(
        header, "Description", "Scan inspection of a robot gripper jaw against its tolerance class"
    )
    standards = b.sub(root, "StandardsDefinitions", n="1")
    std, std_id = b.with_id(standards, "Standard")
    b.sub(b.sub(std, "Organization"), "StandardsOrganizationEnum", "ISO")
    b.sub(std, "Designator", "1101")
    b.sub(std, "Year", "2017")
    b.sub(
        std,
        "Description",
        "line profile of the contact faces; decisions by ISO 14253-1 with U (k = 2)",
    )
    units = b.sub(b.sub(root, "FileUnits"), "PrimaryUnits")
    lin = b.sub(units, "LinearUnit")
    b.sub(lin, "SIUnitName", "meter")
    b.sub(lin, "UnitName", "mm")
    b.sub(b.sub(lin, "UnitConversion"), "Factor", "0.001")

    # datums D1 | D2 | D3 and their reference frame
    ddefs = b.sub(root, "DatumDefinitions", n="3")
    datum_ids = []
    for label, what in (("D1", "plate back"), ("D2", "plate bottom"), ("D3", "side face y = 0")):
        d, ident = b.with_id(ddefs, "DatumDefinition")
        _attributes(b, d, {"face": what})
        b.sub(d, "DatumLabel", label)
        datum_ids.append(ident)
    drfs = b.sub(root, "DatumReferenceFrames", n="1")
    drf, drf_id = b.with_id(drfs, "DatumReferenceFrame")
    datums = b.sub(drf, "Datums", n="3")
    for ident, prec in zip(datum_ids, ("PRIMARY", "SECONDARY", "TERTIARY"), strict=True):
        datum = b.sub(datums, "Datum")
        simple = b.sub(datum, "SimpleDatum")
        b.sub(simple, "DatumDefinitionId", ident)
        b.sub(simple, "MaterialModifier", "NONE")
        b.sub(simple, "ReferencedComponent", "ACTUAL")
        b.sub(b.sub(datum, "Precedence"), "PrecedenceEnum", prec)
    b.sub(drf, "Name", "D1|D2|D3")

    # product
    part_set = b.sub(b.sub(root, "Product"), "PartSet", n="1")
    part_attrs = {"label": ctx.part_name} if ctx.part_name else {}
    part, _ = b.with_id(part_set, "Part", **part_attrs)
    _attributes(b, part, {"side": ctx.side, "design": ctx.design_name})
    if ctx.part_name:
        b.sub(b.sub(part, "Header"), "Name", ctx.part_name)
    b.sub(part, "ModelNumber", ctx.design_name or "-")
    b.sub(part, "Version", str(res.get("class_revision", "")))

    # features: the contact faces (lines) and their endpoints (points)
    labels = nom.labels()
    features = b.sub(root, "Features")
    fdefs = b.sub(features, "FeatureDefinitions", n=str(3 * nom.m))
    fnoms = b.sub(features, "FeatureNominals", n=str(3 * nom.m))
    fitems = b.sub(features, "FeatureItems", n=str(3 * nom.m))
    face_item: dict[str, str] = {}
    point_item: dict[str, str] = {}
    for k, lab in enumerate(labels):
        p, q = nom.segments[k]
        _, ldef_id = b.with_id(fdefs, "LineFeatureDefinition")
        lnom, lnom_id = b.with_id(fnoms, "LineFeatureNominal")
        b.sub(lnom, "FeatureDefinitionId", ldef_id)
        b.sub(lnom, "Location", _point(p))
        b.sub(lnom, "Direction", _vector(q - p))
        b.sub(lnom, "Length", _dec(float(np.hypot(*(q - p)))))
        b.sub(lnom, "Normal", _vector(nom.outward_normal(k)))
        litem, face_item[lab] = b.with_id(fitems, "LineFeatureItem")
        _attributes(b, litem, {"role": "contact face (J_max segment)"})
        b.sub(litem, "FeatureNominalId", lnom_id)
        b.sub(litem, "FeatureName", lab)
        b.sub(
            b.sub(b.sub(b.sub(litem, "DeterminationMode"), "Checked"), "CheckDetails"), "Measured"
        )
        for end in (0, 1):
            elab = f"{lab}.{'pq'[end]}"
            _, pdef_id = b.with_id(fdefs, "PointFeatureDefinition")
            pnom, pnom_id = b.with_id(fnoms, "PointFeatureNominal")
            b.sub(pnom, "FeatureDefinitionId", pdef_id)
            b.sub(pnom, "Location", _point(nom.segments[k, end]))
            pitem, point_item[elab] = b.with_id(fitems, "PointFeatureItem")
            role = "contact vertex" if bool(nom.fixed[k, end]) else "tip"
            _attributes(b, pitem, {"role": role})
            b.sub(pitem, "FeatureNominalId", pnom_id)
            b.sub(pitem, "FeatureName", elab)
            det = b.sub(b.sub(pitem, "DeterminationMode"), "Checked")
            b.sub(b.sub(det, "CheckDetails"), "Measured")

    # characteristics: definitions, nominals, items
    chars = ctx.characteristics
    cl = b.sub(root, "Characteristics")
    b.sub(cl, "FormalStandardId", std_id)
    cdefs = b.sub(cl, "CharacteristicDefinitions", n=str(len(chars)))
    cnoms = b.sub(cl, "CharacteristicNominals", n=str(len(chars)))
    citems = b.sub(cl, "CharacteristicItems", n=str(len(chars)))
    item_of: dict[str, tuple[str, str]] = {}  # name -> (measurement tag, item id)
    for c in chars:
        kind, name, feature = str(c["kind"]), str(c["name"]), str(c.get("feature", ""))
        if kind == "profile":
            base = "LineProfileCharacteristic"
        elif kind == "admissibility":
            base = "UserDefinedAttributeCharacteristic"
        else:
            base = "UserDefinedLinearCharacteristic"
        cdef, cdef_id = b.with_id(cdefs, f"{base}Definition")
        _attributes(b, cdef, {"jawqc_kind": kind, "method": method_of(c)})
        b.sub(cdef, "Name", name)
        if kind == "profile":
            b.sub(cdef, "ToleranceValue", _dec(2.0 * float(c["upper"])))
            b.sub(cdef, "DatumReferenceFrameId", drf_id)
        elif kind == "admissibility":
            b.sub(
                cdef,
                "WhatToMeasure",
                "Problem (1) on the measured jaw: admissible, with the class's A and A' identified",
            )
        else:
            tol = b.sub(cdef, "Tolerance")
            if c.get("upper") is not None:
                b.sub(tol, "MaxValue", _dec(float(c["upper"])))
            if c.get("lower") is not None:
                b.sub(tol, "MinValue", _dec(float(c["lower"])))
            if c.get("upper") is None and c.get("lower") is None:
                cdef.remove(tol)
                b.sub(cdef, "NonTolerance", "MEASURED")
            else:
                b.sub(tol, "DefinedAsLimit", "true")
            if kind == "lambda":
                what = (
                    f"lambda_i of tip {feature}: signed distance of the measured tip from the "
                    "J_max tip along its segment, + toward the segment interior (mm)"
                )
            elif kind == "defect":
                what = (
                    f"local defect of contact face {feature} outside the profile zone: height of "
                    "the filtered surface above (burr) or below (dent, chip) the fitted face (mm)"
                )
            else:
                what = (
                    f"distance of the measured vertex {feature} from the class's "
                    f"{'A' if ctx.side == 'right' else 'A prime'} (mm)"
                )
            b.sub(cdef, "WhatToMeasure", what)
        cnom, cnom_id = b.with_id(cnoms, f"{base}Nominal")
        b.sub(cnom, "CharacteristicDefinitionId", cdef_id)
        b.sub(cnom, "Name", name)
        if kind == "lambda" and c.get("upper") is not None:
            b.sub(cnom, "TargetValue", _dec(0.5 * float(c["upper"])))
        elif kind == "profile":
            k = labels.index(feature)
            b.sub(cnom, "Vector", _vector(nom.outward_normal(k)))
        elif kind == "admissibility":
            b.sub(b.sub(cnom, "PassValues", n="1"), "StringValue", "admissible")
            b.sub(b.sub(cnom, "FailValues", n="1"), "StringValue", "not admissible")
        citem, citem_id = b.with_id(citems, f"{base}Item")
        b.sub(citem, "Name", name)
        feats = [face_item[feature]] if feature in face_item else []
        feats += [point_item[feature]] if feature in point_item else []
        if feats:
            b.ids(citem, "FeatureItemIds", feats)
        b.sub(citem, "CharacteristicNominalId", cnom_id)
        item_of[name] = (f"{base}Measurement", citem_id)

    # results
    results = b.sub(root, "Results")
    mrs = b.sub(results, "MeasurementResultsSet", n="1")
    mr, _ = b.with_id(mrs, "MeasurementResults")
    _attributes(
        b,
        mr,
        {
            "verdict": ctx.verdict,
            "class_revision": res.get("class_revision"),
            "alignment": res.get("alignment"),
            "scanner_sigma_mm": _dec(float(ctx.tclass.scanner_sigma)),
            "station": ctx.station,
            "inspection": ctx.inspection_id,
            "disposition": (ctx.disposition or {}).get("summary"),
        },
    )
    b.sub(mr, "ThisResultsInstanceQPId", str(uuid.uuid5(_NS_UUID, "results|" + seed)))
    segs = {str(s["label"]): s for s in res.get("segments", [])}
    measured: list[tuple[str, str, Any]] = []  # (tag, item id, payload)
    for lab in labels:
        s = segs.get(lab) or {}
        if s.get("p") is not None and s.get("q") is not None:
            measured.append(("Line", face_item[lab], s))
        for end in (0, 1):
            pt = s.get("pq"[end])
            if pt is not None:
                measured.append(("Point", point_item[f"{lab}.{'pq'[end]}"], pt))
    fmeas = b.sub(mr, "MeasuredFeatures", n=str(len(measured)))
    feature_meas: dict[str, str] = {}
    for tag, item_id, payload in measured:
        el, ident = b.with_id(fmeas, f"{tag}FeatureMeasurement")
        b.sub(el, "FeatureItemId", item_id)
        if tag == "Line":
            p, q = np.asarray(payload["p"], float), np.asarray(payload["q"], float)
            b.sub(el, "Location", _point(p))
            b.sub(el, "Direction", _vector(q - p))
            b.sub(el, "Length", _dec(float(np.hypot(*(q - p)))))
            if payload.get("rms") is not None:
                b.sub(el, "Form", _dec(float(payload["rms"])))
        else:
            b.sub(el, "Location", _point(payload))
        feature_meas[item_id] = ident
    mchars = b.sub(b.sub(mr, "MeasuredCharacteristics"), "CharacteristicMeasurements")
    mchars.set("n", str(len(chars)))
    for c in chars:
        name, kind = str(c["name"]), str(c["kind"])
        tag, item_id = item_of[name]
        el, _ = b.with_id(mchars, tag)
        act = ctx.action_for(name) or {}
        _attributes(
            b,
            el,
            {
                "decision": c.get("decision"),
                "reason": c.get("reason"),
                "jawqc_value_mm": None
                if kind == "admissibility" or c.get("value") is None
                else _dec(float(c["value"])),
                "jawqc_U_k2_mm": None
                if kind == "admissibility"
                else _dec(float(c.get("U") or 0.0)),
                "disposition": act.get("category"),
                "disposition_action": act.get("instruction"),
            },
        )
        status = b.sub(el, "Status")
        b.sub(status, "CharacteristicStatusEnum", _CHAR_STATUS[str(c["decision"])])
        b.sub(el, "CharacteristicItemId", item_id)
        feature = str(c.get("feature", ""))
        fm = [
            feature_meas[i]
            for i in (face_item.get(feature), point_item.get(feature))
            if i is not None and i in feature_meas
        ]
        if fm:
            b.ids(el, "FeatureMeasurementIds", fm)
        value = c.get("value")
        if value is None:
            continue
        U = float(c.get("U") or 0.0)
        if kind == "admissibility":
            b.sub(el, "Value", "admissible" if float(value) >= 1.0 else "not admissible")
        elif kind == "profile":
            _measured_value(b, el, "Value", 2.0 * float(value), 2.0 * U)
            k = labels.index(feature)
            devs = _signed_deviations(
                segs.get(feature) or {}, nom.segments[k, 0], nom.outward_normal(k)
            )
            if devs:
                b.sub(el, "WorstPositiveDeviation", _dec(max(0.0, max(devs))))
                b.sub(el, "WorstNegativeDeviation", _dec(min(0.0, min(devs))))
        else:
            _measured_value(b, el, "Value", float(value), U)
    b.sub(b.sub(mr, "InspectionStatus"), "InspectionStatusEnum", _INSPECTION_STATUS[ctx.verdict])
    acs_set = b.sub(b.sub(results, "ActualComponentSets", n="1"), "ActualComponentSet", n="1")
    comp, comp_id = b.with_id(acs_set, "ActualComponent")
    b.ids(mr, "ActualComponentIds", [comp_id])
    if ctx.serial:
        b.sub(comp, "SerialNumber", ctx.serial)
    b.sub(b.sub(comp, "Status"), "InspectionStatusEnum", _INSPECTION_STATUS[ctx.verdict])
    trace = b.sub(comp, "Traceability")
    if ctx.lot:
        b.sub(trace, "LotNumber", ctx.lot)
    if ctx.inspection_id:
        b.sub(trace, "ReportNumber", ctx.inspection_id)
    b.sub(trace, "InspectionStart", ctx.timestamp)
    if ctx.operator:
        b.sub(b.sub(trace, "InspectionOperator"), "Name", ctx.operator)
    if len(trace) == 0:
        comp.remove(trace)

    root.set("idMax", str(b.next_id - 1))
    # the results tree must follow MeasuredFeatures -> MeasuredCharacteristics ->
    # InspectionStatus -> ActualComponentIds: ActualComponentIds was appended last, as required
    ET.indent(root, space="  ")
    return bytes(ET.tostring(root, encoding="utf-8", xml_declaration=True)) + b"\n"


def _signed_deviations(seg: Mapping[str, Any], p0: np.ndarray, n0: np.ndarray) -> list[float]:
    out = []
    for key in ("p", "q"):
        w = seg.get(key)
        if w is not None:
            out.append(float((np.asarray(w, dtype=np.float64) - p0) @ n0))
    return out

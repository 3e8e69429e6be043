"""Inspections (scan uploads), their typed result, and their jobs.

The scan formats come from the registry ``core.scan.formats``; the result's enums are
core's (``core.scan.judgement``, ``core.typed``), so the contract changes with them.
"""

from __future__ import annotations

import datetime as dt
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BaseModel, Field

from core.scan.disposition import DispositionCategory
from core.scan.formats import format_names
from core.scan.judgement import CharacteristicKind, Decision, InspectionVerdict
from core.typed import AlignmentMode, AlignmentUsed, Side
from service.schemas.common import Links, Strict
from service.storage.models import InspectionRow, JobRow, ScanRow

__all__ = [
    "SCAN_FORMATS",
    "AlignmentMode",
    "BudgetComponent",
    "CharacteristicDetails",
    "CharacteristicResult",
    "DatumPlaneFit",
    "DatumResult",
    "DatumSideWalls",
    "DispositionActionResult",
    "DispositionResult",
    "InspectionMetadata",
    "InspectionPublic",
    "InspectionResult",
    "InspectionState",
    "InspectionVerdict",
    "InspectionsPublic",
    "JobPublic",
    "ScanFormatName",
    "ScanInfo",
    "ScannerResult",
    "SegmentResult",
    "Side",
]

#: the registered scan format names, in registry order
SCAN_FORMATS: tuple[str, ...] = format_names()
if TYPE_CHECKING:
    ScanFormatName = str
else:  # a Literal of the registry's names: the `format` enum of the API and its 422 message
    ScanFormatName = Literal[SCAN_FORMATS]
InspectionState = Literal["queued", "running", "completed", "rejected"]
_Text = Field(None, min_length=1, max_length=200)


class InspectionMetadata(Strict):
    """Metadata of an upload (multipart form fields, or query parameters with a raw body)."""

    class_revision: str = Field(min_length=1, max_length=64)
    side: Side
    serial: str | None = _Text
    station: str | None = _Text
    operator: str | None = _Text
    lot: str | None = _Text
    format: ScanFormatName | None = Field(
        None, description="Scan format; default from the file name."
    )
    scan_index: int | None = Field(
        None,
        ge=0,
        le=1_000_000,
        description="E57 with several scans: inspect only this scan (0-based, in the file's "
        "frame); default: every scan merged with its stored pose. Single-scan formats take 0.",
    )
    alignment: AlignmentMode | None = Field(
        None,
        description="datum (default: the datum faces, then the support-plane simulator, the "
        "station's fixture frame, a best fit), or best-fit / fixture forced (fixture needs the "
        "station's fixture document).",
    )


class ScanInfo(BaseModel):
    sha256: str
    size: int
    format: str
    n_points: int

    @classmethod
    def from_row(cls, row: ScanRow) -> ScanInfo:
        return cls(sha256=row.sha256, size=row.size, format=row.format, n_points=row.n_points)


# --- the inspection result (core.scan.pipeline InspectionResult.to_dict(); docs/formats.md) ---

#: [x, z] in the W frame, mm
Point2 = Annotated[list[float], Field(min_length=2, max_length=2)]


def _absent(value: Any) -> bool:
    return value is None


def _not_null(schema: dict[str, Any]) -> None:
    """Publish an optional result key as "may be absent", not as nullable."""
    kept = [s for s in schema.pop("anyOf", []) if s != {"type": "null"}]
    if len(kept) == 1:
        schema.update(kept[0])
    elif kept:
        schema["anyOf"] = kept
    schema.pop("default", None)


def _optional_key(description: str) -> Any:
    """A result key a stored result may lack: optional when read and left out of the answer
    when absent (it is never null when present), so a stored result is served as stored.
    Provenance and notes are such keys (a reader can judge without them), and so is every key
    added to ``InspectionResult.to_dict()`` from now on: results stored before it lack it."""
    return Field(None, description=description, exclude_if=_absent, json_schema_extra=_not_null)


class SegmentResult(BaseModel):
    """One contact segment of the measured jaw, in nominal order (W frame, mm)."""

    label: str = Field(description="`R1`… on jaw R, `L1`… on jaw L")
    p: Point2 | None = Field(description="measured endpoint p [x, z]; null if unmeasurable")
    q: Point2 | None = Field(description="measured endpoint q [x, z]; null if unmeasurable")
    lambda_p: float | None = Field(
        description="λ_i of p when it is a tip, mm; null for A / A' or unmeasurable"
    )
    lambda_q: float | None = Field(
        description="λ_i of q when it is a tip, mm; null for A / A' or unmeasurable"
    )
    profile_dev: float | None = Field(
        description="the profile characteristic's value, mm; null if the face is unmeasured"
    )
    U: float | None = Field(description="expanded uncertainty (k = 2) of profile_dev, mm")
    rms: float | None = Field(description="residual of the face fit, mm")
    n_points: int = Field(description="points in the face fit")
    reason: str = Field(description="why something is unmeasured; empty when all is measured")


def _opt(description: str) -> Any:
    return _optional_key(description)


class CharacteristicDetails(BaseModel):
    """What a characteristic's value was measured from (keys by kind; docs/formats.md)."""

    # lambda, vertex_position
    point: Point2 | None = _opt("lambda/vertex/defect: the measured point [x, z], W mm")
    vertex_method: str | None = _opt(
        "lambda/vertex: `horizontal` (contact line ∩ horizontal), `corner` (two contact lines), "
        "`neighbours` (a contact face too short to fit: its neighbouring faces place the tip)"
    )
    # profile
    filter: str | None = _opt("profile: the filter and its cut-offs, in words")
    cutoff_mm: float | None = _opt("profile: Gaussian filter cut-off along the profile, mm")
    section_cutoff_mm: float | None = _opt("profile: the filter's cut-off across sections, mm")
    end_trim_mm: float | None = _opt("profile: cut from both ends of the face, mm")
    evaluated_from: float | None = _opt("profile: start of the evaluated length from p, mm")
    evaluated_to: float | None = _opt("profile: end of the evaluated length from p, mm")
    evaluated_length: float | None = _opt("profile: the evaluated length, mm")
    at: Point2 | None = _opt("profile: where the largest distance is, [x, z] W mm")
    at_y: float | None = _opt("profile: y of that point, mm")
    fit_offset: float | None = _opt(
        "profile: the fitted line's offset from the nominal at mid-length, mm (+ outward)"
    )
    fit_tilt_deg: float | None = _opt("profile: the fitted line's tilt against the nominal, °")
    fit_tilt_mm: float | None = _opt("profile: its offset change over the evaluated length, mm")
    form: float | None = _opt("profile: largest filtered distance from the fitted line, mm")
    n_points: int | None = _opt("profile/defect: points evaluated / in the defect")
    outliers_dropped: int | None = _opt("profile: isolated off-surface points left out")
    n_defects: int | None = _opt("profile: local defects found on the face")
    # defect
    kind: str | None = _opt("defect: `burr` or `dent or chip`")
    min_defect_mm: float | None = _opt("defect: the class's minimum defect size, mm")
    y: float | None = _opt("defect: y of its peak, mm")
    t: float | None = _opt("defect: distance of its peak from the face's p end, mm")
    height: float | None = _opt("defect: filtered height above (+) / below (-) the face, mm")
    deviation: float | None = _opt("defect: its peak distance from the nominal line, mm")
    length: float | None = _opt("defect: extent along the profile, mm")
    width: float | None = _opt("defect: extent across the profile (along y), mm")
    area: float | None = _opt("defect: area, mm²")


class BudgetComponent(BaseModel):
    """One component of a characteristic's uncertainty budget (docs/inspection.md §5)."""

    component: str = Field(description="`fit`, `alignment`, `registration`, `sampling`, ...")
    u: float = Field(description="standard uncertainty, mm (for `type` bias: the bias)")
    type: Literal["standard", "bias"] = Field(
        description="`standard`: combined in quadrature, times k; `bias`: an uncorrected "
        "systematic effect added to U linearly"
    )
    note: str = Field(description="what it is and where its number comes from")


class CharacteristicResult(BaseModel):
    """One judged characteristic (ISO 14253-1 decision with expanded uncertainty U)."""

    name: str = Field(description="`lambda:R1.p`, `vertex:R2.q`, `profile:R1`, `admissibility`")
    kind: CharacteristicKind
    feature: str = Field(description="the endpoint or segment label (`jaw` for admissibility)")
    value: float | None = Field(description="measured value, mm (1/0 for admissibility)")
    lower: float | None = Field(description="lower limit, mm; null when there is none")
    upper: float | None = Field(description="upper limit, mm; null when there is none")
    U: float = Field(description="expanded uncertainty (k = 2), mm")
    decision: Decision
    reason: str = Field(description="why the value is missing or judged inconclusive/nonconform")
    method: str | None = _optional_key(
        "the versioned definition the value was measured by (`profile/filtered-1`, "
        "`lambda/fit-1`, `lambda/tip-1`, ...; docs/formats.md); absent in results stored "
        "before methods were named, which were measured by `<kind>/fit-1`"
    )
    details: CharacteristicDetails | None = _optional_key(
        "what the value was measured from: for `profile` the filter and its cut-offs, the end "
        "trim, the evaluated length, the fitted line's offset and tilt; for `defect` its "
        "position and size (docs/formats.md)"
    )
    budget: list[BudgetComponent] | None = _optional_key(
        "the uncertainty budget: one entry per component (`component`, standard `u` mm, "
        "`note`), combined into U (docs/inspection.md §5)"
    )


class DatumPlaneFit(BaseModel):
    """A datum plane fitted on the scan (D1 or D2), or its simulator."""

    n_points: int = Field(description="points in the plane fit")
    rms: float = Field(description="residual of the plane fit, mm")
    source: Literal["face", "simulator"] | None = _optional_key(
        "`face`: fitted on the datum face; `simulator`: the surface plate the jaw rests on, "
        "where the face was not captured (ISO 5459)"
    )


class DatumSideWalls(BaseModel):
    """The third datum D3: the extent of the side walls along the extrusion (y)."""

    method: str = Field(description="how D3 was found")
    depth_measured: float = Field(description="measured jaw depth along y, mm")


class BestFitRecord(BaseModel):
    """The best fit on the non-functional faces (alignment `best-fit`)."""

    n_points: int = Field(description="voxel points on the non-functional faces used")
    rms: float = Field(description="residual, mm")
    faces: list[str] = Field(description="the non-functional profile lines the points lie on")


class SceneRecord(BaseModel):
    """How the jaw was found in the scan (issue 12): scene planes removed, components."""

    planes_removed: int = Field(description="planes larger than the jaw removed (table, vise)")
    plane_extents_mm: list[float] = Field(description="their extents, mm")
    components: int = Field(description="connected components of the rest")
    component_voxels: int = Field(description="scene voxels of the component kept as the jaw")
    isolated: bool = Field(description="false: the scan was the jaw alone (nothing removed)")


class DatumResult(BaseModel):
    """The datum frame D1|D2|D3 of DESIGN.md §5.3 and its standard uncertainties (those of
    whichever alignment was used; they enter every U)."""

    D1: DatumPlaneFit | None = Field(description="null when D1 neither fitted nor simulated")
    D2: DatumPlaneFit | None = Field(description="null when D2 neither fitted nor simulated")
    D3: DatumSideWalls
    u_x: float = Field(description="standard uncertainty of the D1 offset (moves every x), mm")
    u_z: float = Field(description="standard uncertainty of the D2 offset (moves every z), mm")
    u_rot_rad: float = Field(description="standard uncertainty of the in-profile rotation, rad")
    mode: AlignmentUsed | None = _optional_key("the alignment used (as the result's alignment)")
    missing: list[str] | None = _optional_key(
        "datum faces that were not captured, each with the reason"
    )
    best_fit: BestFitRecord | None = _optional_key("only with alignment best-fit: the fit's record")
    scene: SceneRecord | None = _optional_key("how the jaw was found in the scene")


class DispositionActionResult(BaseModel):
    """What to do with one nonconforming characteristic (core.scan.disposition)."""

    characteristic: str = Field(description="the characteristic's `name`")
    feature: str = Field(description="the characteristic's `feature`")
    category: DispositionCategory
    instruction: str = Field(description="one sentence for the shop floor, with the amounts")
    face: str | None = Field(
        description='what to machine (`"R1"`, `"horizontal through R1.p"`); null for a concession'
    )
    amount_mm: float | None = Field(
        description="rework: the least removal after which it conforms (limit shrunk by U); "
        "re-machine/scrap: the material missing beyond the limit; mm"
    )
    target_mm: float | None = Field(
        description="rework: the removal to the manufacturing target, mm"
    )
    evidence: dict[str, Any] = Field(
        description="the numbers the action was derived from (keys depend on the kind of "
        "characteristic, docs/formats.md)"
    )


class DispositionResult(BaseModel):
    """The disposition of a failed inspection: the worst action, in words, and each action."""

    overall: DispositionCategory = Field(
        description="the worst action (remachine_or_scrap > rework > concession)"
    )
    summary: str = Field(description="the overall disposition in words, with counts")
    actions: list[DispositionActionResult] = Field(
        description="one per nonconforming characteristic, in the order of `characteristics`"
    )
    remeasure: list[str] = Field(description="names of the inconclusive characteristics")


class ScannerResult(BaseModel):
    """The registered station's scanner an inspection ran with (DESIGN.md §6, issue 12)."""

    station: str = Field(description="the station's name")
    sigma: float | None = Field(description="the station's scanner sigma, mm; null: the class's")
    registration_error: float | None = Field(
        description="the station's multi-view registration error, mm (1 sigma)"
    )
    sigma_used: float = Field(
        description="the per-point sigma the fits used (the station's, or the class's), mm; "
        "the registration error is a budget component of its own (issue 12)"
    )


class InspectionResult(BaseModel):
    """The outcome of one inspection (``core.scan.pipeline.InspectionResult.to_dict()``, the
    JSON of ``jawqc inspect --format json``; W frame of DESIGN.md §2, mm; docs/formats.md)."""

    verdict: InspectionVerdict
    side: Side = Field(description="the jaw scanned")
    segments: list[SegmentResult] = Field(description="per contact segment, nominal order")
    characteristics: list[CharacteristicResult]
    admissible: bool | None = Field(
        description="Problem (1) on the measured jaw; null when it could not be built"
    )
    admissibility: dict[str, Any] | None = Field(
        description="the full Problem (1) tree of that run (core.mechanics.admissibility "
        "AdmissibilityResult.to_dict(): admissible, failures, per-condition details); null "
        "with admissible"
    )
    alignment: AlignmentUsed = Field(
        description="which alignment was used: `datum` (D1 and D2 fitted on the scan), "
        "`datum+simulator` (a datum face not captured replaced by the surface plate it rests "
        "on, ISO 5459), `fixture` (the station's calibrated fixture frame), `best-fit` (the "
        "non-functional faces, contact faces excluded); docs/inspection.md"
    )
    points_used: int = Field(description="full-density side-wall points in the fits' selection")
    n_points: int = Field(description="points in the scan")
    class_revision: str | None = _optional_key("the class revision judged against")
    datum: DatumResult | None = _optional_key("the datum frame and its uncertainties")
    notes: list[str] | None = _optional_key(
        "modelling notes (e.g. what functional admissibility does not model)"
    )
    disposition: DispositionResult | None = _optional_key(
        "only on a FAIL: what to do with each nonconforming characteristic"
    )
    scanner: ScannerResult | None = _optional_key(
        "only when the upload named a registered station: its scanner, which replaced the "
        "class's scanner sigma"
    )


class InspectionPublic(BaseModel):
    id: str
    state: InspectionState
    verdict: InspectionVerdict | None
    class_revision: str
    side: Side
    serial: str | None
    station: str | None
    operator: str | None
    lot: str | None
    filename: str | None
    scan_index: int | None = Field(
        None, description="The one scan of a multi-scan file inspected; null: all, merged."
    )
    alignment: AlignmentMode = Field(
        "datum", description="The alignment requested (datum: the default with its fallbacks)."
    )
    scan: ScanInfo
    synchronous: bool
    job_id: str | None
    result: InspectionResult | None = Field(
        description="The verdict and its evidence once completed."
    )
    problem: dict[str, Any] | None = Field(description="RFC 9457 document when rejected.")
    fit_seconds: float | None
    created_at: dt.datetime
    completed_at: dt.datetime | None
    links: Links

    @classmethod
    def from_rows(cls, row: InspectionRow, scan: ScanRow, job: JobRow | None) -> InspectionPublic:
        base = f"/v1/inspections/{row.id}"
        links: dict[str, str] = {
            "scan": f"{base}/scan",
            "overlay": f"{base}/overlay.svg",
            "tolerance_class": f"/v1/tolerance-classes/{row.class_revision}",
        }
        if job is not None:
            links["job"] = f"/v1/jobs/{job.id}"
        return cls(
            id=row.id,
            state=row.state,  # type: ignore[arg-type]
            verdict=row.verdict,  # type: ignore[arg-type]
            class_revision=row.class_revision,
            side=row.side,  # type: ignore[arg-type]
            serial=row.serial,
            station=row.station,
            operator=row.operator,
            lot=row.lot,
            filename=row.filename,
            scan_index=row.scan_index,
            alignment=row.alignment or "datum",
            scan=ScanInfo.from_row(scan),
            synchronous=row.synchronous,
            job_id=job.id if job is not None else None,
            result=None if row.result is None else InspectionResult.model_validate(row.result),
            problem=row.problem,
            fit_seconds=row.fit_seconds,
            created_at=row.created_at,
            completed_at=row.completed_at,
            links=Links(self=base, **links),
        )


class InspectionsPublic(BaseModel):
    data: list[InspectionPublic]
    count: int
    next_cursor: str | None = None


class JobPublic(BaseModel):
    id: str
    kind: str
    state: Literal["queued", "running", "succeeded", "failed"]
    progress: float = Field(ge=0, le=1)
    stage: str
    attempts: int
    inspection_id: str | None
    created_at: dt.datetime
    started_at: dt.datetime | None
    finished_at: dt.datetime | None
    links: Links

    @classmethod
    def from_row(cls, row: JobRow) -> JobPublic:
        extra = {"inspection": f"/v1/inspections/{row.inspection_id}"} if row.inspection_id else {}
        return cls(
            id=row.id,
            kind=row.kind,
            state=row.state,  # type: ignore[arg-type]
            progress=row.progress,
            stage=row.stage,
            attempts=row.attempts,
            inspection_id=row.inspection_id,
            created_at=row.created_at,
            started_at=row.started_at,
            finished_at=row.finished_at,
            links=Links(self=f"/v1/jobs/{row.id}", **extra),
        )

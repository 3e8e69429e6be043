"""Batch use cases: accept many scans in one request, read a batch and its items back.

A batch is a manifest (service/batch_input.py) plus one scan per row, sent as several
``scan`` parts or as one zip ``archive`` (:func:`unpack_archive`). Everything that can be
refused is refused before anything is kept: the manifest's rows and their match with the
scans, the archive's safety, the class revision (422 or 413 naming each row or entry). Then:

1. one transaction writes the batch row (state ``accepting``, its ``Idempotency-Key``) and one
   item row per manifest row;
2. each item's scan goes through the ordinary inspection use case
   (:func:`service.inspections.accept_scan`, always queued as a job: ``allow_sync=False``)
   with the item's own idempotency key ``batch:<batch id>:<position>``, and the item is linked
   to its inspection — or, when the scan cannot be read, records the problem;
3. the batch becomes ``accepted``; the answer is 202 and the job pool inspects the items.

The items are ordinary inspections on the durable job rows: a restart resumes them, a job is
never inspected twice. A retry of the whole POST with the same ``Idempotency-Key`` and the
same content creates nothing new: an accepted batch is answered as it stands; a batch whose
first request died while ``accepting`` is completed from the retry's scans (each item's own
key makes its inspection exactly once). The same key with other content is 422
``idempotency-key-mismatch``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from core.scan.formats import format_for_path
from service import stations
from service.batch_events import complete_if_done
from service.batch_input import (
    ArchiveLimits,
    BatchInputError,
    InputProblem,
    ManifestRow,
    copy_member,
    list_archive,
    match_scans,
    parse_manifest,
    problems_json,
    read_member,
)
from service.inspections import accept_scan, require_class
from service.problems import ProblemError, not_found
from service.runtime import Runtime
from service.schemas.batches import (
    BatchCounts,
    BatchItemPublic,
    BatchLinks,
    BatchPublic,
    BatchSummary,
)
from service.schemas.inspections import InspectionMetadata
from service.storage import repo
from service.storage.blobs import TempUpload
from service.storage.models import BatchItemRow, BatchRow

__all__ = [
    "BatchAccepted",
    "BatchScans",
    "accept_batch",
    "archive_limits",
    "batch_problem",
    "find_batch",
    "match_parts",
    "public_batches",
    "require_batch",
    "unpack_archive",
]


@dataclass(frozen=True, slots=True)
class BatchAccepted:
    batch: BatchPublic
    replayed: bool


@dataclass(frozen=True, slots=True)
class BatchScans:
    """The manifest's rows, each with its received scan (in manifest order)."""

    rows: list[ManifestRow]
    scans: list[TempUpload]
    source: str


def batch_problem(err: BatchInputError) -> ProblemError:
    """The 413/422 problem of a refused batch (``errors`` names each row or entry)."""
    if err.too_large:
        return ProblemError(
            413,
            "payload-too-large",
            "Payload too large",
            err.summary,
            limit=err.limit,
            errors=problems_json(err.problems),
        )
    title = "Batch manifest refused" if err.kind == "batch-manifest" else "Archive refused"
    return ProblemError(422, err.kind, title, err.summary, errors=problems_json(err.problems))


def archive_limits(rt: Runtime) -> ArchiveLimits:
    st = rt.settings
    return ArchiveLimits(
        max_entries=st.max_archive_entries,
        max_total_bytes=st.max_archive_bytes,
        max_entry_bytes=st.max_upload_bytes,
        max_ratio=st.max_archive_ratio,
    )


def _known(name: str) -> bool:
    return format_for_path(name) is not None


def match_parts(
    rt: Runtime, manifest: bytes, manifest_name: str, parts: Sequence[tuple[str, TempUpload]]
) -> BatchScans:
    """The scans sent as ``scan`` parts (``(file name, upload)``) matched with the manifest."""
    try:
        rows = parse_manifest(manifest, name=manifest_name)
        pairs = match_scans(
            rows, [n for n, _ in parts], max_items=rt.settings.max_batch_items, known_format=_known
        )
    except BatchInputError as err:
        raise batch_problem(err) from None
    return BatchScans([r for r, _ in pairs], [parts[i][1] for _, i in pairs], "multipart")


def unpack_archive(rt: Runtime, path: Path, stack: contextlib.ExitStack) -> BatchScans:
    """Check a zip (service/batch_input.py) and copy each scan the manifest names into a temp
    file of the data directory (closed, and removed unless stored, when ``stack`` closes)."""
    limits = archive_limits(rt)
    try:
        try:
            zf = stack.enter_context(zipfile.ZipFile(path))
        except (zipfile.BadZipFile, OSError) as exc:
            raise BatchInputError(
                "archive-unsafe", f"the archive is not a zip file ({exc})"
            ) from None
        listing = list_archive(zf, limits)
        if listing.manifest is None:
            raise BatchInputError(
                "batch-manifest",
                "the archive holds no manifest.csv (or manifest.json) beside the scans",
            )
        rows = parse_manifest(read_member(zf, listing.manifest, limits), name="manifest.csv")
        pairs = match_scans(
            rows,
            [m.name for m in listing.files],
            max_items=rt.settings.max_batch_items,
            known_format=_known,
        )
        rt.blobs.check_space(sum(listing.files[i].info.file_size for _, i in pairs))
        scans: list[TempUpload] = []
        for _, i in pairs:
            member = listing.files[i]
            temp = rt.blobs.open_temp()
            stack.callback(temp.close)
            sink = _HashingSink(temp)
            size = copy_member(zf, member, sink, limits)
            scans.append(TempUpload(temp.path, sink.digest.hexdigest(), size))
    except BatchInputError as err:
        raise batch_problem(err) from None
    except zipfile.BadZipFile as exc:
        raise ProblemError(
            422, "archive-unsafe", "Archive refused", f"the archive is damaged: {exc}"
        ) from None
    return BatchScans([r for r, _ in pairs], scans, "archive")


class _HashingSink:
    """A writable that hashes what goes to a temp file."""

    def __init__(self, temp: Any) -> None:
        self.temp = temp
        self.digest = hashlib.sha256()

    def write(self, data: bytes) -> int:
        self.digest.update(data)
        self.temp.write(data)
        return len(data)


# --- accepting a batch (own sessions and transactions) ----------------------------------------


def _fingerprint(class_revision: str, got: BatchScans) -> str:
    items = [
        [r.file, r.side, r.serial, r.station, r.operator, r.lot, s.sha256]
        for r, s in zip(got.rows, got.scans, strict=True)
    ]
    doc = {"class_revision": class_revision, "items": items}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def accept_batch(
    *,
    rt: Runtime,
    class_revision: str,
    got: BatchScans,
    idempotency_key: str | None,
    api_key_id: str | None,
) -> BatchAccepted:
    """Create the batch and its inspections (module docstring); returns it as it stands."""
    require_class(rt, class_revision)
    _check_stations(rt, got.rows, api_key_id)
    fingerprint = _fingerprint(class_revision, got)
    batch_id = repo.new_id()
    replayed = False
    try:
        with rt.db.transaction() as s:
            if idempotency_key is not None:
                earlier = repo.find_batch_by_key(session=s, idempotency_key=idempotency_key)
                if earlier is not None:
                    _check_same(earlier, fingerprint)
                    batch_id, replayed = earlier.id, True
            if not replayed:
                repo.create_batch(
                    session=s,
                    batch_id=batch_id,
                    class_revision=class_revision,
                    source=got.source,
                    idempotency_key=idempotency_key,
                    fingerprint=fingerprint,
                    api_key_id=api_key_id,
                    items=[{"file": r.file, **r.metadata()} for r in got.rows],
                )
    except IntegrityError:  # a concurrent request with this key was first
        assert idempotency_key is not None
        with rt.db.session() as s:
            earlier = repo.find_batch_by_key(session=s, idempotency_key=idempotency_key)
            assert earlier is not None
            _check_same(earlier, fingerprint)
            batch_id, replayed = earlier.id, True
    _settle(rt, batch_id, class_revision, got, api_key_id)
    with rt.db.session() as s:
        body = find_batch(session=s, batch_id=batch_id)
    assert body is not None
    return BatchAccepted(body, replayed)


def _check_stations(rt: Runtime, rows: Sequence[ManifestRow], api_key_id: str | None) -> None:
    """A station-bound key's batch names no other station (422 naming each row, before
    anything is kept; service.stations.attributed_station decides as for one upload)."""
    bad: list[InputProblem] = []
    with rt.db.session() as s:
        for r in rows:
            if r.station is None:
                continue
            try:
                stations.attributed_station(session=s, api_key_id=api_key_id, named=r.station)
            except ProblemError as err:
                msg = (err.extensions.get("errors") or [{}])[0].get("message", err.detail)
                bad.append(
                    InputProblem(str(msg), row=r.row, line=r.line, file=r.file, field="station")
                )
    if bad:
        raise batch_problem(BatchInputError("batch-manifest", "rows name another station", bad))


def _check_same(row: BatchRow, fingerprint: str) -> None:
    if row.fingerprint != fingerprint:
        raise ProblemError(
            422,
            "idempotency-key-mismatch",
            "Idempotency-Key reused with a different request",
            "this Idempotency-Key was used for another batch (other scans or manifest)",
            batch=f"/v1/batches/{row.id}",
        )


def _settle(
    rt: Runtime, batch_id: str, class_revision: str, got: BatchScans, api_key_id: str | None
) -> None:
    """Accept every item not settled yet, then mark the batch accepted."""
    with rt.db.session() as s:
        pending = {
            i.position
            for i in repo.batch_items(session=s, batch_id=batch_id)
            if i.inspection_id is None and i.problem is None
        }
    for pos, (row, scan) in enumerate(zip(got.rows, got.scans, strict=True)):
        if pos not in pending:
            continue
        fmt = format_for_path(row.file)
        assert fmt is not None  # match_scans checked every name
        meta = InspectionMetadata.model_validate(
            {"class_revision": class_revision, **row.metadata()}
        )
        inspection_id: str | None = None
        problem: dict[str, Any] | None = None
        try:
            done = accept_scan(
                rt=rt,
                scan=scan,
                filename=row.file,
                meta=meta,
                fmt=fmt.name,
                idempotency_key=f"batch:{batch_id}:{pos}",
                api_key_id=api_key_id,
                allow_sync=False,
            )
            inspection_id = done.inspection.id
        except ProblemError as err:
            if err.status >= 500:  # a storage fault: no verdict on the scan; retry the POST
                raise
            problem = err.to_dict() | {"row": row.row, "file": row.file}
        with rt.db.transaction() as s:
            repo.settle_batch_item(
                session=s,
                batch_id=batch_id,
                position=pos,
                inspection_id=inspection_id,
                problem=problem,
            )
    with rt.db.transaction() as s:
        repo.mark_batch_accepted(session=s, batch_id=batch_id)
        complete_if_done(session=s, batch_id=batch_id)  # its items may all be final already


# --- reads (the caller's session) -------------------------------------------------------------

_FINAL = ("completed", "rejected")


def _links(row: BatchRow) -> BatchLinks:
    base = f"/v1/batches/{row.id}"
    return BatchLinks(
        self=base,
        report_csv=f"{base}/report.csv",
        report_pdf=f"{base}/report.pdf",
        report_json=f"{base}/report.json",
        tolerance_class=f"/v1/tolerance-classes/{row.class_revision}",
    )


def _summary(row: BatchRow, states: Sequence[repo.BatchItemState]) -> dict[str, Any]:
    by_state = dict.fromkeys(("queued", "running", "completed", "rejected", "refused"), 0)
    by_verdict = dict.fromkeys(("pass", "fail", "inconclusive"), 0)
    done = 0.0
    for it in states:
        if it.inspection_id is None:
            if it.has_problem:
                by_state["refused"] += 1
                done += 1
            continue
        state = it.state or "queued"
        by_state[state] = by_state.get(state, 0) + 1
        if it.verdict in by_verdict:
            by_verdict[str(it.verdict)] += 1
        done += 1.0 if state in _FINAL else float(it.progress or 0.0) * 0.99
    finished = sum(
        1 for it in states if it.state in _FINAL or (it.inspection_id is None and it.has_problem)
    )
    if row.state == "accepting":
        state = "accepting"
    else:
        state = "completed" if finished == row.n_items else "running"
    return {
        "id": row.id,
        "class_revision": row.class_revision,
        "state": state,
        "source": row.source,
        "n_items": row.n_items,
        "progress": 1.0 if row.n_items == 0 else min(done / row.n_items, 1.0),
        "counts": BatchCounts(by_state=by_state, by_verdict=by_verdict),
        "created_at": row.created_at,
        "accepted_at": row.accepted_at,
        "completed_at": row.completed_at,
        "links": _links(row),
    }


def _item(
    it: BatchItemRow, st: repo.BatchItemState | None, problem: dict[str, Any] | None
) -> BatchItemPublic:
    links = (
        {} if it.inspection_id is None else {"inspection": f"/v1/inspections/{it.inspection_id}"}
    )
    state: str | None = None if st is None else st.state
    if it.inspection_id is None and it.problem is not None:
        state = "refused"
    final = state in (*_FINAL, "refused")
    progress = 1.0 if final else float((st.progress if st else None) or 0.0)
    return BatchItemPublic.model_validate(
        {
            "position": it.position,
            "file": it.file,
            "side": it.side,
            "serial": it.serial,
            "station": it.station,
            "operator": it.operator,
            "lot": it.lot,
            "inspection_id": it.inspection_id,
            "state": state,
            "verdict": st.verdict if st else None,
            "progress": progress,
            "problem": it.problem or problem,
            "links": links,
        }
    )


def find_batch(*, session: Session, batch_id: str) -> BatchPublic | None:
    """One batch with every item (three queries whatever its size), or None."""
    row = repo.get_batch(session=session, batch_id=batch_id)
    if row is None:
        return None
    states = repo.batch_item_states(session=session, batch_ids=[batch_id])[batch_id]
    by_pos = {s.position: s for s in states}
    items = repo.batch_items(session=session, batch_id=batch_id)
    rejected = [
        i.inspection_id for i in items if i.inspection_id and by_pos[i.position].state == "rejected"
    ]
    problems = {
        k: v.problem
        for k, v in repo.inspections_by_id(session=session, inspection_ids=rejected).items()
    }
    return BatchPublic(
        **_summary(row, states),
        items=[
            _item(i, by_pos.get(i.position), problems.get(i.inspection_id or "")) for i in items
        ],
    )


def public_batches(*, session: Session, rows: Sequence[BatchRow]) -> list[BatchSummary]:
    """The summaries of a page of batches (one query for all their items' states)."""
    states = repo.batch_item_states(session=session, batch_ids=[r.id for r in rows])
    return [BatchSummary(**_summary(r, states[r.id])) for r in rows]


def require_batch(*, session: Session, batch_id: str) -> BatchPublic:
    """:func:`find_batch`, or the 404."""
    body = find_batch(session=session, batch_id=batch_id)
    if body is None:
        raise not_found("batch", batch_id)
    return body

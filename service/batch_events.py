"""The end of a batch: ``batch.completed`` once its last item has finished.

Called inside the transaction that makes an item final — the job's outcome
(service/jobs/tasks.py), an exhausted job (service/jobs/worker.py) — and inside the one that
marks a batch accepted (service/batches.py: the last item may have finished while the others
were still being received). :func:`complete_if_done` locks the batch row first, so two
transactions finishing the last two items serialise on it and the later one sees the earlier
one's item final: the event is enqueued exactly once, with ``completed_at`` recording it.
"""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import Session

from service.storage import repo
from service.storage.models import utcnow
from service.webhooks.events import EventType, enqueue_event

__all__ = ["batch_item_finished", "complete_if_done"]

_FINAL = ("completed", "rejected")


def complete_if_done(*, session: Session, batch_id: str) -> bool:
    """Mark the batch completed and enqueue ``batch.completed`` when it is accepted, not yet
    completed, and every item is final (inspected, rejected or refused). True when it did."""
    row = repo.lock_batch(session=session, batch_id=batch_id)
    if row is None or row.state != "accepted" or row.completed_at is not None:
        return False
    items = repo.batch_item_states(session=session, batch_ids=[batch_id])[batch_id]
    if any(not (it.state in _FINAL or (it.inspection_id is None and it.has_problem))
           for it in items):  # fmt: skip
        return False
    now = utcnow()
    row.completed_at = now
    by_verdict = dict.fromkeys(("pass", "fail", "inconclusive"), 0)
    for it in items:
        if it.state == "completed" and it.verdict in by_verdict:
            by_verdict[str(it.verdict)] += 1
    base = f"/v1/batches/{batch_id}"
    data: dict[str, Any] = {
        "batch_id": batch_id,
        "class_revision": row.class_revision,
        "n_items": row.n_items,
        "by_verdict": by_verdict,
        "rejected": sum(it.state == "rejected" for it in items),
        "refused": sum(it.inspection_id is None for it in items),
        "links": {"batch": base, "report_csv": f"{base}/report.csv",
                  "report_pdf": f"{base}/report.pdf", "report_json": f"{base}/report.json"},
    }  # fmt: skip
    enqueue_event(session=session, type=EventType.BATCH_COMPLETED, data=data, at=now)
    session.flush()
    return True


def batch_item_finished(*, session: Session, inspection_id: str) -> bool:
    """An inspection reached its final state in this transaction: complete its batch when it
    was the batch's last item (nothing for an inspection of no batch)."""
    batch_id = repo.batch_of_inspection(session=session, inspection_id=inspection_id)
    return batch_id is not None and complete_if_done(session=session, batch_id=batch_id)

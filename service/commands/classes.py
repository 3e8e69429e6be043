"""``jawqc classes verify [--data-dir DIR] [--database-url URL] [--format text|json]``.

Re-checks the stored tolerance-class revisions of the service's database (the same settings as
``jawqc serve``: JAWQC_DATA_DIR, JAWQC_DATABASE_URL, JAWQC_DATABASE_SCHEMA) against the running
mechanics (service.class_verify, issue 10 item 2): every current revision not yet verified by
this mechanics version is recomputed; one whose class changed is marked superseded by the new
revision (both kept, revisions are immutable) and the inspections judged against it are listed.
``--all`` re-checks the revisions already verified by this version too. The database is
migrated first (as the service does at start).

Exit 0 when every re-check completed (also when revisions were superseded: they are listed),
1 when a re-check failed or the database cannot be opened, 2 on a bad setting.
"""

from __future__ import annotations

import argparse
import json
import sys

from service.commands._common import cli_error

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``jawqc classes``."""
    parser.add_argument("action", choices=("verify",), help="verify: re-check stored classes")
    parser.add_argument("--data-dir", help="data directory (JAWQC_DATA_DIR, default ./var)")
    parser.add_argument(
        "--database-url", help="SQLAlchemy URL (JAWQC_DATABASE_URL; default SQLite in the data dir)"
    )
    parser.add_argument(
        "--all",
        action="store_true",
        help="also re-check revisions already verified by this mechanics version",
    )
    parser.add_argument("--format", choices=("text", "json"), default="text", help="stdout format")


def run(args: argparse.Namespace) -> int:
    """Migrate, re-check, print one line per revision (and the affected inspections)."""
    from pydantic import ValidationError

    from core.mechanics import MECHANICS_VERSION
    from service.class_verify import verify_pending
    from service.settings import Settings
    from service.storage import repo
    from service.storage.db import Database
    from service.storage.migrate import upgrade

    given = {"data_dir": args.data_dir, "database_url": args.database_url}
    try:  # options over the environment, without changing the process environment
        settings = Settings(**{k: v for k, v in given.items() if v is not None})
    except ValidationError as exc:
        first = exc.errors()[0]
        return cli_error(f"setting {first['loc'][0]}: {first['msg']}")
    db = Database.from_settings(settings)
    try:
        db.ensure_schema()
        with db.migration_lock(settings.data_dir):
            upgrade(db)
        if args.all:  # forget this version's verification: every current revision again
            with db.transaction() as s:
                repo.forget_class_verification(session=s)
        outcomes = verify_pending(db)
    except Exception as exc:  # database unreachable, not writable, ...
        first = (str(exc).splitlines() or [type(exc).__name__])[0]
        return cli_error(f"cannot verify the stored classes: {first}", 1)
    finally:
        db.dispose()
    if args.format == "json":
        doc = {"mechanics_version": MECHANICS_VERSION, "revisions": [o.to_dict() for o in outcomes]}
        sys.stdout.write(json.dumps(doc, indent=2) + "\n")
    else:
        print(f"mechanics {MECHANICS_VERSION}: {len(outcomes)} revision(s) re-checked")
        for o in outcomes:
            print(_line(o))
            for i, serial, side, verdict, created in o.inspections:
                print(
                    f"  judged against it: inspection {i} serial {serial or '-'} side {side} "
                    f"verdict {verdict or '-'} at {created}"
                )
    return 1 if any(o.status == "error" for o in outcomes) else 0


def _lam(v: float | None) -> str:
    return "null (empty class)" if v is None else f"{v:.6f} mm"


def _line(o: object) -> str:
    from service.class_verify import VerifyOutcome

    assert isinstance(o, VerifyOutcome)
    if o.status == "superseded":
        return (
            f"{o.revision} SUPERSEDED by {o.new_revision}: lambda_max {_lam(o.lambda_max_old)} "
            f"({o.binding_old}) -> {_lam(o.lambda_max_new)} ({o.binding_new}); "
            f"{len(o.inspections)} inspection(s) judged against it"
        )
    if o.status == "verified":
        return f"{o.revision} verified: lambda_max {_lam(o.lambda_max_old)} ({o.binding_old})"
    if o.status == "error":
        return f"{o.revision} ERROR: {o.message}"
    return f"{o.revision} {o.status}"

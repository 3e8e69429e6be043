"""``jawqc serve``: run the HTTP service with uvicorn (embedded defaults or JAWQC_* settings).

The parent process migrates the database, seeds the example and creates the bootstrap admin
key (printed once) before uvicorn starts its worker(s); each worker builds the app from the
same ``JAWQC_*`` environment (command-line options are exported there).
"""

from __future__ import annotations

import argparse
import os
import sys

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", help="bind address (JAWQC_HOST, default 127.0.0.1)")
    parser.add_argument("--port", type=int, help="port (JAWQC_PORT, default 8000; 0 = any free)")
    parser.add_argument(
        "--workers", type=int, help="uvicorn worker processes (JAWQC_WORKERS, default 1)"
    )
    parser.add_argument("--data-dir", help="data directory (JAWQC_DATA_DIR, default ./var)")
    parser.add_argument(
        "--database-url", help="SQLAlchemy URL (JAWQC_DATABASE_URL; default SQLite in the data dir)"
    )
    parser.add_argument(
        "--no-seed", action="store_true", help="do not preload samples/seed/design.json"
    )


def run(args: argparse.Namespace) -> int:
    import uvicorn
    from pydantic import ValidationError

    from service.logs import setup_logging
    from service.runtime import Runtime
    from service.settings import Settings, get_settings

    overrides = {
        "JAWQC_HOST": args.host,
        "JAWQC_PORT": None if args.port is None else str(args.port),
        "JAWQC_WORKERS": None if args.workers is None else str(args.workers),
        "JAWQC_DATA_DIR": args.data_dir,
        "JAWQC_DATABASE_URL": args.database_url,
        "JAWQC_SEED": "false" if args.no_seed else None,
    }
    for k, v in overrides.items():
        if v is not None:
            os.environ[k] = v
    try:
        settings = Settings()
    except ValidationError as exc:
        first = exc.errors()[0]
        print(f"jawqc: error: setting {first['loc'][0]}: {first['msg']}", file=sys.stderr)
        return 2
    get_settings.cache_clear()
    setup_logging(settings.log_level, settings.log_format)
    try:
        boot = Runtime(settings)
        boot.prepare()  # migrate + seed + bootstrap key, once, before the workers
        boot.db.dispose()
    except Exception as exc:  # database unreachable, data dir not writable, ...
        first = (str(exc).splitlines() or [type(exc).__name__])[0]
        print(f"jawqc: error: cannot prepare the service: {first}", file=sys.stderr)
        return 1
    print(
        f"jawqc: serving {settings.url}/ (API {settings.url}/v1, docs {settings.url}/docs)",
        flush=True,
    )
    uvicorn.run(
        "service.main:create_app",
        factory=True,
        host=settings.host,
        port=settings.port,
        workers=settings.workers,
        log_config=None,
        access_log=False,
        timeout_graceful_shutdown=10,
    )
    return 0

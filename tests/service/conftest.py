"""Service fixtures: the real app on SQLite (always) and PostgreSQL (when it answers).

Each test gets its own data directory; a PostgreSQL test gets its own schema (dropped
afterwards), so parallel runs never collide. Keys for every role are created through
the repository, the seed class through the same catalogue code the app uses.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import create_engine, text

from service.main import create_app
from service.runtime import Runtime
from service.settings import Settings
from service.storage import repo

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

PG_URL = "postgresql+psycopg://postgres@127.0.0.1:5432/test"
ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "samples" / "seed" / "design.json"


def _pg_up() -> bool:
    try:
        eng = create_engine(PG_URL, connect_args={"connect_timeout": 2})
        with eng.connect() as c:
            c.execute(text("SELECT 1"))
        eng.dispose()
        return True
    except Exception:
        return False


PG_UP = _pg_up()
BACKENDS = ["sqlite", pytest.param("postgres", marks=pytest.mark.postgres)]


@pytest.fixture(params=BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    if request.param == "postgres" and not PG_UP:
        pytest.skip("PostgreSQL at 127.0.0.1:5432 is not answering")
    return str(request.param)


def make_settings(tmp: Path, backend: str, **kw: Any) -> tuple[Settings, str | None]:
    schema = None
    if backend == "postgres":
        schema = f"jawqc_t_{uuid.uuid4().hex[:12]}"
        kw |= {"database_url": PG_URL, "database_schema": schema}
    base: dict[str, Any] = {
        "data_dir": tmp / "var",
        "seed": False,
        "job_workers": 1,
        "job_executor": "thread",
        "job_poll_seconds": 0.1,
        "log_level": "WARNING",
    }
    return Settings(**(base | kw)), schema


def drop_schema(schema: str | None) -> None:
    if schema:
        eng = create_engine(PG_URL)
        with eng.connect() as c:
            c.execute(text(f'DROP SCHEMA IF EXISTS "{schema}" CASCADE'))
            c.commit()
        eng.dispose()


@dataclass
class Svc:
    client: TestClient
    runtime: Runtime
    keys: dict[str, str]

    def h(self, role: str | None = "admin") -> dict[str, str]:
        return {} if role is None else {"X-API-Key": self.keys[role]}


@pytest.fixture
def settings_factory(tmp_path: Path, backend: str) -> Iterator[Any]:
    schemas: list[str | None] = []

    def make(**kw: Any) -> Settings:
        s, schema = make_settings(tmp_path, backend, **kw)
        schemas.append(schema)
        return s

    yield make
    for sc in schemas:
        drop_schema(sc)


def start(settings: Settings) -> Iterator[Svc]:
    app = create_app(settings)
    with TestClient(app) as client:
        rt: Runtime = app.state.runtime
        keys = {"admin": rt.bootstrap_key or ""}
        with rt.db.transaction() as s:
            for role in ("operator", "engineer"):
                _, keys[role] = repo.create_api_key(session=s, name=f"test {role}", role=role)
        yield Svc(client, rt, keys)


@pytest.fixture
def svc(settings_factory: Any) -> Iterator[Svc]:
    yield from start(settings_factory())


# --- the seed class and synthetic scans (computed once per session) ---------------------------


@pytest.fixture(scope="session")
def seed_tclass() -> ToleranceClass:
    """core.mechanics.tolerance_class on the seed design (shared by all service tests)."""
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class

    return tolerance_class(parse_design(SEED.read_text()))


def install_class(rt: Runtime, tc: ToleranceClass, part_name: str = "seed") -> str:
    """Store part, design and the precomputed class through the repository; returns the revision."""
    import json

    from service.catalog import save_class
    from service.schemas.designs import canonical_design

    _, norm, digest = canonical_design(json.loads(SEED.read_text()))
    with rt.db.transaction() as s:
        part = repo.create_part(session=s, name=part_name)
        design = repo.create_design(
            session=s, part_id=part.id, name="seed", digest=digest, document=norm,
            admissible=bool(tc.check.admissible), failures=list(tc.check.failures),
        )  # fmt: skip
        row, _ = save_class(
            session=s, design_id=design.id, tc=tc, t_vertex=tc.t_vertex, t_profile=tc.t_profile,
            scanner_sigma=tc.scanner_sigma,
        )  # fmt: skip
    return row.revision


def synth_scan_bytes(tc: ToleranceClass, *, side: str = "right", n_points: int = 20_000, lam: float | None = None,
                     scale: float = 1.0, seed: int = 7, suffix: str = ".ply", tmp: Path) -> bytes:  # fmt: skip
    """A synthetic scan of J(lam) of the class (default: midway in the class) as file bytes."""
    from core.scan.formats import write_scan
    from core.scan.nominal import nominal_from_class
    from core.scan.synth import SampleOptions, sample_scan, synth_jaw

    nominal = nominal_from_class(tc, side)  # type: ignore[arg-type]
    lam = (tc.lambda_max or 0.0) / 2 if lam is None else lam
    pts, _ = sample_scan(
        synth_jaw(nominal, lam), SampleOptions(n_points=n_points, scale=scale), rng=seed
    )
    path = tmp / f"scan-{seed}-{n_points}-{scale}{suffix}"
    write_scan(pts, path)
    return path.read_bytes()


@pytest.fixture(scope="session")
def seed_scan(seed_tclass: ToleranceClass, tmp_path_factory: pytest.TempPathFactory) -> bytes:
    return synth_scan_bytes(seed_tclass, tmp=tmp_path_factory.mktemp("scans"))


@pytest.fixture
def classed(svc: Svc, seed_tclass: ToleranceClass) -> tuple[Svc, str]:
    return svc, install_class(svc.runtime, seed_tclass)

"""Alembic environment: always driven programmatically with a connection in ``config.attributes``."""

from __future__ import annotations

from alembic import context

from service.storage import models  # noqa: F401  (register tables)
from service.storage.db import Base

config = context.config
connection = config.attributes["connection"]
context.configure(
    connection=connection,
    target_metadata=Base.metadata,
    render_as_batch=connection.dialect.name == "sqlite",
    compare_type=True,
)
with context.begin_transaction():
    context.run_migrations()

"""Alembic migrations of the jawqc database (run on app start by service.storage.migrate)."""

"""Alembic revision files (dated names)."""

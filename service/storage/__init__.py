"""Persistence: SQLAlchemy 2 engine/ORM/repository, content-addressed blobs, Alembic migrations."""

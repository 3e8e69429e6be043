"""Durable jobs: rows in the database (queue.py), an in-process pool (worker.py), and the
runner-agnostic task bodies (tasks.py) that a Celery runner can call unchanged."""

"""Pydantic request/response models, one module per resource (apart from the ORM rows).

Conversion to and from core types and ORM rows happens here (``from_row``/``to_core``)
and nowhere else.
"""

"""Shared schema pieces."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

__all__ = ["Links", "Strict"]


class Strict(BaseModel):
    """Request models reject unknown fields (the field is named in the 422)."""

    model_config = ConfigDict(extra="forbid")


class Links(BaseModel):
    """Hyperlinks to related resources (absolute paths)."""

    model_config = ConfigDict(extra="allow")
    self: str

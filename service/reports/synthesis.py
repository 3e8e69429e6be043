"""Rendering of a J_max synthesis (``SynthesisResult.to_dict()``, format jawqc.design-synthesis/1).

Pure: data in, text out. ``jawqc design`` prints these; the HTTP API returns the same dict.
"""

from __future__ import annotations

import json
from typing import Any

__all__ = ["synthesis_json", "synthesis_text"]


def synthesis_json(doc: dict[str, Any]) -> str:
    """The synthesis document as JSON text (non-finite numbers refused)."""
    return json.dumps(doc, indent=2, allow_nan=False) + "\n"


def _pt(p: Any) -> str:
    return "-" if p is None else f"({p[0]:.3f}, {p[1]:.3f})"


def synthesis_text(doc: dict[str, Any]) -> str:
    """A short human summary: verdict, modules, contacts, class, or the failed requirement."""
    lines: list[str] = []
    search = doc.get("search") or {}
    if not doc.get("found"):
        f = doc.get("failure") or {}
        lines.append("J_max synthesis: no admissible jaw")
        lines.append(f"requirement: {f.get('requirement')}")
        lines.append(f"reason: {f.get('reason')}")
        codes = f.get("codes") or {}
        if codes:
            lines.append(
                "failures over the designs checked: "
                + ", ".join(f"{k} {v}" for k, v in sorted(codes.items()))
            )
        lines.append(f"checks: {search.get('checks', 0)}")
        return "\n".join(lines) + "\n"
    lines.append("J_max synthesis: admissible design found")
    lines.append(f"total contact length: {doc['contact_length_mm']:.3f} mm")
    design = doc.get("design") or {}
    jaws = design.get("jaws") or {}
    labels = iter(doc.get("segments") or [])
    for side in ("right", "left"):
        for seg in (jaws.get(side) or {}).get("segments", []):
            info = next(labels, {})
            lines.append(
                f"  {info.get('label', '?'):>3} on {info.get('edge', '?'):>3}: "
                f"{_pt(seg[0])} -> {_pt(seg[1])}  {info.get('length_mm', float('nan')):.3f} mm"
            )
    c = doc.get("contacts") or {}
    lines.append(
        f"toppling vertex A: {_pt(c.get('toppling'))}  pushing vertex A': {_pt(c.get('pushing'))}"
    )
    if doc.get("form_closure_margin") is not None:
        lines.append(f"form-closure margin: {doc['form_closure_margin']:.4f}")
    tc = doc.get("tolerance_class")
    if tc:
        lam = tc.get("lambda_max")
        lines.append(
            f"lambda_max: {'-' if lam is None else f'{lam:.3f}'} mm (binding {tc.get('binding')})"
        )
    norm = doc.get("normalisation")
    if norm:
        lines.append(
            f"part normalised: origin {_pt(norm['origin'])}, rotated {norm['rotation_deg']:.4f} deg"
        )
    lines.append(
        f"checks: {search.get('checks', 0)}, exhaustive on the candidate grid: "
        f"{search.get('exhaustive_on_grid')}"
    )
    return "\n".join(lines) + "\n"

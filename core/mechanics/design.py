"""The design document: part, jaws, plates, declared contacts (DESIGN.md §2, issue 2).

``parse_design`` turns the design JSON of ``docs/formats.md`` into frozen types and rejects
*malformed* input (not JSON, unknown key, wrong type, non-finite number, wrong shape) with a
:class:`core.errors.DesignError` whose ``path`` is a JSON pointer. Geometric validity (convexity,
COM, segments on edges, friction bounds, ...) is **not** checked here: it yields the validation
codes of MECHANICS.md §1 inside ``core.mechanics.admissibility.check_admissible``.

Examples
--------
>>> d = parse_design('''{"part": {"vertices": [[0,0],[2,0],[1,2]], "com": [1, 0.5],
...   "theta_f_deg": 20, "mu_gripper": 0.1, "mu_surface": [0.1, 0.2]},
...   "jaws": {"right": {"segments": [[[1.2, 0.5], [1.0, 1.5]]]},
...            "left": {"segments": [[[-0.2, 1.0], [-0.5, 0.4]]]}}}''')
>>> d.part.mu_surface
FrictionRange(lo=0.1, hi=0.2)
>>> parse_design(design_to_dict(d)) == d
True
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from core.errors import DesignError, GeometryError
from core.typed import Array, Points2D, Side, Vec2


def _next(a: Array) -> Array:
    """a shifted by one along axis 0 (a[1], ..., a[n-1], a[0]); cheaper than np.roll."""
    return np.concatenate((a[1:], a[:1]))


__all__ = [
    "DEFAULT_PLATE_DEPTH",
    "DEFAULT_PLATE_MARGIN",
    "DEFAULT_PLATE_THICKNESS",
    "Design",
    "FrictionRange",
    "JawSpec",
    "PartSpec",
    "Plate",
    "PlateSpec",
    "design_to_dict",
    "final_part_vertices",
    "jaw",
    "module_polygons",
    "parse_design",
    "resolve_plate",
]

#: mm, front-face offset outward and plate height margin of the default plate (MECHANICS §1.6).
DEFAULT_PLATE_MARGIN = 5.0
#: mm, default plate thickness t (MECHANICS §1.6).
DEFAULT_PLATE_THICKNESS = 10.0
#: mm, default plate depth D along y (3D only, DESIGN.md §2).
DEFAULT_PLATE_DEPTH = 20.0

_PLATE_FIELDS = ("x_front", "thickness", "z_lo", "z_hi", "depth")


def _frozen(a: Array) -> Array:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, slots=True)
class FrictionRange:
    """Coulomb friction coefficient range [lo, hi] (a number x means (x, x)); MECHANICS §6."""

    lo: float
    hi: float


@dataclass(frozen=True, slots=True, eq=False)
class PartSpec:
    """The part as given.

    vertices : (n, 2) float, mm, body frame = initial resting pose (v_1 = P at the origin).
    com : (2,) float, mm, body frame.
    theta_f_deg : degrees, final CCW rotation about P.
    mu_gripper, mu_surface : friction ranges jaw-part (mu_g) and table-part (mu_s).
    vertex_clearance : eps, mm (= eps_moving, MECHANICS §2.4, §9).
    """

    vertices: Points2D
    com: Vec2
    theta_f_deg: float
    mu_gripper: FrictionRange
    mu_surface: FrictionRange
    vertex_clearance: float

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PartSpec):
            return NotImplemented
        return (
            np.array_equal(self.vertices, other.vertices)
            and np.array_equal(self.com, other.com)
            and self.theta_f_deg == other.theta_f_deg
            and self.mu_gripper == other.mu_gripper
            and self.mu_surface == other.mu_surface
            and self.vertex_clearance == other.vertex_clearance
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, slots=True)
class PlateSpec:
    """Plate fields as given; ``None`` = default (MECHANICS §1.6)."""

    x_front: float | None = None
    thickness: float | None = None
    z_lo: float | None = None
    z_hi: float | None = None
    depth: float | None = None


@dataclass(frozen=True, slots=True)
class Plate:
    """Resolved back plate of one jaw, mm, in W at the final grasp (MECHANICS §1.6).

    Jaw R occupies x in [x_front, x_front + thickness], jaw L x in [x_front - thickness,
    x_front]; both z in [z_lo, z_hi]; y in [0, depth].
    """

    x_front: float
    thickness: float
    z_lo: float
    z_hi: float
    depth: float


@dataclass(frozen=True, slots=True, eq=False)
class JawSpec:
    """One jaw as given.

    side : "right" (R, toppling jaw, +x) or "left" (L, pushing jaw, -x).
    segments : (m, 2, 2) float, mm, ``segments[k] = [p_k, q_k]`` in W at the final grasp.
    plate : explicit plate fields or ``None`` (all defaults).
    """

    side: Side
    segments: Array
    plate: PlateSpec | None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, JawSpec):
            return NotImplemented
        return (
            self.side == other.side
            and self.segments.shape == other.segments.shape
            and np.array_equal(self.segments, other.segments)
            and self.plate == other.plate
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, slots=True, eq=False)
class Design:
    """A complete design document (issue 2).

    toppling_vertex, pushing_vertex : (2,) float, mm, in W, declared A and A' or ``None``
        (identified, MECHANICS §2.5).
    min_contact_length : l_min, mm (MECHANICS §10, default 0).
    """

    part: PartSpec
    right: JawSpec
    left: JawSpec
    toppling_vertex: Vec2 | None = None
    pushing_vertex: Vec2 | None = None
    min_contact_length: float = 0.0

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Design):
            return NotImplemented

        def same(a: Vec2 | None, b: Vec2 | None) -> bool:
            if a is None or b is None:
                return a is None and b is None
            return bool(np.array_equal(a, b))

        return (
            self.part == other.part
            and self.right == other.right
            and self.left == other.left
            and same(self.toppling_vertex, other.toppling_vertex)
            and same(self.pushing_vertex, other.pushing_vertex)
            and self.min_contact_length == other.min_contact_length
        )

    __hash__ = None  # type: ignore[assignment]


# ----------------------------------------------------------------------------- parsing


def _ptr(path: str, key: str | int) -> str:
    k = str(key).replace("~", "~0").replace("/", "~1")
    return f"{path}/{k}"


def _number(x: Any, path: str) -> float:
    if isinstance(x, bool) or not isinstance(x, int | float):
        raise DesignError(f"expected a number, got {_kind(x)}", path)
    v = float(x)
    if not math.isfinite(v):
        raise DesignError(f"expected a finite number, got {x!r}", path)
    return v


def _kind(x: Any) -> str:
    if x is None:
        return "null"
    if isinstance(x, bool):
        return "a boolean"
    if isinstance(x, int | float):
        return f"the number {x!r}"
    if isinstance(x, str):
        return "a string"
    if isinstance(x, list | tuple):
        return f"a list of length {len(x)}"
    if isinstance(x, Mapping):
        return "an object"
    return type(x).__name__


def _object(x: Any, path: str, required: tuple[str, ...], optional: tuple[str, ...]) -> None:
    if not isinstance(x, Mapping):
        raise DesignError(f"expected an object, got {_kind(x)}", path or "/")
    for key in x:
        if not isinstance(key, str) or (key not in required and key not in optional):
            allowed = ", ".join(repr(k) for k in (*required, *optional))
            raise DesignError(f"unknown key {key!r} (allowed: {allowed})", _ptr(path, key))
    for key in required:
        if key not in x:
            raise DesignError(f"missing required key {key!r}", _ptr(path, key))


def _point(x: Any, path: str) -> list[float]:
    if not isinstance(x, list | tuple) or len(x) != 2:
        raise DesignError(f"expected a point [x, z], got {_kind(x)}", path)
    return [_number(x[0], _ptr(path, 0)), _number(x[1], _ptr(path, 1))]


def _points(x: Any, path: str) -> Points2D:
    if not isinstance(x, list | tuple):
        raise DesignError(f"expected a list of points [[x, z], ...], got {_kind(x)}", path)
    pts = [_point(p, _ptr(path, i)) for i, p in enumerate(x)]
    return _frozen(np.array(pts, dtype=np.float64).reshape(len(pts), 2))


def _segments(x: Any, path: str) -> Array:
    if not isinstance(x, list | tuple):
        raise DesignError(
            f"expected a list of segments [[[x, z], [x, z]], ...], got {_kind(x)}", path
        )
    segs = []
    for i, s in enumerate(x):
        p = _ptr(path, i)
        if not isinstance(s, list | tuple) or len(s) != 2:
            raise DesignError(f"expected a segment [[x, z], [x, z]], got {_kind(s)}", p)
        segs.append([_point(s[0], _ptr(p, 0)), _point(s[1], _ptr(p, 1))])
    return _frozen(np.array(segs, dtype=np.float64).reshape(len(segs), 2, 2))


def _friction(x: Any, path: str) -> FrictionRange:
    if isinstance(x, list | tuple):
        if len(x) != 2:
            raise DesignError(f"expected a number or [min, max], got {_kind(x)}", path)
        return FrictionRange(_number(x[0], _ptr(path, 0)), _number(x[1], _ptr(path, 1)))
    if isinstance(x, bool) or not isinstance(x, int | float):
        raise DesignError(f"expected a number or [min, max], got {_kind(x)}", path)
    v = _number(x, path)
    return FrictionRange(v, v)


def _plate(x: Any, path: str) -> PlateSpec | None:
    if x is None:
        return None
    _object(x, path, (), _PLATE_FIELDS)
    vals: dict[str, float | None] = {}
    for key in _PLATE_FIELDS:
        v = x.get(key)
        vals[key] = None if v is None else _number(v, _ptr(path, key))
    return PlateSpec(**vals)


def _jaw(x: Any, path: str, side: Side) -> JawSpec:
    _object(x, path, ("segments",), ("plate",))
    return JawSpec(
        side=side,
        segments=_segments(x["segments"], _ptr(path, "segments")),
        plate=_plate(x.get("plate"), _ptr(path, "plate")),
    )


def parse_design(doc: Mapping[str, Any] | str | bytes) -> Design:
    """Parse a design document (the format of docs/formats.md, issue 2).

    Parameters
    ----------
    doc : a mapping (already decoded JSON), or JSON text (str/bytes, UTF-8).

    Returns
    -------
    Design with read-only float64 arrays, numbers exactly as given.

    Raises
    ------
    DesignError
        Not JSON, unknown or missing key, wrong type, non-finite number or wrong shape;
        ``err.path`` is the JSON pointer of the offending value (``""`` = the whole document).
    """
    if isinstance(doc, bytes | bytearray):
        try:
            doc = bytes(doc).decode("utf-8")
        except UnicodeDecodeError as e:
            raise DesignError(f"design is not UTF-8 text ({e.reason} at byte {e.start})") from None
    if isinstance(doc, str):
        try:
            doc = json.loads(doc, parse_constant=_reject_constant)
        except json.JSONDecodeError as e:
            raise DesignError(
                f"design is not valid JSON: {e.msg} at line {e.lineno} column {e.colno}"
            ) from None
    _object(doc, "", ("part", "jaws"), ("toppling_vertex", "pushing_vertex", "min_contact_length"))
    assert isinstance(doc, Mapping)
    part = doc["part"]
    _object(
        part,
        "/part",
        ("vertices", "com", "theta_f_deg", "mu_gripper", "mu_surface"),
        ("vertex_clearance",),
    )
    vc = part.get("vertex_clearance", 0.0)
    part_spec = PartSpec(
        vertices=_points(part["vertices"], "/part/vertices"),
        com=_frozen(np.array(_point(part["com"], "/part/com"))),
        theta_f_deg=_number(part["theta_f_deg"], "/part/theta_f_deg"),
        mu_gripper=_friction(part["mu_gripper"], "/part/mu_gripper"),
        mu_surface=_friction(part["mu_surface"], "/part/mu_surface"),
        vertex_clearance=_number(vc, "/part/vertex_clearance"),
    )
    jaws = doc["jaws"]
    _object(jaws, "/jaws", ("right", "left"), ())

    def opt_point(key: str) -> Vec2 | None:
        v = doc.get(key)
        return None if v is None else _frozen(np.array(_point(v, "/" + key)))

    mcl = doc.get("min_contact_length")
    return Design(
        part=part_spec,
        right=_jaw(jaws["right"], "/jaws/right", "right"),
        left=_jaw(jaws["left"], "/jaws/left", "left"),
        toppling_vertex=opt_point("toppling_vertex"),
        pushing_vertex=opt_point("pushing_vertex"),
        min_contact_length=0.0 if mcl is None else _number(mcl, "/min_contact_length"),
    )


def _reject_constant(name: str) -> float:
    raise DesignError(f"non-finite number {name} is not allowed in a design")


def _fr(f: FrictionRange) -> float | list[float]:
    return f.lo if f.lo == f.hi else [f.lo, f.hi]


def design_to_dict(design: Design) -> dict[str, Any]:
    """Serialise a design to the JSON-ready dict of docs/formats.md (exact inverse of parsing).

    ``parse_design(design_to_dict(d)) == d`` for every parsed design. Optional fields that are
    ``None`` are omitted; ``vertex_clearance`` and ``min_contact_length`` are always written.
    """
    part = design.part
    out: dict[str, Any] = {
        "part": {
            "vertices": part.vertices.tolist(),
            "com": part.com.tolist(),
            "theta_f_deg": part.theta_f_deg,
            "mu_gripper": _fr(part.mu_gripper),
            "mu_surface": _fr(part.mu_surface),
            "vertex_clearance": part.vertex_clearance,
        },
        "jaws": {},
    }
    for js in (design.right, design.left):
        j: dict[str, Any] = {"segments": js.segments.tolist()}
        if js.plate is not None:
            j["plate"] = {
                k: getattr(js.plate, k) for k in _PLATE_FIELDS if getattr(js.plate, k) is not None
            }
        out["jaws"][js.side] = j
    if design.toppling_vertex is not None:
        out["toppling_vertex"] = design.toppling_vertex.tolist()
    if design.pushing_vertex is not None:
        out["pushing_vertex"] = design.pushing_vertex.tolist()
    out["min_contact_length"] = design.min_contact_length
    return out


# ----------------------------------------------------------------------------- geometry helpers


def jaw(design: Design, side: Side) -> JawSpec:
    """The jaw of ``side`` ("right" = R, "left" = L)."""
    if side == "right":
        return design.right
    if side == "left":
        return design.left
    raise ValueError(f"side must be 'right' or 'left', got {side!r}")


def final_part_vertices(part: PartSpec) -> Points2D:
    """(n, 2) part vertices at the final grasp in W: R(theta_f) v_j (t_X(theta_f) = 0, §1)."""
    th = math.radians(part.theta_f_deg)
    c, s = math.cos(th), math.sin(th)
    rot = np.array([[c, -s], [s, c]])
    out: Points2D = np.asarray(part.vertices, dtype=np.float64) @ rot.T
    return out


def resolve_plate(design: Design, side: Side) -> Plate:
    """Resolved plate of jaw ``side`` (MECHANICS §1.6, DESIGN.md §2).

    Defaults: x_front = extreme x (max for R, min for L) over the jaw's endpoints and the part's
    final-pose vertices, moved 5 mm outward; thickness 10; z_lo = z_min - min(5, z_min/2),
    z_hi = z_max + 5 (z_min, z_max over that jaw's endpoints); depth 20. Explicit fields override
    the defaults one by one. Uses the endpoints as given (not snapped).

    Raises
    ------
    GeometryError
        A default is needed but the jaw has no segments.
    """
    js = jaw(design, side)
    spec = js.plate or PlateSpec()
    pts = js.segments.reshape(-1, 2)
    need = spec.x_front is None or spec.z_lo is None or spec.z_hi is None
    if need and len(pts) == 0:
        raise GeometryError(f"jaw {side} has no segments: its plate defaults are undefined")
    if spec.x_front is not None:
        x_f = spec.x_front
    else:
        xs = np.concatenate([pts[:, 0], final_part_vertices(design.part)[:, 0]])
        if side == "right":
            x_f = float(xs.max()) + DEFAULT_PLATE_MARGIN
        else:
            x_f = float(xs.min()) - DEFAULT_PLATE_MARGIN
    if spec.z_lo is not None:
        z_lo = spec.z_lo
    else:
        z_min = float(pts[:, 1].min())
        z_lo = z_min - min(DEFAULT_PLATE_MARGIN, z_min / 2.0)
    z_hi = spec.z_hi if spec.z_hi is not None else float(pts[:, 1].max()) + DEFAULT_PLATE_MARGIN
    return Plate(
        x_front=float(x_f),
        thickness=DEFAULT_PLATE_THICKNESS if spec.thickness is None else spec.thickness,
        z_lo=float(z_lo),
        z_hi=float(z_hi),
        depth=DEFAULT_PLATE_DEPTH if spec.depth is None else spec.depth,
    )


def _ccw(poly: Points2D) -> Points2D:
    x, z = poly[:, 0], poly[:, 1]
    area2 = float(np.dot(x, _next(z)) - np.dot(z, _next(x)))
    return poly[::-1].copy() if area2 < 0 else poly


def module_polygons(segments: Array, plate: Plate, side: Side) -> list[Points2D]:
    """Convex pieces of the jaw polygon J_X in W at the final grasp (MECHANICS §1.6).

    Parameters
    ----------
    segments : (m, 2, 2) float, mm, ``[p, q]`` per module.
    plate : resolved plate.
    side : "right" or "left" (which side of the front face the plate lies on).

    Returns
    -------
    m + 1 polygons, each (k, 2) CCW: one right trapezoid (p, q, (x_f, z_q), (x_f, z_p)) per
    segment, then the plate rectangle.
    """
    segs = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)
    x_f = plate.x_front
    out: list[Points2D] = []
    for p, q in segs:
        out.append(_ccw(np.array([p, q, [x_f, q[1]], [x_f, p[1]]], dtype=np.float64)))
    x0, x1 = (x_f, x_f + plate.thickness) if side == "right" else (x_f - plate.thickness, x_f)
    rect = np.array([[x0, plate.z_lo], [x1, plate.z_lo], [x1, plate.z_hi], [x0, plate.z_hi]])
    out.append(_ccw(rect))
    return out

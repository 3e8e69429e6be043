"""``jawqc sample``: write synthetic scans of a jaw with a truth file (core.scan.synth).

Examples::

    jawqc sample --side right --state good -o out/            # J(lambda_max / 2)
    jawqc sample --side left --lambda -0.3 --formats ply,stl -o out/
    jawqc sample --side right --offset R1=0.2 --tilt R2=0.1 --unseen front --support-plane -o out/
    jawqc sample --side right --scene end --objects table,clamp --views front-left,front-right,back -o out/

``--scene SETUP`` scans the jaw with the virtual structured-light scanner of
:mod:`core.scan.scanner` (ray casting, projector occlusion, grazing dropout, mixed pixels,
multi-view registration error) standing in SETUP among ``--objects``; the image width
``--pixels`` sets the density instead of ``--points``.

The jaw comes from a tolerance class (``--class``) or from a design (``--design``, default the
seed), whose class is computed on the fly. Exit 0 on success, 2 with one line on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from service.commands._common import cli_error

if TYPE_CHECKING:
    from core.scan.synth import SynthJaw
    from core.typed import Points3D

__all__ = ["add_arguments", "run"]

_SEED = Path(__file__).resolve().parents[2] / "samples" / "seed" / "design.json"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``jawqc sample``."""
    from core.scan.synth import SAMPLE_FORMATS

    src = parser.add_mutually_exclusive_group()
    src.add_argument("--class", dest="tclass", metavar="CLASS.json", help="tolerance-class file")
    src.add_argument(
        "--design", metavar="DESIGN.json", help="design (its class is computed); default: the seed"
    )
    parser.add_argument("--side", choices=("left", "right"), default="right")
    state = parser.add_mutually_exclusive_group()
    state.add_argument(
        "--state",
        choices=("good", "jmax", "bad-short", "bad-profile"),
        default="good",
        help="good = J(lambda_max/2), jmax = J(0), bad-short = J(-0.3) (tips beyond J_max), "
        "bad-profile = J(lambda_max/2) with the first contact face 0.2 mm proud",
    )
    state.add_argument("--lambda", dest="lam", type=float, help="jaw state J(lambda), mm")
    parser.add_argument(
        "--offset",
        action="append",
        default=[],
        metavar="LABEL=MM",
        help="move a contact face along its outward normal (repeatable)",
    )
    parser.add_argument(
        "--tilt",
        action="append",
        default=[],
        metavar="LABEL=DEG",
        help="turn a contact face about its midpoint (repeatable)",
    )
    parser.add_argument("--points", type=int, default=200_000, help="surface points")
    parser.add_argument("--sigma", type=float, default=0.02, help="noise along the normal, mm")
    parser.add_argument("--outliers", type=float, default=0.0, help="outlier fraction")
    parser.add_argument(
        "--unseen",
        default="",
        help="comma list of unseen faces (R1, D1, front, horizontal, end0, ...)",
    )
    parser.add_argument(
        "--support-plane", action="store_true", help="add a support plane under y = 0"
    )
    parser.add_argument(
        "--no-pose", action="store_true", help="leave the scan in W (no random pose)"
    )
    parser.add_argument(
        "--scale", type=float, default=1.0, help="unit factor (0.001 writes metres)"
    )
    parser.add_argument(
        "--formats",
        default="ply",
        help=f"comma list of {','.join(SAMPLE_FORMATS)} (meshes are the noise-free solid)",
    )
    from core.scan.scanner import OBJECTS, SETUPS, VIEWS

    parser.add_argument(
        "--scene",
        choices=SETUPS,
        default=None,
        help="scan a scene with the virtual scanner: the jaw on its end face y = 0 (end), on "
        "D2 (bottom), on D1 (back) or held free (free)",
    )
    parser.add_argument(
        "--objects", default="table", help=f"with --scene: comma list of {','.join(OBJECTS)}"
    )
    parser.add_argument(
        "--views",
        default="",
        help=f"with --scene: comma list of {','.join(VIEWS)} or AZ:EL (degrees, table frame); "
        "default: front-left,front-right and back (front-left,front-right lying on D1)",
    )
    parser.add_argument("--pixels", type=int, default=480, help="with --scene: image width")
    parser.add_argument(
        "--registration-error",
        type=float,
        default=0.005,
        help="with --scene: per-view merge error, mm (1 sigma)",
    )
    parser.add_argument("--name", default=None, help="file stem (default <side>-<state>)")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    parser.add_argument("-o", "--output", default=".", help="output directory")


def _pairs(items: list[str], what: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for it in items:
        if "=" not in it:
            raise ValueError(f"--{what} needs LABEL=VALUE, got {it!r}")
        k, v = it.split("=", 1)
        out[k.strip()] = float(v)
    return out


def _scene(args: argparse.Namespace, jaw: SynthJaw) -> tuple[Points3D, dict[str, Any]]:
    """Scan ``jaw`` in the scene the arguments describe (core.scan.scanner)."""
    import numpy as np

    from core.scan.scanner import SceneOptions, scan_scene

    if args.unseen or args.support_plane or args.outliers:
        raise ValueError(
            "--scene scans what the views see: drop --unseen, --support-plane, --outliers"
        )
    views: list[str | tuple[float, float]] = []
    for v in (x.strip() for x in args.views.split(",") if x.strip()):
        if ":" in v:
            az, el = v.split(":", 1)
            views.append((float(az), float(el)))
        else:
            views.append(v)
    opt = SceneOptions(
        setup=args.scene,
        objects=tuple(o.strip() for o in args.objects.split(",") if o.strip()),
        views=tuple(views),
        pixels=args.pixels,
        sigma=args.sigma,
        registration_error=args.registration_error,
        pose=not args.no_pose,
    )
    if args.pixels < 16:
        raise ValueError(f"--pixels must be at least 16, got {args.pixels}")
    sc = scan_scene(jaw, opt, rng=args.seed)
    return np.array(sc.points), sc.truth


def run(args: argparse.Namespace) -> int:
    """Build the jaw, sample it, write the files; print their names as JSON."""
    from core.errors import JawqcError
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import ToleranceClass, tolerance_class
    from core.scan.nominal import nominal_from_class
    from core.scan.synth import SAMPLE_FORMATS, SampleOptions, sample_scan, synth_jaw, write_sample

    try:
        if args.tclass:
            tc = ToleranceClass.from_dict(Path(args.tclass).read_bytes())
        else:
            tc = tolerance_class(parse_design(Path(args.design or _SEED).read_bytes()))
        nom = nominal_from_class(tc, args.side)
        lam_max = tc.lambda_max
        if args.lam is not None:
            lam, state = args.lam, f"lambda{args.lam:g}"
        else:
            if lam_max is None and args.state in ("good", "bad-profile"):
                return cli_error("the class is empty (no lambda_max): give --lambda")
            lam = {
                "good": (lam_max or 0) / 2,
                "jmax": 0.0,
                "bad-short": -0.3,
                "bad-profile": (lam_max or 0) / 2,
            }[args.state]
            state = args.state
        offs = _pairs(args.offset, "offset")
        if args.lam is None and args.state == "bad-profile":
            offs.setdefault(nom.labels()[0], 0.2)
        tilts = _pairs(args.tilt, "tilt")
        labels = set(nom.labels())
        for k in set(offs) | set(tilts):
            if k not in labels:
                return cli_error(f"unknown face {k!r} (this jaw has {', '.join(sorted(labels))})")
        faces = {k: (offs.get(k, 0.0), tilts.get(k, 0.0)) for k in set(offs) | set(tilts)}
        formats = tuple(f.strip() for f in args.formats.split(",") if f.strip())
        for f in formats:
            if f not in SAMPLE_FORMATS:
                return cli_error(f"unknown format {f!r} (known: {', '.join(SAMPLE_FORMATS)})")
        jaw = synth_jaw(nom, lam, faces)
        if args.scene is not None:
            pts, truth = _scene(args, jaw)
            truth["class_revision"] = tc.revision
            name = args.name or f"{args.side}-{state}-{args.scene}"
            paths = write_sample(jaw, pts, truth, args.output, name, formats)
            sys.stdout.write(
                json.dumps({"files": [str(p) for p in paths], "lambda": lam, "side": args.side})
                + "\n"
            )
            return 0
        opt = SampleOptions(
            n_points=args.points,
            sigma=args.sigma,
            outlier_fraction=args.outliers,
            unseen=tuple(u.strip() for u in args.unseen.split(",") if u.strip()),
            support_plane=args.support_plane,
            pose=not args.no_pose,
            scale=args.scale,
        )
        pts, truth = sample_scan(jaw, opt, rng=args.seed)
        truth["class_revision"] = tc.revision
        name = args.name or f"{args.side}-{state}"
        paths = write_sample(jaw, pts, truth, args.output, name, formats)
    except (OSError, ValueError, JawqcError) as exc:
        return cli_error(exc)
    sys.stdout.write(
        json.dumps({"files": [str(p) for p in paths], "lambda": lam, "side": args.side}) + "\n"
    )
    return 0

"""The paper's mechanics: Problem (1) (admissibility) and Problem (2) (the tolerance class).

Modules (MECHANICS.md clause in brackets), in the order a check runs them:

- ``design``: the design document (DESIGN.md §2): part, jaws, plates, declared contacts;
- ``geometry``: planar primitives of the part (support polygon, COM, edge frames);
- ``validation``: §1 steps 1-6, every failure a validation code;
- ``contacts``: §2.5 contact identification (toppling vertex A, pushing vertex A') and §1 step 7;
- ``kinematics``: §2-§3 regimes, contact-edge switches, the translation t_X(theta);
- ``toppling``: §2.2, §2.4, §5-§6 conditions (kernel: ``_conditions``);
- ``pushing``: §7 pushing phase and §5.5 initiation;
- ``trajectory``: §8 clearance sweep (kernels: ``_sweep``, ``_roots``);
- ``quasi_vertex``: §8.3 the paper's quasi-vertex test (a diagnostic);
- ``closure``: §9 form closure and EPS_FINAL (kernel: ``_wrench_hull``);
- ``admissibility``: Problem (1), the §11 diagnostics tree;
- ``tolerance_class``: Problem (2), lambda_max, J_min and the class file (§10).

This package never imports ``core.scan`` (a checked contract). Import the modules directly,
e.g. ``from core.mechanics.admissibility import check_admissible``; this ``__init__`` imports
nothing, so loading one module does not load the others.
"""

from __future__ import annotations

__all__: list[str] = ["MECHANICS_VERSION"]

#: Version of the mechanics' results: bump it whenever the same design and parameters can give
#: another tolerance class (lambda_max, binding or verdict). Stored class revisions verified by an
#: older version are re-checked (``jawqc classes verify``, the service at start; docs/api.md).
#: "2026-12-21.issue10": contact identification, the class re-check, EVAL_ERROR, PUSH_TIP at
#: jamming/lifting corners, lengths relative to the part (docs/errata.md 10.1-10.5).
MECHANICS_VERSION = "2026-12-21.issue10"

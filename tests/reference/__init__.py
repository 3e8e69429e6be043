"""Independent brute-force reference of the MECHANICS.md model (§12), for tests and benchmarks.

Nothing here imports core.kinematics, core.toppling, core.trajectory, core.closure,
core.admissibility or core.tolerance_class: independence is the point. core.design is used for
parsing only and core.tolerances for the named thresholds.
"""

from tests.reference.brute import reference_check, reference_jaw_at_lambda

__all__ = ["reference_check", "reference_jaw_at_lambda"]

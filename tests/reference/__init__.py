"""Independent brute-force reference of the MECHANICS.md model (§12), for tests and benchmarks.

Nothing here imports core.mechanics.kinematics, core.mechanics.toppling, core.mechanics.trajectory, core.mechanics.closure,
core.mechanics.admissibility or core.mechanics.tolerance_class: independence is the point. core.mechanics.design is used for
parsing only and core.tolerances for the named thresholds.
"""

from tests.reference.brute import reference_check, reference_jaw_at_lambda

__all__ = ["reference_check", "reference_jaw_at_lambda"]

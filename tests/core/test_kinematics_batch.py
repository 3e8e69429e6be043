"""The vectorised contact-edge pass of large parts gives the scalar pass's regimes (issue 10 item 6)."""

from __future__ import annotations

import pytest

import core.mechanics.kinematics as kin
from core.mechanics.admissibility import check_admissible
from core.mechanics.design import parse_design
from tests.support.generators import build_jaws_for_part, random_convex_part


@pytest.mark.parametrize(("seed", "n"), [(3, 100), (8, 200)])
def test_batched_contact_edges_give_the_scalar_regimes(
    seed: int, n: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """contact_kinematics on colliding dome parts (n // 5 modules per jaw, contacts identified)
    above ``_BATCH_MIN_N`` vertices: regimes (edges, signs, bounds) and switches are equal bit
    for bit with the batch and with the scalar loop."""
    d = parse_design(
        build_jaws_for_part(random_convex_part(seed, n=n, shape="dome"), seed, modules=n // 5)
    )
    res = check_admissible(d)
    geom = res.validation.geometry
    a, a2 = res.contacts_used
    assert geom is not None and a is not None and a2 is not None and geom.n > kin._BATCH_MIN_N
    batched = kin.contact_kinematics(geom, a, a2)
    monkeypatch.setattr(kin, "_BATCH_MIN_N", 10**9)
    scalar = kin.contact_kinematics(geom, a, a2)
    assert batched.regimes == scalar.regimes and batched.switches == scalar.switches
    assert len(batched.regimes) > 5 and all(r.i >= 0 and r.k >= 0 for r in batched.regimes)

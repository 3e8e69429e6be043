"""The class's promise as a checked invariant (issue 10 item 2, docs/errata.md 10.2).

Fault injection: ``core.mechanics.contacts._group_winner`` is replaced by the pre-fix rule (the
group's first member stands for it) to restore the issue-10 item-1 defect; the re-check must
then catch it on its own. Nothing that runs here is mocked.
"""

from __future__ import annotations

import copy
import itertools
import json
from pathlib import Path
from typing import Any

import pytest

import core.mechanics._recheck as recheck_mod
import core.mechanics.contacts as contacts_mod
from core.mechanics._recheck import FRACTIONS, dense_lambdas, refine_down
from core.mechanics.design import Design, parse_design
from core.mechanics.tolerance_class import BindingKind, ToleranceClass, tolerance_class

SHORT_R2 = [[14.503211, 90.462045], [5.905, 95.568]]


def _short_r2(seed_doc: dict[str, Any]) -> Design:
    doc = copy.deepcopy(seed_doc)
    doc["jaws"]["right"]["segments"][1] = SHORT_R2
    return parse_design(doc)


def _first_member(group: list[int], gaps: Any, k: float) -> int:
    return group[0]  # the identification rule before issue 10 item 1


def test_seed_recheck_passes_and_keeps_its_binding_and_revision(seed_design: Design) -> None:
    tc = tolerance_class(seed_design)
    assert tc.binding == "LENGTH(R1)" and tc.binding_kind is BindingKind.LENGTH
    assert tc.recheck is not None and tc.recheck.ok and not tc.recheck.lowered
    assert tc.recheck.checked >= len(FRACTIONS)
    assert tc.self_check_ok is True
    assert tc.j_min_check is not None and "recheck" not in tc.j_min_check
    stored = json.loads((Path(__file__).parents[2] / "samples/scans/seed-class.json").read_text())
    assert stored["revision"] == tc.revision  # unaffected classes keep their content


def test_dense_points_cover_the_tip_window_near_a(seed_doc: dict[str, Any]) -> None:
    tc = tolerance_class(_short_r2(seed_doc))
    assert tc.lambda_max is not None and tc.toppling_vertex is not None
    c = (tc.toppling_vertex, tc.pushing_vertex)
    lams = sorted(dense_lambdas(tc.segments, c, tc.lambda_max))  # type: ignore[arg-type]
    # R2.p reaches A at lambda = 10: within 0.05 mm on [9.95, 10) at steps <= 0.005 mm
    assert lams[0] == pytest.approx(tc.lambda_max - 0.05, abs=1e-9)
    assert max(b - a for a, b in itertools.pairwise(lams)) <= 0.005 + 1e-12
    assert lams[-1] < tc.lambda_max and tc.recheck is not None and tc.recheck.ok


def test_refinement_finds_the_lower_end_of_the_first_failing_band_without_bisection() -> None:
    def passes(lam: float) -> bool:  # failing bands (3.0, 3.4) and (5.0, 5.2): not monotone
        return not (3.0 < lam < 3.4 or 5.0 < lam < 5.2)

    low, n = refine_down(passes, 3.3, 2.5, 1e-6, 0.005)
    assert 3.0 < low <= 3.0 + 1e-6 and n < 400
    # a failure at 5.1 with no pass below it known: the band holding it, not a bisection's guess
    low, _ = refine_down(passes, 5.1, None, 1e-6, 0.005)
    assert 5.0 < low <= 5.0 + 1e-6
    low, _ = refine_down(lambda lam: False, 0.5, None, 1e-6, 0.005)
    assert low == 0.0


def test_recheck_catches_the_item_1_defect_and_lowers_lambda_max(
    seed_doc: dict[str, Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(contacts_mod, "_group_winner", _first_member)
    tc = tolerance_class(_short_r2(seed_doc))
    assert tc.binding == "RECHECK" and tc.binding_kind is BindingKind.RECHECK
    assert tc.lambda_max is not None and 9.950 < tc.lambda_max < 9.9505
    node = tc.j_min_check["recheck"] if tc.j_min_check else None
    assert node is not None and node["ok"] is True
    assert node["lambda_unchecked"] == pytest.approx(10.0, abs=1e-6)
    assert node["first_failure"]["lambda"] == tc.lambda_max
    assert node["first_failure"]["same_contacts"] is False  # the tip displaced A
    assert tc.self_check_ok is True
    again = ToleranceClass.from_dict(tc.to_dict())
    assert again.revision == tc.revision and again.binding == "RECHECK"


def test_failed_self_check_is_reported(
    seed_doc: dict[str, Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(contacts_mod, "_group_winner", _first_member)
    monkeypatch.setattr(recheck_mod, "_ROUNDS", 0)  # no refinement round: the failure remains
    tc = tolerance_class(_short_r2(seed_doc))
    assert tc.self_check_ok is False
    assert tc.self_check_reason is not None and "self-check failed" in tc.self_check_reason

"""Errors never become admissible (issue 10 item 3).

Fault injection: each stage function of ``check_admissible`` is replaced by one that raises
(the failure of a running part is simulated; nothing that runs here is mocked). The seed is
admissible, so any pass below would be an error turned into a verdict.
"""

from __future__ import annotations

from typing import Any

import pytest

import core.mechanics.admissibility as adm
from core.mechanics.admissibility import STAGES, check_admissible
from core.mechanics.design import Design

#: stage -> the function of core.mechanics.admissibility that runs it
FUNCTION = {
    "contacts": "resolve_contacts",
    "kinematics": "contact_kinematics",
    "toppling": "toppling_check",
    "pushing": "pushing_check",
    "initiation": "initiation_check",
    "trajectory": "trajectory_clearances",
    "form_closure": "_final",
    "length": "_length",
}


def _raiser(exc: Exception) -> Any:
    def boom(*args: Any, **kwargs: Any) -> Any:
        raise exc

    return boom


def test_every_stage_is_covered() -> None:
    assert set(FUNCTION) == set(STAGES)


@pytest.mark.parametrize("stage", STAGES)
@pytest.mark.parametrize(
    "exc", [ZeroDivisionError("injected"), AssertionError("injected"), ValueError("injected")]
)
def test_an_exception_in_a_stage_is_eval_error_not_admissible(
    seed_design: Design, monkeypatch: pytest.MonkeyPatch, stage: str, exc: Exception
) -> None:
    assert check_admissible(seed_design).admissible  # the injected fault is what fails it
    monkeypatch.setattr(adm, FUNCTION[stage], _raiser(exc))
    res = check_admissible(seed_design)
    assert not res.admissible
    assert "EVAL_ERROR" in res.failures
    tree = res.to_dict()
    assert tree["admissible"] is False
    assert tree["evaluation_errors"] == [
        {"stage": stage, "error": type(exc).__name__, "message": "injected"}
    ]


def test_stages_after_a_failed_prerequisite_are_not_evaluated(
    seed_design: Design, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(adm, "contact_kinematics", _raiser(RuntimeError("no kinematics")))
    res = check_admissible(seed_design)
    assert res.failures == ("EVAL_ERROR",)
    assert res.contacts is not None and res.kinematics is None and res.trajectory is None


def test_a_clean_evaluation_has_no_error_node(seed_design: Design) -> None:
    assert "evaluation_errors" not in check_admissible(seed_design).to_dict()


def test_a_validation_exception_propagates(
    seed_design: Design, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(adm, "validate_design", _raiser(RuntimeError("injected")))
    with pytest.raises(RuntimeError, match="injected"):
        check_admissible(seed_design)

"""core.spc: capability indices and individuals/moving-range charts against hand-checked values."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import core.spc
from core.spc import D2, D4, E2, SpcRules, series_stats, yield_rows

LOW = SpcRules(min_n_index=2, min_n_limits=2)

# x = 10.0, 10.2, 9.9, 10.1, 10.3, 9.8 with LSL 9, USL 11, worked by hand:
#   mean = 60.3 / 6 = 10.05; sum of squares = 0.175, s = sqrt(0.175 / 5) = 0.187083
#   MR = 0.2, 0.3, 0.2, 0.2, 0.5 -> MRbar = 1.4 / 5 = 0.28; sigma_w = 0.28 / 1.128 = 0.248227
#   Cp = 2 / (6 * 0.248227) = 1.342857; Cpu = 0.95 / 0.744681 = 1.275714;
#   Cpl = 1.05 / 0.744681 = 1.41; Pp = 2 / 1.122497 = 1.781742; Ppu = 0.95 / 0.561249 = 1.692656;
#   Ppl = 1.05 / 0.561249 = 1.870829; I chart 10.05 -/+ 2.66 * 0.28 = 9.3052 .. 10.7948;
#   MR chart UCL = 3.267 * 0.28 = 0.91476
HAND = [10.0, 10.2, 9.9, 10.1, 10.3, 9.8]


def test_hand_checked_two_sided_series() -> None:
    st = series_stats(HAND, lower=9.0, upper=11.0, rules=LOW)
    assert st.n == 6 and st.min == 9.8 and st.max == 10.3
    assert st.mean == pytest.approx(10.05, abs=1e-12)
    assert st.s == pytest.approx(0.187083, abs=1e-6)
    assert st.mr_bar == pytest.approx(0.28, abs=1e-12)
    assert st.sigma_within == pytest.approx(0.248227, abs=1e-6)
    expect = {"cp": 1.342857, "cpu": 1.275714, "cpl": 1.41, "cpk": 1.275714,
              "pp": 1.781742, "ppu": 1.692656, "ppl": 1.870829, "ppk": 1.692656}  # fmt: skip
    for name, value in expect.items():
        assert getattr(st, name).value == pytest.approx(value, abs=2e-6), name
    assert st.individuals is not None and st.moving_range is not None
    assert (st.individuals.lcl, st.individuals.ucl) == pytest.approx((9.3052, 10.7948), abs=1e-9)
    assert st.moving_range.ucl == pytest.approx(0.91476, abs=1e-9)
    assert st.moving_range.lcl == 0.0
    assert st.out_of_control == () and st.mr_out_of_control == ()


def test_chart_constants_are_the_tabulated_ones() -> None:
    """E2 = 3 / d2 and D4 = 1 + 3 d3 / d2 for subgroups of two (d3 = 0.853)."""
    assert pytest.approx(3 / D2, abs=1e-3) == E2
    assert pytest.approx(1 + 3 * 0.853 / D2, abs=2e-3) == D4


def test_one_sided_limit_states_only_the_one_sided_index() -> None:
    """A profile has only an upper limit: Cpk = Cpu, Cp and Cpl are absent with a reason."""
    st = series_stats(HAND, lower=None, upper=11.0, rules=LOW)
    assert st.cp.value is None and "one-sided" in st.cp.reason
    assert st.cpl.value is None and st.cpl.reason == "no LSL"
    assert st.cpk.value == pytest.approx(1.275714, abs=2e-6) == st.cpu.value
    assert st.ppk.value == pytest.approx(1.692656, abs=2e-6)


def test_below_the_minimum_n_no_index_is_stated() -> None:
    st = series_stats(HAND, lower=9.0, upper=11.0)  # default: 25 values needed
    for name in ("cp", "cpk", "cpu", "cpl", "pp", "ppk"):
        idx = getattr(st, name)
        assert idx.value is None and idx.reason.startswith("n = 6 < 25"), name
    assert st.provisional  # limits from 6 < 20 values
    assert st.individuals is not None  # the chart is still drawn
    assert series_stats(np.linspace(0, 1, 25), lower=-1.0, upper=2.0).cpk.value is not None


def test_constant_values_have_no_index() -> None:
    st = series_stats([0.03] * 30, lower=0.0, upper=0.05)
    assert st.cpk.value is None and st.cpk.reason == "sigma_within is 0: the values do not vary"
    assert st.ppk.value is None and st.ppk.reason == "s is 0: the values do not vary"
    assert st.out_of_control == ()


def test_a_spike_is_out_of_control_on_both_charts() -> None:
    # 24 values alternating 0, 0.1, then 5: MRbar = (23 * 0.1 + 4.9) / 24 = 0.3,
    # mean = 6.2 / 25 = 0.248, UCL = 0.248 + 2.66 * 0.3 = 1.046; MR UCL = 0.9801
    x = [0.0, 0.1] * 12 + [5.0]
    st = series_stats(x, lower=None, upper=1.0)
    assert st.individuals is not None and st.moving_range is not None
    assert st.individuals.ucl == pytest.approx(1.046, abs=1e-9)
    assert st.moving_range.ucl == pytest.approx(0.9801, abs=1e-9)
    assert st.out_of_control == (24,)
    assert st.mr_out_of_control == (24,)


def test_single_and_empty_series() -> None:
    one = series_stats([1.0], lower=0.0, upper=2.0)
    assert one.n == 1 and one.mean == 1.0 and one.s is None and one.individuals is None
    empty = series_stats([], lower=0.0, upper=2.0)
    assert empty.n == 0 and empty.mean is None and empty.cpk.reason == "no values"


def test_bad_input_is_refused() -> None:
    with pytest.raises(ValueError, match="finite; 1 are not"):
        series_stats([1.0, float("nan")], lower=0.0, upper=2.0)
    with pytest.raises(ValueError, match="above upper"):
        series_stats([1.0], lower=3.0, upper=2.0)
    with pytest.raises(ValueError, match="at least 2"):
        SpcRules(min_n_index=1)


def test_indices_are_invariant_to_shift_and_scale_of_values_and_limits() -> None:
    """Cp, Cpk, Pp, Ppk are dimensionless: a change of origin or unit (mm -> um) keeps them."""
    rng = np.random.default_rng(20261221)
    for _ in range(20):
        x = rng.normal(0.02, 0.01, size=int(rng.integers(25, 200)))
        base = series_stats(x, lower=-0.01, upper=0.05)
        shift, scale = float(rng.normal(0, 10)), float(rng.uniform(0.1, 1000))
        moved = series_stats(x * scale + shift, lower=-0.01 * scale + shift,
                             upper=0.05 * scale + shift)  # fmt: skip
        for name in ("cp", "cpk", "cpu", "cpl", "pp", "ppk"):
            a, b = getattr(base, name).value, getattr(moved, name).value
            assert a is not None and b == pytest.approx(a, rel=1e-9), name
        assert base.cpk.value is not None and base.cp.value is not None
        assert base.cpk.value <= base.cp.value + 1e-12  # Cpk never exceeds Cp


def test_within_and_overall_sigma_agree_on_a_stable_process() -> None:
    """For independent normal values MRbar/d2 and s both estimate sigma (n = 5000: within 5 %)."""
    x = np.random.default_rng(7).normal(1.0, 0.2, size=5000)
    st = series_stats(x, lower=0.0, upper=2.0)
    assert st.sigma_within == pytest.approx(0.2, rel=0.05)
    assert st.s == pytest.approx(0.2, rel=0.05)
    assert st.cp.value == pytest.approx(1 / 0.6, rel=0.06)
    assert len(st.out_of_control) < 0.01 * 5000  # 3-sigma limits: about 0.27 % outside


def test_yield_rows_count_verdicts_per_key() -> None:
    rows = yield_rows(
        [
            ("QC-2", "pass"),
            ("QC-1", "fail"),
            ("QC-1", "pass"),
            ("QC-1", None),
            ("QC-1", "inconclusive"),
        ]
    )
    assert [r.key for r in rows] == ["QC-1", "QC-2"]
    assert rows[0].to_dict() == {"key": "QC-1", "pass": 1, "fail": 1, "inconclusive": 1,
                                 "rejected": 1, "judged": 3, "yield": pytest.approx(1 / 3)}  # fmt: skip
    assert rows[1].yield_ == 1.0
    with pytest.raises(ValueError, match="unknown verdict"):
        yield_rows([("a", "maybe")])


def test_module_examples() -> None:
    assert doctest.testmod(core.spc).failed == 0

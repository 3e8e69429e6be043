"""Statistical process control of measured characteristics: capability and control charts.

Pure and typed (numpy only). The service groups stored characteristic values into series
(one per characteristic name, measurement method and class revision, in time order) and this
module turns each series into its statistics; :func:`yield_rows` counts verdicts.

Formulas (individual values x_1..x_n in time order, limits L and U, either may be absent)
-----------------------------------------------------------------------------------------
* mean x̄ = Σ x_i / n; overall standard deviation s = √(Σ (x_i − x̄)² / (n − 1)).
* moving ranges MR_i = |x_i − x_{i−1}| (i = 2..n), MR̄ = Σ MR_i / (n − 1);
  within (short-term) sigma σ̂ = MR̄ / d2 with d2 = 1.128 (subgroups of two).
* individuals chart: centre x̄, limits x̄ ± 3 σ̂ = x̄ ± 2.660 MR̄;
  moving-range chart: centre MR̄, UCL = D4 MR̄ = 3.267 MR̄, LCL = D3 MR̄ = 0.
* capability (within sigma): Cp = (U − L) / 6σ̂, Cpu = (U − x̄) / 3σ̂, Cpl = (x̄ − L) / 3σ̂,
  Cpk = min(Cpu, Cpl) — with one limit only Cpk is that one-sided index and Cp is absent.
* performance (overall sigma): Pp, Ppu, Ppl, Ppk the same with s in place of σ̂.

References: D. C. Montgomery, *Introduction to Statistical Quality Control*, 7th ed.,
§6.4 (control charts for individual measurements; d2, D3, D4 of Appendix VI) and §8.2–8.3
(process capability ratios, one-sided Cpu/Cpl); ISO 22514-2:2017 (Pp/Ppk from the overall
standard deviation); AIAG SPC manual, 2nd ed. (minimum data for a capability statement).

Minimum n. An index computed from few values says little (the confidence interval of Cpk at
n = 10 spans about ±50 %), so an index is stated only from ``rules.min_n_index`` values
(default 25, the AIAG minimum of 25 subgroups); below it the index is absent and its
``reason`` says so. Control limits need at least one moving range (n ≥ 2) and are flagged
``provisional`` below ``rules.min_n_limits`` values (default 20). A sigma of zero (all values
equal, e.g. quantised) leaves every index absent with that reason. Rule 1 of the Western
Electric rules flags the points outside the control limits.

Examples
--------
>>> st = series_stats([1.0, 2.0, 3.0, 4.0, 5.0], lower=0.0, upper=6.0,
...                   rules=SpcRules(min_n_index=2))
>>> round(st.cp.value, 4), round(st.cpk.value, 4), round(st.pp.value, 4)
(1.128, 1.128, 0.6325)
>>> series_stats([1.0, 2.0], lower=None, upper=6.0).cpk.reason
'n = 2 < 25 values: no index is stated from fewer'
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "D2",
    "D3",
    "D4",
    "DEFAULT_RULES",
    "E2",
    "FORMULAS",
    "ControlLimits",
    "Index",
    "SeriesStats",
    "SpcRules",
    "YieldRow",
    "series_stats",
    "yield_rows",
]

#: d2 of a subgroup of two (moving ranges of consecutive values), Montgomery App. VI
D2 = 1.128
#: D3, D4 of a subgroup of two: moving-range chart limits D3·MR̄ and D4·MR̄
D3 = 0.0
D4 = 3.267
#: 3 / d2: individuals chart limits x̄ ± E2·MR̄
E2 = 2.660

#: The formulas as stated in reports (spc.json ``formulas``, the PDF's method page).
FORMULAS: dict[str, str] = {
    "mean": "mean = sum(x_i) / n",
    "s": "s = sqrt(sum((x_i - mean)^2) / (n - 1))  (overall sigma)",
    "MR": "MR_i = |x_i - x_(i-1)|, MRbar = sum(MR_i) / (n - 1)",
    "sigma_within": "sigma_within = MRbar / d2, d2 = 1.128",
    "I chart": "CL = mean, UCL/LCL = mean +/- 2.660 MRbar (= 3 sigma_within)",
    "MR chart": "CL = MRbar, UCL = 3.267 MRbar, LCL = 0",
    "Cp": "Cp = (USL - LSL) / (6 sigma_within)  (both limits only)",
    "Cpu": "Cpu = (USL - mean) / (3 sigma_within)",
    "Cpl": "Cpl = (mean - LSL) / (3 sigma_within)",
    "Cpk": "Cpk = min(Cpu, Cpl) of the limits that exist",
    "Pp": "Pp = (USL - LSL) / (6 s)",
    "Ppk": "Ppk = min(Ppu, Ppl), Ppu = (USL - mean) / (3 s), Ppl = (mean - LSL) / (3 s)",
    "yield": "yield = pass / (pass + fail + inconclusive); rejected scans have no verdict",
}


@dataclass(frozen=True, slots=True)
class SpcRules:
    """How much data a statement needs.

    min_n_index : count. Values needed before Cp, Cpk, Pp, Ppk (and their one-sided parts)
        are stated (AIAG: at least 25 subgroups).
    min_n_limits : count. Below this many values control limits are ``provisional``
        (Montgomery §6.4: 20–25 values to establish a chart).
    """

    min_n_index: int = 25
    min_n_limits: int = 20

    def __post_init__(self) -> None:
        if self.min_n_index < 2 or self.min_n_limits < 2:
            raise ValueError(
                f"minimum counts must be at least 2, got {self.min_n_index}, {self.min_n_limits}"
            )


DEFAULT_RULES = SpcRules()


@dataclass(frozen=True, slots=True)
class Index:
    """A capability or performance index, or why it is absent (``value`` None)."""

    value: float | None
    reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"value": self.value, "reason": self.reason or None}


@dataclass(frozen=True, slots=True)
class ControlLimits:
    """Centre line and limits of a control chart (LCL None: no lower limit)."""

    center: float
    lcl: float | None
    ucl: float

    def to_dict(self) -> dict[str, Any]:
        return {"center": self.center, "lcl": self.lcl, "ucl": self.ucl}


@dataclass(frozen=True, slots=True)
class SeriesStats:
    """Statistics of one series (module docstring); values are in the series' unit (mm).

    ``out_of_control`` and ``mr_out_of_control`` are 0-based positions of the values (of the
    moving ranges: position i is MR between values i−1 and i) outside the chart limits.
    """

    n: int
    mean: float | None
    s: float | None
    min: float | None
    max: float | None
    mr_bar: float | None
    sigma_within: float | None
    individuals: ControlLimits | None
    moving_range: ControlLimits | None
    provisional: bool
    cp: Index
    cpk: Index
    cpu: Index
    cpl: Index
    pp: Index
    ppk: Index
    ppu: Index
    ppl: Index
    out_of_control: tuple[int, ...] = field(default=())
    mr_out_of_control: tuple[int, ...] = field(default=())

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON (indices as ``{value, reason}``)."""
        return {
            "n": self.n,
            "mean": self.mean,
            "s": self.s,
            "min": self.min,
            "max": self.max,
            "mr_bar": self.mr_bar,
            "sigma_within": self.sigma_within,
            "individuals": None if self.individuals is None else self.individuals.to_dict(),
            "moving_range": None if self.moving_range is None else self.moving_range.to_dict(),
            "provisional": self.provisional,
            **{
                k: getattr(self, k).to_dict()
                for k in ("cp", "cpk", "cpu", "cpl", "pp", "ppk", "ppu", "ppl")
            },
            "out_of_control": list(self.out_of_control),
            "mr_out_of_control": list(self.mr_out_of_control),
        }


def _ratio(num: float, den: float) -> float:
    return float(num / den)


def _indices(
    mean: float,
    sigma: float | None,
    lower: float | None,
    upper: float | None,
    n: int,
    rules: SpcRules,
    what: str,
) -> tuple[Index, Index, Index, Index]:
    """(C, Ck, Cu, Cl) for one sigma (``what`` names it in the reasons)."""
    if n < rules.min_n_index:
        absent = Index(None, f"n = {n} < {rules.min_n_index} values: no index is stated from fewer")
        return absent, absent, absent, absent
    if sigma is None or not math.isfinite(sigma) or sigma <= 0.0:
        absent = Index(None, f"{what} is 0: the values do not vary")
        return absent, absent, absent, absent
    cu = Index(_ratio(upper - mean, 3 * sigma)) if upper is not None else Index(None, "no USL")
    cl = Index(_ratio(mean - lower, 3 * sigma)) if lower is not None else Index(None, "no LSL")
    if upper is not None and lower is not None:
        c = Index(_ratio(upper - lower, 6 * sigma))
    else:
        c = Index(None, "one-sided limit: only the one-sided index is stated")
    sides = [i.value for i in (cu, cl) if i.value is not None]
    ck = Index(min(sides)) if sides else Index(None, "no limits")
    return c, ck, cu, cl


def series_stats(
    values: Sequence[float] | np.ndarray,
    *,
    lower: float | None,
    upper: float | None,
    rules: SpcRules = DEFAULT_RULES,
) -> SeriesStats:
    """Statistics of one series of individual values in time order (module docstring).

    Parameters
    ----------
    values : (n,) float, the measured values (mm) in time order; non-finite values are refused
        (the caller leaves unmeasured characteristics out and counts them).
    lower, upper : float or None, the specification limits (LSL, USL) of the series.
    rules : minimum counts.

    Raises
    ------
    ValueError : a non-finite value, or lower > upper.
    """
    x = np.asarray(values, dtype=np.float64).reshape(-1)
    if not np.all(np.isfinite(x)):
        raise ValueError(f"series values must be finite; {int(np.sum(~np.isfinite(x)))} are not")
    if lower is not None and upper is not None and lower > upper:
        raise ValueError(f"lower limit {lower} above upper limit {upper}")
    n = int(x.size)
    if n == 0:
        no = Index(None, "no values")
        return SeriesStats(0, None, None, None, None, None, None, None, None, True,
                           no, no, no, no, no, no, no, no)  # fmt: skip
    d = x - x[0]  # centred on the first value: equal values give exactly s = 0
    mean = float(x[0] + np.mean(d))
    s = float(np.std(d, ddof=1)) if n >= 2 else None
    mr = np.abs(np.diff(x))
    mr_bar = float(np.mean(mr)) if n >= 2 else None
    sigma_w = None if mr_bar is None else mr_bar / D2
    ind = mrc = None
    ooc: tuple[int, ...] = ()
    mr_ooc: tuple[int, ...] = ()
    if mr_bar is not None:
        lcl, ucl, mr_ucl = mean - E2 * mr_bar, mean + E2 * mr_bar, D4 * mr_bar
        ind = ControlLimits(mean, lcl, ucl)
        mrc = ControlLimits(mr_bar, D3 * mr_bar, mr_ucl)
        if mr_bar > 0.0:
            ooc = tuple(int(i) for i in np.flatnonzero((x < lcl) | (x > ucl)))
            mr_ooc = tuple(int(i) + 1 for i in np.flatnonzero(mr > mr_ucl))
    cp, cpk, cpu, cpl = _indices(mean, sigma_w, lower, upper, n, rules, "sigma_within")
    pp, ppk, ppu, ppl = _indices(mean, s, lower, upper, n, rules, "s")
    return SeriesStats(
        n=n,
        mean=mean,
        s=s,
        min=float(np.min(x)),
        max=float(np.max(x)),
        mr_bar=mr_bar,
        sigma_within=sigma_w,
        individuals=ind,
        moving_range=mrc,
        provisional=n < rules.min_n_limits,
        cp=cp,
        cpk=cpk,
        cpu=cpu,
        cpl=cpl,
        pp=pp,
        ppk=ppk,
        ppu=ppu,
        ppl=ppl,
        out_of_control=ooc,
        mr_out_of_control=mr_ooc,
    )


@dataclass(frozen=True, slots=True)
class YieldRow:
    """Verdict counts of one group (a station, a day); ``yield_`` = pass / judged."""

    key: str
    passed: int
    failed: int
    inconclusive: int
    rejected: int

    @property
    def judged(self) -> int:
        """Inspections with a verdict (rejected scans have none)."""
        return self.passed + self.failed + self.inconclusive

    @property
    def yield_(self) -> float | None:
        """pass / judged, None when nothing was judged."""
        return None if self.judged == 0 else self.passed / self.judged

    def to_dict(self) -> dict[str, Any]:
        return {
            "key": self.key,
            "pass": self.passed,
            "fail": self.failed,
            "inconclusive": self.inconclusive,
            "rejected": self.rejected,
            "judged": self.judged,
            "yield": self.yield_,
        }


def yield_rows(records: Iterable[tuple[str, str | None]]) -> list[YieldRow]:
    """Verdict counts per key, keys sorted; ``records`` are (key, verdict) with verdict
    ``pass``, ``fail``, ``inconclusive`` or None (rejected: no verdict).

    >>> [r.to_dict()["yield"] for r in yield_rows([("A", "pass"), ("A", "fail"), ("B", None)])]
    [0.5, None]
    """
    counts: dict[str, list[int]] = {}
    slot = {"pass": 0, "fail": 1, "inconclusive": 2, None: 3}
    for key, verdict in records:
        if verdict not in slot:
            raise ValueError(f"unknown verdict {verdict!r} (pass, fail, inconclusive or None)")
        counts.setdefault(key, [0, 0, 0, 0])[slot[verdict]] += 1
    return [YieldRow(k, *counts[k]) for k in sorted(counts)]

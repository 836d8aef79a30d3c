"""Censored and unidentified learned values: the statuses of a learned optimum and the one rule that averages them.

Each learned parameter of a learning record (the kernel's ``ls`` or ``sg``,
and the noise ratio ``sn'``) carries a status (:data:`STATUSES`):

- ``interior``: identified, inside the search box;
- ``lower``: on the lower search bound, the objective still improving toward
  it: the parameter is *at most* the bound, a value censored at the bound
  (e.g. the noise ratio on its lower bound: "no noise, interpolate");
- ``upper``: likewise *at least* the upper bound;
- ``unidentified``: the data do not identify it (the white-noise limit,
  where eq 25 no longer depends on the noise ratio; an objective flat along
  the parameter).

The rule (:func:`censored_summary`), the one Table 2, its per-scene version,
Table 3, eq 36 and the SH setting's per-scene medians use:

- an unidentified value is left out of every statistic, and counted;
- a censored value enters at its bound (its recorded value). The lower bound
  lies below and the upper bound above every interior value of the same
  search box, so the censored values keep their ranks: the median is that of
  the true values unless a middle order statistic is censored, i.e. unless at
  least half of the values are censored on one side; then the median is only a bound (``median_bound``: ``at most`` or
  ``at least``; ``undetermined`` when the two middle values are censored on
  opposite sides). The mean with the censored values at their bound is, when
  they lie on one side only, a bound on the mean of the true values in the
  same sense; it is reported as it is, with the counts beside it;
- ``std`` (ddof 1) and the standard error ``std / sqrt(used)`` are over the
  values used (identified and censored).

A search that ends on a bound is an answer ("at most the bound"), not a
failure: dropping it, as one drops a missing value, would bias every mean
away from that bound.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .claims import standard_error

__all__ = ["STATUSES", "UNIDENTIFIED", "CensoredSummary", "censored_summary", "check_status"]

STATUSES = ("interior", "lower", "upper", "unidentified")
UNIDENTIFIED = "unidentified"


@dataclass(frozen=True)
class CensoredSummary:
    """The statistics of :func:`censored_summary` over one set of learned values.

    ``mean``, ``std``, ``se`` and ``median`` over the ``used`` values (the
    ``censored_lower`` and ``censored_upper`` ones at their bound); the
    ``unidentified`` ones are left out; ``median_bound`` is ``""`` when the
    median is a value, else ``at most``, ``at least`` or ``undetermined``.
    """

    mean: float
    std: float
    se: float
    median: float
    median_bound: str
    used: int
    censored_lower: int
    censored_upper: int
    unidentified: int

    def columns(self, prefix: str) -> dict:
        """The fields keyed ``<prefix>_<field>`` (a table's columns for one parameter)."""
        return {f"{prefix}_{k}": v for k, v in asdict(self).items()}


def _median_bound(used: int, lower: int, upper: int) -> str:
    """Whether a middle order statistic of ``used`` sorted values is censored (module docstring)."""
    half = (used + 1) // 2  # censored values on one side from which on the middle one(s) are among them
    low, high = used > 0 and lower >= half, used > 0 and upper >= half
    if low and high:
        return "undetermined"
    return "at most" if low else ("at least" if high else "")


def censored_summary(values, status) -> CensoredSummary:
    """Mean, spread and median of learned ``values`` by their ``status`` (one of :data:`STATUSES` each).

    The rule of the module docstring: unidentified values are left out and
    counted, censored ones (``lower``, ``upper``) enter at their recorded value,
    the bound. A used value that is not finite, or an unknown status, is a
    ``ValueError``.
    """
    v = np.asarray(values, dtype=float).ravel()
    s = np.asarray(status, dtype=object).ravel()
    if v.shape != s.shape:
        raise ValueError(f"{v.size} values but {s.size} statuses")
    bad = sorted(set(s) - set(STATUSES), key=str)
    if bad:
        raise ValueError(f"unknown status(es) {bad}; expected one of {STATUSES}")
    used = v[s != UNIDENTIFIED]
    if not np.isfinite(used).all():
        raise ValueError("a learned value that is not unidentified must be finite")
    lower, upper = int((s == "lower").sum()), int((s == "upper").sum())
    return CensoredSummary(
        mean=float(used.mean()) if used.size else math.nan,
        std=float(used.std(ddof=1)) if used.size > 1 else math.nan,
        se=standard_error(used),
        median=float(np.median(used)) if used.size else math.nan,
        median_bound=_median_bound(used.size, lower, upper),
        used=int(used.size), censored_lower=lower, censored_upper=upper, unidentified=int(v.size - used.size))


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def check_status(rec: dict, where: str) -> None:
    """Check a learning record's ``status`` and ``near_optimal``; a ``ValueError`` naming ``where`` and the field.

    ``status`` must map the record's ``param`` and ``noise_ratio`` to one of
    :data:`STATUSES`; ``near_optimal`` (every criterion's: the MLE's within
    half a nat of eq 25, an RMSE criterion's within its tolerance) must map
    both to ``[lo, hi]`` with ``lo <= value <= hi``
    (the optimum lies in its near-optimal range) and ``near_optimal_points``
    be a positive count.
    """
    keys = {rec["param"]: rec["value"], "noise_ratio": rec["noise_ratio"]}
    status = rec.get("status")
    if not isinstance(status, dict) or set(status) != set(keys):
        raise ValueError(f"{where}: field 'status' must map {rec['param']!r} and 'noise_ratio' to a status")
    bad = sorted({str(v) for v in status.values()} - set(STATUSES))
    if bad or not all(isinstance(v, str) for v in status.values()):
        raise ValueError(f"{where}: field 'status' has unknown status(es) {bad}; expected one of {STATUSES}")
    near = rec.get("near_optimal")
    if not isinstance(near, dict) or set(near) != set(keys):
        raise ValueError(f"{where}: field 'near_optimal' must map {rec['param']!r} and 'noise_ratio' to [lo, hi]")
    for key, value in keys.items():
        pair = near[key]
        if not (isinstance(pair, (list, tuple)) and len(pair) == 2 and all(map(_finite, pair))
                and pair[0] <= value <= pair[1]):
            raise ValueError(f"{where}: field 'near_optimal' of {key!r} must be finite [lo, hi] with "
                             f"lo <= {value!r} <= hi, got {pair!r}")
    points = rec.get("near_optimal_points")
    if isinstance(points, bool) or not isinstance(points, int) or points < 1:
        raise ValueError(f"{where}: field 'near_optimal_points' must be a count >= 1, got {points!r}")

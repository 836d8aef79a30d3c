"""Claims that judge three Section 5.1-5.2 conclusions as the paper states them (beside :mod:`~gpreport.learning_claims`).

- ``eq36.curve.N<N>``, one per N of the study: our eq 36 curve ``f_g(N) =
  exp(a ln N + b)`` (the least-squares fit to the ks Table 2 means of both
  criteria, :func:`~gpreport.learning_tables.fit_power_law`) against the
  paper's at that N, within :data:`~gpreport.learning_claims.TABLE2_RELATIVE`
  of it (relative). The claims ``eq36.a`` and ``eq36.b`` judge the
  coefficients, but ``b`` shifts by ``-mean(ln N)`` (-7.25 over N = 500..4000)
  times any change of ``a``; the curve is what Table 3 uses. Spread: the delta
  method on the fit's covariance (:func:`~gpreport.learning_tables.power_law_covariance`),
  ``se(f) = f sqrt(x^2 var a + 2 x cov(a, b) + var b)`` at ``x = ln N``.
- ``mle_rmse_<relation>.<kernel>.N<N>.<param>``, for each kernel of
  ``reports/paper_values/mle_rmse.csv``: the difference of the Table 2 means
  ``RMSE - MLE`` of the learned hyperparameter at each N, spread
  ``sqrt(se_MLE^2 + se_RMSE^2)`` (as if the two means were independent; they
  share datasets). The tolerance is Table 2's, ``max(25 % of the MLE mean,
  0.02)``. ``agree`` (kgd): reproduced when ``|RMSE - MLE|`` is within it
  (``absolute``, paper 0); ``differ`` (ks): reproduced when ``|RMSE - MLE|``
  exceeds it (``greater``, paper 0).
- ``figure5.ranking_paper_setting.<metric>[.<scene>]``: the Figure 5 ranking
  (:func:`~gpreport.figure5_ranking.ranking_claims`) of reconstructions made
  with the paper's published Table 3 settings (:mod:`gpreport.paper_setting`).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .claims import claim_row, claims_frame
from .figure5_ranking import ranking_claims
from .claims import uncertainty_interval
from .learning_claims import TABLE2_FLOOR, TABLE2_RELATIVE, _floored
from .learning_tables import PAPER_CRITERIA, power_law_covariance

__all__ = ["PAPER_SETTING_RANKING", "eq36_curve_claims", "mle_rmse_claims", "learning_conclusion_claims"]

#: the name prefix of the Figure 5 ranking claims made with the paper's Table 3 settings
PAPER_SETTING_RANKING = "figure5.ranking_paper_setting"
_PAPER_SETTING_NOTE = "reconstructed with the paper's published Table 3 settings (ks: ls = f_g(N) of its eq 36)"


def eq36_curve_claims(t2: pd.DataFrame, eq36: tuple, paper_eq36: tuple) -> list:
    """``eq36.curve.N<N>`` at each N of the ks Table 2 rows: our fitted ``f_g(N)`` against the paper's."""
    ks = t2[(t2["kernel"] == "ks") & t2["criterion"].isin(PAPER_CRITERIA)]
    try:
        cov = power_law_covariance(ks["n"], ks["value_mean"])
    except ValueError:
        cov = np.full((2, 2), np.nan)
    points = int((ks["value_mean"] > 0).sum())
    (a, b), (pa, pb) = eq36, paper_eq36
    rows = []
    for n in sorted(ks["n"].unique()):
        x = math.log(n)
        ours, paper = math.exp(a * x + b), math.exp(pa * x + pb)
        se = ours * math.sqrt(max(float(np.array([x, 1.0]) @ cov @ np.array([x, 1.0])), 0.0))
        note = (f"our fit f_g({int(n)}) = exp({a:.3f} ln N + {b:.3f}) to {points} ks Table 2 means of both criteria, "
                f"against the paper's exp({pa:g} ln N + {pb:g}); spread: the delta method on the fit's covariance "
                f"of (a, b); tolerance {TABLE2_RELATIVE:.0%} of the paper's value (as Table 2)")
        rows.append(claim_row(f"eq36.curve.N{int(n)}", "eq 36", paper, ours, TABLE2_RELATIVE, "relative", note,
                              se, points or np.nan))
    return rows


def _cell(t2: pd.DataFrame, kernel: str, n: int, criterion: str):
    """The Table 2 row of ``(kernel, n, criterion)``, or ``None``."""
    sel = t2[(t2["kernel"] == kernel) & (t2["n"] == n) & (t2["criterion"] == criterion)]
    return sel.iloc[0] if len(sel) else None


def mle_rmse_claims(t2: pd.DataFrame, relations: pd.DataFrame) -> list:
    """``mle_rmse_<relation>.<kernel>.N<N>.<param>``: the MLE and RMSE Table 2 means of each N (module docstring)."""
    rows = []
    for _, rel in relations.iterrows():
        k, agree = rel["kernel"], rel["relation"] == "agree"
        for n in sorted(t2.loc[t2["kernel"] == k, "n"].unique()):
            m, r = _cell(t2, k, n, "mle"), _cell(t2, k, n, "rmse")
            if m is None or r is None:
                continue
            diff = r["value_mean"] - m["value_mean"]
            ok = np.isfinite(diff)
            tol = _floored(m["value_mean"], TABLE2_RELATIVE, TABLE2_FLOOR) if ok else TABLE2_FLOOR
            used = (int(m["value_used"]), int(r["value_used"]))
            se = math.hypot(m["value_se"], r["value_se"])
            low, high = _difference_interval(diff, se, r, m) if ok else (math.nan, math.nan)
            note = (f"RMSE - MLE of the Table 2 means of {rel['param']} at N = {int(n)}: {r['value_mean']:.3g} - "
                    f"{m['value_mean']:.3g} over {used[1]} and {used[0]} datasets; the paper: "
                    f"{'they agree' if agree else 'they differ substantially'}; spread sqrt(se_MLE^2 + se_RMSE^2), "
                    f"the cells' near-optimal intervals folded in; "
                    f"tolerance max({TABLE2_RELATIVE:.0%} of the MLE mean, {TABLE2_FLOOR:g})")
            if not agree:  # |RMSE - MLE| > tolerance: the interval of the absolute difference
                low, high = (min(abs(low), abs(high)) if low * high > 0 else 0.0), max(abs(low), abs(high))
            rows.append(claim_row(f"mle_rmse_{rel['relation']}.{k}.N{int(n)}.{rel['param']}", rel["source"], 0.0,
                                  diff if agree else abs(diff), tol, "absolute" if agree else "greater", note,
                                  se, min(used), low=low, high=high))
    return rows


def _difference_interval(diff, se, rmse_cell, mle_cell) -> tuple:
    """``(low, high)`` of RMSE - MLE: around the difference of the cells' near-optimal intervals,
    ``[rmse lo - mle hi, rmse hi - mle lo]`` (a cell without one: its mean)."""
    (rlo, rhi), (mlo, mhi) = ([c.get(f"value_near_{e}", np.nan) for e in ("lo", "hi")] for c in (rmse_cell, mle_cell))
    if not (np.isfinite(mlo) and np.isfinite(mhi)):
        mlo = mhi = mle_cell["value_mean"]
    near = (rlo - mhi, rhi - mlo) if np.isfinite(rlo) and np.isfinite(rhi) else None
    return uncertainty_interval(diff, se, near)


def learning_conclusion_claims(t2: pd.DataFrame, eq36: tuple, paper_eq36: tuple, relations: pd.DataFrame,
                               paper_setting_rows: pd.DataFrame, paper_ranking: pd.DataFrame, scene: str,
                               n: int) -> pd.DataFrame:
    """The claims of the module docstring as one table.

    ``t2``: our Table 2 (:func:`~gpreport.learning_tables.table2`); ``eq36``
    our fit ``(a, b)`` and ``paper_eq36`` the published one; ``relations``:
    :func:`gpreport.paper_values.mle_rmse`; ``paper_setting_rows``: the
    reconstruction rows made with the paper's Table 3 settings
    (:func:`~gpreport.learning_tables.read_reconstruction_rows`);
    ``paper_ranking``, ``(scene, n)``: as for the Figure 5 ranking claims.
    """
    rows = (eq36_curve_claims(t2, eq36, paper_eq36) + mle_rmse_claims(t2, relations)
            + ranking_claims(paper_setting_rows, paper_ranking, scene, n, name=PAPER_SETTING_RANKING,
                             setting=_PAPER_SETTING_NOTE))
    return claims_frame(rows)

"""Claims of Sections 5.1-5.2: our learning and regression results against the paper's values.

One claim per Table 2 cell the paper gives (:func:`_table2_claims`), per Table
3 value, for eq 36's ``a`` and ``b``, for the stable kgd ``s_g`` (Section 5.1),
and the Figure 5 ranking (:mod:`gpreport.figure5_ranking`). Every row carries
its ``spread`` (standard error) and ``n_cases`` where a standard error is
meaningful, and says in its note how it was taken:

- a Table 2 cell: the standard error of the mean over its used datasets
  (scene x rotation; censored values at their bound, unidentified ones left
  out: :mod:`gpreport.censoring`), ``n_cases`` their number; the note gives
  the counts, the median and the range and standard deviation of the
  per-scene means (the spread over scenes). A cell is judged on its
  near-optimal interval widened by the standard error
  (:func:`~gpreport.claims.uncertainty_interval`): the argmin of a flat RMSE
  carries no information beyond the set of points near it, nor the argmax of
  eq 25 beyond the points within half a nat of it, which the data do not
  tell apart;
- Table 3: the standard error over the values averaged (kgd ``s_g``, every
  noise ratio) -- as if they were independent, which they are not quite (the
  same scenes at every N and criterion); a support chosen by the rule has none;
- eq 36: the least-squares standard errors of ``a`` and ``b``
  (:func:`~gpreport.learning_tables.power_law_standard_errors`);
- the stable ``s_g``: the standard error of the cell farthest from the paper's value.

Table 3, eq 36 and the stable ``s_g`` use the paper's two criteria only
(:data:`~gpreport.learning_tables.PAPER_CRITERIA`). A Table 2 cell of our
variant criterion ``rmse_clamped`` is labelled ``table2.<k>.N<n>.rmse_clamped.<param>``
and judged against the paper's RMSE-criterion value (:data:`VARIANT_CRITERIA`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .claims import claim_row, claims_frame, uncertainty_interval
from .figure5_ranking import ranking_claims
from .learning_tables import PAPER_CRITERIA, median_bound, power_law_standard_errors

__all__ = ["VARIANT_CRITERIA", "learning_claims"]

# Our tolerances (the paper gives none), all absolute in the unit of the value.
# A relative part of 25 %: our scenes and samples are not the paper's, so we ask
# only for agreement to about a quarter. A floor tied to the paper's printed
# precision, so that a small printed value is not judged to its rounding:
# Table 2 prints two decimals (floor 0.02); Table 3 prints one (supports and s_g
# within 0.1, noise ratios at least 0.05).
TABLE2_RELATIVE, TABLE2_FLOOR = 0.25, 0.02
TABLE3_VALUE_TOLERANCE = 0.1
TABLE3_NOISE_RELATIVE, TABLE3_NOISE_FLOOR = 0.25, 0.05
# Eq 36: a within 0.1; b within 0.75, since b shifts by -mean(ln N) = -7.25 (the
# paper's N = 500..4000) times any change of a.
EQ36_TOLERANCE = {"a": 0.1, "b": 0.75}


#: variant criteria of ours -> the paper's criterion whose Table 2 value they are judged against
VARIANT_CRITERIA = {"rmse_clamped": "rmse"}
_VARIANT_NOTE = {"rmse_clamped": "our variant criterion (hyperparameters minimising the RMSE of the luminance "
                                 "clamped at a per-scene quantile), judged against the paper's RMSE-criterion value"}


def _floored(paper: float, relative: float, floor: float) -> float:
    """The absolute tolerance ``max(relative |paper|, floor)``."""
    return max(relative * abs(paper), floor)


#: what a censored median says (:attr:`gpreport.censoring.CensoredSummary.median_bound`)
_MEDIAN_NOTE = {"at most": "an upper bound of the true median: half or more censored at the lower bound",
                "at least": "a lower bound of the true median: half or more censored at the upper bound",
                "undetermined": "no bound: the middle values censored at opposite bounds"}


def _censoring_text(r: pd.Series, col: str, form: str = "%s") -> str:
    """``form`` around e.g. ``"3 censored at the lower bound, entered at it; 2 unidentified, left out"``; '' if none.

    Only the counts above 0 are named.
    """
    low, high, unid = (int(r[f"{col}_{c}"]) for c in ("censored_lower", "censored_upper", "unidentified"))
    parts = [f"{k} censored at the {side} bound, entered at it" for k, side in ((low, "lower"), (high, "upper")) if k]
    parts += [f"{unid} unidentified, left out"] if unid else []
    return form % "; ".join(parts) if parts else ""


def _spread_note(r: pd.Series, col: str) -> str:
    """How a Table 2 mean and its spread were taken, its counts, median, near-optimal interval and per-scene spread."""
    bound = median_bound(r, col)
    text = (f"mean of {int(r[f'{col}_used'])} of {int(r['datasets'])} datasets (spread: their standard error)"
            f"{_censoring_text(r, col, '; %s')}; median {r[f'{col}_median']:.3g}"
            + (f" ({_MEDIAN_NOTE[bound]})" if bound else ""))
    if np.isfinite(r.get(f"{col}_near_lo", np.nan)):
        within = "half a nat of eq 25" if r["criterion"] == "mle" else "the RMSE tolerance"
        text += (f"; near-optimal interval {r[f'{col}_near_lo']:.3g}-{r[f'{col}_near_hi']:.3g} (mean ends of the "
                 f"datasets' ranges within {within}), the verdict's interval around it")
    if r[f"{col}_scenes"] > 1:
        text += (f"; per-scene means {r[f'{col}_scene_min']:.3g}-{r[f'{col}_scene_max']:.3g}, "
                 f"std {r[f'{col}_scene_std']:.2g} over {int(r[f'{col}_scenes'])} scenes")
    return text


def _interval(r: pd.Series, col: str) -> dict:
    """``low``/``high`` of a Table 2 cell: around its near-optimal interval where it has one, else the default."""
    mean, lo, hi = r[f"{col}_mean"], r.get(f"{col}_near_lo", np.nan), r.get(f"{col}_near_hi", np.nan)
    if not (np.isfinite(mean) and np.isfinite(lo) and np.isfinite(hi)):
        return {}
    low, high = uncertainty_interval(mean, r[f"{col}_se"], (lo, hi))
    return {"low": low, "high": high}


def _table2_claims(t2: pd.DataFrame) -> list:
    """One claim per Table 2 cell the paper gives: our censored mean, its standard error, its interval.

    A variant criterion (:data:`VARIANT_CRITERIA`) is judged against the
    paper's value of the criterion it varies.
    """
    paper = t2.set_index(["kernel", "n", "criterion"])
    rows = []
    for _, r in t2.iterrows():
        c = r["criterion"]
        key = (r["kernel"], r["n"], VARIANT_CRITERIA.get(c, c))
        for name, col in ((r["param"], "value"), ("noise_ratio", "noise_ratio")):
            ref = paper[f"paper_{col}"].get(key, np.nan) if f"paper_{col}" in paper else np.nan
            if not np.isfinite(ref):
                continue
            note = "; ".join(x for x in (_VARIANT_NOTE.get(c, ""), _spread_note(r, col),
                                         f"tolerance max({TABLE2_RELATIVE:.0%} of paper, {TABLE2_FLOOR:g})") if x)
            rows.append(claim_row(f"table2.{r['kernel']}.N{int(r['n'])}.{c}.{name}", "Table 2", ref,
                                  r[f"{col}_mean"], _floored(ref, TABLE2_RELATIVE, TABLE2_FLOOR), "absolute",
                                  note, r[f"{col}_se"], r[f"{col}_used"], **_interval(r, col)))
    return rows


_INDEPENDENCE_NOTE = "standard error as if the values were independent (they share scenes across N and criteria)"


def _table3_claims(t3: pd.DataFrame, paper_t3: pd.DataFrame) -> list:
    """Table 3: each kernel's recommended value (where the paper gives one) and noise ratio, with spreads.

    A mean (kgd ``s_g``, every noise ratio) carries the standard error over the
    values averaged (``recommend``'s ``*_se``, ``*_cases``); a chosen support has none.
    """
    rows, ours = [], t3.set_index("kernel")
    for _, r in paper_t3.iterrows():
        k = r["kernel"]
        if k not in ours.index:
            continue
        o = ours.loc[k]
        if np.isfinite(r["value"]):
            chosen = not np.isfinite(o["value_cases"])  # a rule's choice among the scan's candidate supports
            bracket = {"low": o["value_low"], "high": o["value_high"]} if chosen and np.isfinite(
                o.get("value_low", np.nan)) else {}
            spread_note = (f"mean of {int(o['value_cases'])} learned values{_censoring_text(o, 'value', ' (%s)')}; "
                           f"{_INDEPENDENCE_NOTE}" if not chosen else
                           "a rule's choice among candidates: no standard error; interval: from the candidate "
                           f"below the choice ({o.get('value_low', np.nan):.3g}) to the choice")
            rows.append(claim_row(f"table3.{k}.{r['param']}", "Table 3", r["value"], o["value"],
                                  TABLE3_VALUE_TOLERANCE, "absolute", f"{o['rule']}; {spread_note}",
                                  o["value_se"], o["value_cases"], **bracket))
        tol = _floored(r["noise_ratio"], TABLE3_NOISE_RELATIVE, TABLE3_NOISE_FLOOR)
        rows.append(claim_row(f"table3.{k}.noise_ratio", "Table 3", r["noise_ratio"], o["noise_ratio"],
                              tol, "absolute", f"mean of {int(o['noise_ratio_cases'])} noise ratios"
                              f"{_censoring_text(o, 'noise_ratio', ' (%s)')}; {_INDEPENDENCE_NOTE}; tolerance max({TABLE3_NOISE_RELATIVE:.0%} of paper, "
                              f"{TABLE3_NOISE_FLOOR:g})", o["noise_ratio_se"], o["noise_ratio_cases"]))
    return rows


def _eq36_claims(eq36: tuple, paper_eq36: tuple, t2: pd.DataFrame) -> list:
    """Eq 36 ``a``, ``b`` with the least-squares standard errors of the fit to the ks Table 2 means."""
    ks = t2[(t2["kernel"] == "ks") & t2["criterion"].isin(PAPER_CRITERIA)]
    try:
        se = power_law_standard_errors(ks["n"], ks["value_mean"])
    except ValueError:
        se = (np.nan, np.nan)
    points = int((ks["value_mean"] > 0).sum())
    fit = (f"least squares ln ls = a ln N + b, {points} Table 2 ks means of both criteria (censored values at "
           f"their bound, unidentified ones left out); spread: "
           f"the fit's standard error from the residual scatter")
    notes = {"a": fit, "b": fit + "; b shifts by -7.25 x any change of a"}
    return [claim_row(f"eq36.{c}", "eq 36", paper, ours, EQ36_TOLERANCE[c], "absolute", notes[c], s, points or np.nan)
            for c, paper, ours, s in zip("ab", paper_eq36, eq36, se)]


def _stability_claim(t2: pd.DataFrame, stable: pd.Series) -> list:
    """Section 5.1: the Table 2 cell of ``stable.kernel`` (paper's criteria) farthest from ``stable.value``."""
    cells = t2[(t2["kernel"] == stable["kernel"]) & t2["criterion"].isin(PAPER_CRITERIA)]
    if not (len(cells) and cells["value_mean"].notna().any()):
        return []
    worst = cells.loc[(cells["value_mean"] - stable["value"]).abs().idxmax()]
    used = int(worst["value_used"])
    return [claim_row(f"{stable['param']}_near_{stable['value']:g}", stable["source"], stable["value"],
                      worst["value_mean"], stable["plus_minus"], "absolute",
                      f"{stable['kernel']} cell farthest from {stable['value']:g} (N = {int(worst['n'])}, "
                      f"{worst['criterion']}); cells span {cells['value_mean'].min():.3f}-"
                      f"{cells['value_mean'].max():.3f}; spread: that cell's standard error over its {used} "
                      f"used datasets; tolerance: the paper's ± {stable['plus_minus']:g}",
                      worst["value_se"], used, **_interval(worst, "value"))]


def learning_claims(t2: pd.DataFrame, t3: pd.DataFrame, eq36: tuple, recon_rows: pd.DataFrame, scene: str, n: int,
                    *, paper_table3: pd.DataFrame, paper_eq36: tuple, paper_stability: pd.Series,
                    paper_ranking: pd.DataFrame) -> pd.DataFrame:
    """Claims of Sections 5.1-5.2: Table 2 cells, Table 3, eq 36, the stable ``s_g``, the Figure 5 ranking.

    Ours: ``t2`` (:func:`~gpreport.learning_tables.table2`, with the paper's
    Table 2 merged in), ``t3`` (:func:`~gpreport.learning_tables.recommend`),
    our eq 36 fit ``(a, b)``, ``recon_rows`` (the raw reconstruction rows, one
    per kernel, N, scene and rotation:
    :func:`~gpreport.learning_tables.read_reconstruction_rows`) and the Figure
    5 case ``(scene, n)``. The paper's: the readers of
    :mod:`gpreport.paper_values` (``table3``, ``eq36``, ``sg_stability``,
    ``figure5``). Tolerances: the constants above; the ranking rule:
    :mod:`gpreport.figure5_ranking`.
    """
    rows = (_table2_claims(t2) + _table3_claims(t3, paper_table3) + _eq36_claims(eq36, paper_eq36, t2)
            + _stability_claim(t2, paper_stability) + ranking_claims(recon_rows, paper_ranking, scene, n))
    return claims_frame(rows)

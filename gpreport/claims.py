"""The claims manifest: the paper's numbers and statements next to ours.

A claims table has one row per claim with columns
``claim, source, paper, reproduced, spread, n_cases, tolerance, comparison,
verdict, note``, every row built by :func:`claim_row`. ``paper`` is the
published value (read from ``reports/paper_values``; a qualitative statement
is encoded as a number, e.g. a fraction that should be 1), ``reproduced`` ours
at full precision (rounded only for display, by :func:`claims_markdown`),
``spread`` its standard error (NaN where it has none, e.g. a spectral slope of
a closed-form spectrum), ``n_cases`` the number of independent cases
(datasets, rotations, scenes) behind it, ``tolerance`` a non-negative number
whose meaning the ``comparison`` column gives:

- ``absolute``: reproduced when ``|ours - paper| <= tolerance``;
- ``relative``: reproduced when ``|ours - paper| <= tolerance * |paper|``;

  a value exactly one tolerance away counts as within it whatever the float
  rounding of the difference (``0.4 - 0.3`` is ``0.10000000000000003``): the
  bound carries a slack of :data:`BOUND_RTOL` of the numbers compared, so a
  grid value such as a Table 3 support of 0.5 against the paper's 0.4 +- 0.1
  is judged by the rule, not by the last bit;
- ``greater``:  reproduced when ``ours > paper + tolerance`` (a claim that ours
  exceeds a bound, e.g. a speed-up above 1).

The verdict is ``reproduced`` or ``differs``, or ``not evaluated`` when we have
no value (NaN), or ``tie`` for an ordering claim whose every case is a tie.

Ordering claims ("a < b") are judged case by case with a paired comparison
over rotations (:func:`paired_order`): each case (a scene, an N, an L ...)
``holds``, is ``reversed`` or is a ``tie`` when the mean paired difference is
not significantly different from zero at level :data:`TIE_LEVEL` (two-sided
paired t test) or is smaller than :data:`TIE_MARGIN` of the compared values
(a difference of no practical size, e.g. every kernel's RMSE being one unhit
sun). :func:`ordering_claim_row` turns the cases into a row whose ``reproduced``
is the fraction of the decided (non-tie) cases that hold; it is a ``tie``
when no case is decided. A tie counts as neither reproduced nor differs.

Each stage writes a fragment; :func:`read_claims` checks and joins them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import stats

__all__ = [
    "CLAIM_COLUMNS",
    "COMPARISONS",
    "OUTCOMES",
    "BOUND_RTOL",
    "TIE_LEVEL",
    "TIE_MARGIN",
    "VERDICTS",
    "PairedComparison",
    "claim_row",
    "claims_frame",
    "claims_markdown",
    "near_bound",
    "ordering_claim_row",
    "outcome_counts_text",
    "paired_order",
    "read_claims",
    "standard_error",
    "tolerance_text",
    "verdict",
]

CLAIM_COLUMNS = ["claim", "source", "paper", "reproduced", "spread", "n_cases", "tolerance", "comparison",
                 "verdict"]
COMPARISONS = ("absolute", "relative", "greater")
VERDICTS = ("reproduced", "differs", "tie", "not evaluated")
OUTCOMES = ("holds", "reversed", "tie")  # of one case of an ordering claim
TIE_LEVEL = 0.05  # two-sided level of the paired t test of an ordering case
TIE_MARGIN = 0.01  # a mean paired difference below this fraction of the compared values is a tie
BOUND_RTOL = 1e-12  # slack of the |ours - paper| <= bound test, relative to the numbers compared (rounding only)
DISPLAY_DIGITS = 4  # significant digits of paper and reproduced values in the Markdown manifest


def _missing(x) -> bool:
    return x is None or bool(pd.isna(x))


def _check(paper, tolerance, comparison) -> None:
    if comparison not in COMPARISONS:
        raise ValueError(f"comparison must be one of {COMPARISONS}, got {comparison!r}")
    if _missing(tolerance) or not math.isfinite(tolerance) or tolerance < 0:
        raise ValueError(f"tolerance must be a finite number >= 0, got {tolerance!r}")
    if _missing(paper) or not math.isfinite(paper):
        raise ValueError(f"paper must be a finite number, got {paper!r}")


def _bound(paper: float, tolerance: float, comparison: str) -> float:
    """The largest ``|ours - paper|`` an ``absolute`` or ``relative`` claim allows (before rounding slack)."""
    return tolerance * abs(paper) if comparison == "relative" else tolerance


def verdict(paper: float, reproduced: float, tolerance: float, comparison: str) -> str:
    """``reproduced``/``differs`` by the ``comparison`` rule of the module docstring; NaN ours: ``not evaluated``."""
    _check(paper, tolerance, comparison)
    if _missing(reproduced):
        return "not evaluated"
    if comparison == "greater":
        ok = reproduced > paper + tolerance
    else:
        bound = _bound(paper, tolerance, comparison)
        slack = BOUND_RTOL * max(abs(paper), abs(reproduced), bound)
        ok = math.isfinite(reproduced) and abs(reproduced - paper) <= bound + slack
    return "reproduced" if ok else "differs"


def claim_row(claim: str, source: str, paper: float, reproduced, tolerance: float, comparison: str,
              note: str = "", spread=math.nan, n_cases=math.nan) -> dict:
    """One claims row; ``reproduced`` is kept at full precision (``None``/NaN: not evaluated).

    ``spread`` is the standard error of ``reproduced`` and ``n_cases`` the
    number of independent cases behind it (NaN when not applicable).
    """
    ours = math.nan if _missing(reproduced) else float(reproduced)
    paper, tolerance = float(paper), float(tolerance)
    spread = math.nan if _missing(spread) else float(spread)
    if not (math.isnan(spread) or spread >= 0):
        raise ValueError(f"spread must be >= 0 or NaN, got {spread!r}")
    n_cases = math.nan if _missing(n_cases) else int(n_cases)
    return {"claim": claim, "source": source, "paper": paper, "reproduced": ours, "spread": spread,
            "n_cases": n_cases, "tolerance": tolerance, "comparison": comparison,
            "verdict": verdict(paper, ours, tolerance, comparison), "note": note}


def standard_error(values) -> float:
    """Standard error of the mean of ``values`` (finite ones), ``s / sqrt(n)``; NaN for fewer than 2."""
    x = np.asarray(values, dtype=float).ravel()
    x = x[np.isfinite(x)]
    return float(np.std(x, ddof=1) / np.sqrt(x.size)) if x.size >= 2 else math.nan


@dataclass(frozen=True)
class PairedComparison:
    """One case of an ordering claim ``a < b``: the outcome and the paired statistics behind it.

    ``mean_difference`` is the mean of ``b - a`` (positive when the claim
    holds), ``standard_error`` its standard error, ``n`` the number of pairs.
    """

    outcome: str
    mean_difference: float
    standard_error: float
    n: int


def paired_order(a, b, level: float = TIE_LEVEL, margin: float = TIE_MARGIN) -> PairedComparison:
    """Judge ``a < b`` from paired values (e.g. two methods' errors on the same rotations).

    With ``d = b - a`` over the ``n`` pairs, the case is a ``tie`` when
    ``|mean d| <= t_{1-level/2, n-1} s_d / sqrt(n)`` (not significant in a
    two-sided paired t test) or ``|mean d| <= margin * mean(|a| + |b|) / 2``
    (no difference of practical size); otherwise it ``holds`` (``mean d > 0``)
    or is ``reversed``. A single pair cannot be tested and is judged by the
    margin alone. Pairs with a non-finite member are a ``ValueError``.
    """
    a, b = np.asarray(a, dtype=float).ravel(), np.asarray(b, dtype=float).ravel()
    if a.shape != b.shape or a.size == 0:
        raise ValueError(f"a and b must be non-empty and paired, got sizes {a.size} and {b.size}")
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise ValueError("paired values must be finite")
    if not (0 < level < 1) or margin < 0:
        raise ValueError(f"need 0 < level < 1 and margin >= 0, got level={level!r}, margin={margin!r}")
    d = b - a
    mean, n = float(d.mean()), d.size
    se = float(d.std(ddof=1) / np.sqrt(n)) if n >= 2 else math.nan
    small = abs(mean) <= margin * 0.5 * float(np.mean(np.abs(a) + np.abs(b)))
    insignificant = n >= 2 and abs(mean) <= stats.t.ppf(1 - level / 2, n - 1) * se
    outcome = "tie" if (small or insignificant or mean == 0) else ("holds" if mean > 0 else "reversed")
    return PairedComparison(outcome, mean, se, n)


def outcome_counts_text(outcomes) -> str:
    """``'holds 5, reversed 1, tie 2'`` for a list of case outcomes."""
    outcomes = list(outcomes)
    return ", ".join(f"{o} {outcomes.count(o)}" for o in OUTCOMES)


def ordering_claim_row(claim: str, source: str, outcomes, note: str = "", paper: float = 1.0,
                       tolerance: float = 0.0) -> dict:
    """A row for an ordering claim from its cases' outcomes (each one of :data:`OUTCOMES`).

    ``reproduced`` is the fraction of decided (non-tie) cases that hold,
    ``spread`` its binomial standard error, ``n_cases`` the number of cases;
    the verdict is ``tie`` when every case is a tie and ``not evaluated``
    when there is no case. The note is prefixed with the outcome counts.
    """
    outcomes = list(outcomes)
    bad = sorted(set(outcomes) - set(OUTCOMES))
    if bad:
        raise ValueError(f"unknown outcome(s) {bad}; expected one of {OUTCOMES}")
    decided = [o for o in outcomes if o != "tie"]
    frac = decided.count("holds") / len(decided) if decided else math.nan
    se = math.sqrt(frac * (1 - frac) / len(decided)) if decided else math.nan
    text = outcome_counts_text(outcomes) + (f"; {note}" if note else "")
    row = claim_row(claim, source, paper, frac, tolerance, "absolute", text, se, len(outcomes))
    if outcomes and not decided:
        row["verdict"] = "tie"
    return row


def claims_frame(rows) -> pd.DataFrame:
    """Rows of :func:`claim_row` as a claims table (with every column even when there is no row)."""
    return pd.DataFrame(list(rows), columns=CLAIM_COLUMNS + ["note"])


def read_claims(paths) -> pd.DataFrame:
    """Concatenate claim fragments, checking each; a bad fragment is a ``ValueError`` naming the file.

    Checked: every column of :data:`CLAIM_COLUMNS`, a numeric non-negative
    tolerance and spread (or an empty spread), a known comparison and a known verdict.
    """
    frames = []
    for path in paths:
        df = pd.read_csv(path)
        missing = [c for c in CLAIM_COLUMNS if c not in df.columns]
        if missing:
            raise ValueError(f"{path}: claims fragment lacks column(s) {missing}")
        tol = pd.to_numeric(df["tolerance"], errors="coerce")
        if (tol.isna() | (tol < 0)).any():
            bad = df.loc[tol.isna() | (tol < 0), "tolerance"].iloc[0]
            raise ValueError(f"{path}: tolerance must be a number >= 0, got {bad!r}")
        spread = pd.to_numeric(df["spread"], errors="coerce")
        if (spread < 0).any() or (spread.isna() & df["spread"].notna()).any():
            raise ValueError(f"{path}: spread must be a number >= 0 or empty")
        for col, known in (("comparison", COMPARISONS), ("verdict", VERDICTS)):
            bad = sorted(set(df[col].astype(str)) - set(known))
            if bad:
                raise ValueError(f"{path}: unknown {col}(s) {bad}; expected one of {known}")
        frames.append(df)
    if not frames:
        return claims_frame([])
    return pd.concat(frames, ignore_index=True)


def _number(x) -> str:
    return "" if pd.isna(x) else f"{x:.{DISPLAY_DIGITS}g}"


def tolerance_text(tolerance: float, comparison: str) -> str:
    """A claim's pass rule in short: ``± 0.1`` (absolute), ``± 25 %`` (relative) or ``> paper``."""
    if comparison == "greater":
        return "> paper" + (f" + {_number(tolerance)}" if tolerance else "")
    if comparison == "relative":
        return f"± {_number(100 * tolerance)} %"
    if comparison == "absolute":
        return f"± {_number(tolerance)}"
    raise ValueError(f"comparison must be one of {COMPARISONS}, got {comparison!r}")


def near_bound(claims: pd.DataFrame) -> pd.Series:
    """True where a decided verdict lies within one ``spread`` (standard error) of its tolerance bound.

    For an ``absolute`` or ``relative`` claim judged ``reproduced`` or
    ``differs`` with a finite spread: ``| |ours - paper| - bound | < spread``.
    A shift of ``reproduced`` smaller than its own standard error would turn
    such a verdict, so it is not settled by the data (another set of rotations,
    or rounding on another machine where a search ends on a bound, can move
    it); the Markdown manifest marks it.
    """
    if not len(claims):
        return pd.Series([], dtype=bool)
    paper, ours = claims["paper"].astype(float), claims["reproduced"].astype(float)
    spread = pd.to_numeric(claims["spread"], errors="coerce")
    bound = [_bound(p, float(t), c) for p, t, c in zip(paper, claims["tolerance"], claims["comparison"])]
    near = ((ours - paper).abs() - bound).abs() < spread
    decided = claims["verdict"].isin(["reproduced", "differs"]) & claims["comparison"].isin(["absolute", "relative"])
    return (near & decided & spread.notna()).astype(bool)


def claims_markdown(claims: pd.DataFrame) -> str:
    """The manifest as Markdown: a verdict count, then one row per claim (values to 4 significant digits).

    ``spread`` is the standard error of ``reproduced`` and ``n`` its number of cases. A verdict
    within one spread of its bound (:func:`near_bound`) is marked ``(within 1 SE of the bound)``
    and counted under the summary line.
    """
    counts = claims["verdict"].value_counts().to_dict() if len(claims) else {}
    head = ", ".join(f"{counts.get(v, 0)} {v}" for v in VERDICTS)
    near = near_bound(claims)
    close = claims.loc[near, "verdict"].value_counts().to_dict() if len(claims) else {}
    cols = ["claim", "source", "paper", "reproduced", "spread", "n", "tolerance", "verdict", "note"]
    lines = ["# Claims of Marques et al. 2022 checked by this reproduction", "", f"{len(claims)} claims: {head}.", "",
             f"{int(near.sum())} of the decided verdicts ({close.get('reproduced', 0)} reproduced, "
             f"{close.get('differs', 0)} differs) lie within one standard error (spread) of their tolerance "
             "bound, marked below: a shift of the reproduced value smaller than its own spread would turn "
             "them, so the data do not settle them.", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for (_, row), close_call in zip(claims.iterrows(), near):
        n = "" if pd.isna(row["n_cases"]) else str(int(row["n_cases"]))
        cells = [str(row["claim"]), str(row["source"]), _number(row["paper"]), _number(row["reproduced"]),
                 _number(row["spread"]), n, tolerance_text(float(row["tolerance"]), row["comparison"]),
                 str(row["verdict"]) + (" (within 1 SE of the bound)" if close_call else ""),
                 "" if pd.isna(row.get("note")) else str(row["note"])]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"

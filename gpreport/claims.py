"""The claims manifest: the paper's numbers and statements next to ours.

A claims table has one row per claim with columns
``claim, source, paper, reproduced, tolerance, comparison, verdict, note``,
every row built by :func:`claim_row`. ``paper`` is the published value (read
from ``reports/paper_values``; a qualitative statement is encoded as a number,
e.g. a fraction that should be 1), ``reproduced`` ours at full precision
(rounded only for display, by :func:`claims_markdown`), ``tolerance`` a
non-negative number whose meaning the ``comparison`` column gives:

- ``absolute``: reproduced when ``|ours - paper| <= tolerance``;
- ``relative``: reproduced when ``|ours - paper| <= tolerance * |paper|``;
- ``greater``:  reproduced when ``ours > paper + tolerance`` (a claim that ours
  exceeds a bound, e.g. a speed-up above 1).

The verdict is ``reproduced`` or ``differs``, or ``not evaluated`` when we have
no value (NaN). Each stage writes a fragment; :func:`read_claims` checks and
joins them.
"""

from __future__ import annotations

import math

import pandas as pd

__all__ = ["CLAIM_COLUMNS", "COMPARISONS", "VERDICTS", "verdict", "claim_row", "claims_frame", "read_claims",
           "tolerance_text", "claims_markdown"]

CLAIM_COLUMNS = ["claim", "source", "paper", "reproduced", "tolerance", "comparison", "verdict"]
COMPARISONS = ("absolute", "relative", "greater")
VERDICTS = ("reproduced", "differs", "not evaluated")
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


def verdict(paper: float, reproduced: float, tolerance: float, comparison: str) -> str:
    """``reproduced``/``differs`` by the ``comparison`` rule of the module docstring; NaN ours: ``not evaluated``."""
    _check(paper, tolerance, comparison)
    if _missing(reproduced):
        return "not evaluated"
    if comparison == "greater":
        ok = reproduced > paper + tolerance
    else:
        bound = tolerance * abs(paper) if comparison == "relative" else tolerance
        ok = abs(reproduced - paper) <= bound
    return "reproduced" if ok else "differs"


def claim_row(claim: str, source: str, paper: float, reproduced, tolerance: float, comparison: str,
              note: str = "") -> dict:
    """One claims row; ``reproduced`` is kept at full precision (``None``/NaN: not evaluated)."""
    ours = math.nan if _missing(reproduced) else float(reproduced)
    paper, tolerance = float(paper), float(tolerance)
    return {"claim": claim, "source": source, "paper": paper, "reproduced": ours, "tolerance": tolerance,
            "comparison": comparison, "verdict": verdict(paper, ours, tolerance, comparison), "note": note}


def claims_frame(rows) -> pd.DataFrame:
    """Rows of :func:`claim_row` as a claims table (with every column even when there is no row)."""
    return pd.DataFrame(list(rows), columns=CLAIM_COLUMNS + ["note"])


def read_claims(paths) -> pd.DataFrame:
    """Concatenate claim fragments, checking each; a bad fragment is a ``ValueError`` naming the file.

    Checked: every column of :data:`CLAIM_COLUMNS`, a numeric non-negative
    tolerance, a known comparison and a known verdict.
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


def claims_markdown(claims: pd.DataFrame) -> str:
    """The manifest as Markdown: a verdict count, then one row per claim (values to 4 significant digits)."""
    counts = claims["verdict"].value_counts().to_dict() if len(claims) else {}
    head = ", ".join(f"{counts.get(v, 0)} {v}" for v in VERDICTS)
    cols = ["claim", "source", "paper", "reproduced", "tolerance", "verdict", "note"]
    lines = ["# Claims of Marques et al. 2022 checked by this reproduction", "", f"{len(claims)} claims: {head}.", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in claims.iterrows():
        cells = [str(row["claim"]), str(row["source"]), _number(row["paper"]), _number(row["reproduced"]),
                 tolerance_text(float(row["tolerance"]), row["comparison"]), str(row["verdict"]),
                 "" if pd.isna(row.get("note")) else str(row["note"])]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"

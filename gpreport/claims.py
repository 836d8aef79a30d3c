"""The claims manifest: the paper's numbers and statements next to ours.

A claims table has one row per claim with columns
``claim, source, paper, reproduced, tolerance, verdict`` (and an optional
``note``). Each stage writes a fragment; :func:`read_claims` checks and joins
them, :func:`claims_markdown` renders the manifest.
"""

from __future__ import annotations

import pandas as pd

__all__ = ["CLAIM_COLUMNS", "VERDICTS", "verdict", "read_claims", "claims_markdown"]

CLAIM_COLUMNS = ["claim", "source", "paper", "reproduced", "tolerance", "verdict"]
VERDICTS = ("reproduced", "differs", "not evaluated")


def verdict(paper: float, reproduced: float, tolerance: float, relative: bool = True) -> str:
    """``reproduced`` when ``|ours - paper| <= tolerance`` (relative to ``|paper|`` if asked).

    A missing (NaN/None) reproduced value gives ``not evaluated``.
    """
    if reproduced is None or pd.isna(reproduced):
        return "not evaluated"
    bound = tolerance * abs(paper) if relative else tolerance
    return "reproduced" if abs(reproduced - paper) <= bound else "differs"


def read_claims(paths) -> pd.DataFrame:
    """Concatenate claim fragments; a missing column or unknown verdict is an error naming the file."""
    frames = []
    for path in paths:
        df = pd.read_csv(path)
        missing = [c for c in CLAIM_COLUMNS if c not in df.columns]
        if missing:
            raise ValueError(f"{path}: claims fragment lacks column(s) {missing}")
        bad = sorted(set(df["verdict"]) - set(VERDICTS))
        if bad:
            raise ValueError(f"{path}: unknown verdict(s) {bad}; expected one of {VERDICTS}")
        frames.append(df)
    if not frames:
        return pd.DataFrame(columns=CLAIM_COLUMNS + ["note"])
    return pd.concat(frames, ignore_index=True)


def claims_markdown(claims: pd.DataFrame) -> str:
    """The manifest as Markdown: a verdict count, then one table row per claim."""
    counts = claims["verdict"].value_counts().to_dict() if len(claims) else {}
    head = ", ".join(f"{counts.get(v, 0)} {v}" for v in VERDICTS)
    lines = ["# Claims of Marques et al. 2022 checked by this reproduction", "", f"{len(claims)} claims: {head}.", ""]
    cols = [c for c in CLAIM_COLUMNS + ["note"] if c in claims.columns]
    lines.append("| " + " | ".join(cols) + " |")
    lines.append("|" + "---|" * len(cols))
    for _, row in claims.iterrows():
        cells = ["" if pd.isna(row[c]) else str(row[c]) for c in cols]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"

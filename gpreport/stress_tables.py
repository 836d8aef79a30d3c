"""Tables of the numerical stress study (gpstudy.stress): the bar, the fallbacks, the digits lost.

Input: the sweep's records (``reports/stress.csv``, one row per case). Output:

- :func:`summary`: per kernel, cases, failures of the bar, jittered cases,
  worst digits lost and largest condition estimate;
- :func:`heatmap_grid`: kernel x hyperparameter x noise ratio, the largest
  digits lost over the point sets, n, scales and dtypes of the cell (the
  heat map of :mod:`gpreport.stress_plots`);
- :func:`worst_cases`: the cases that lose the most digits;
- :func:`stress_markdown`: all three and the fallbacks as one markdown page.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gpstudy.stress import bar_failures

__all__ = ["read_stress", "summary", "heatmap_grid", "worst_cases", "fallbacks", "stress_markdown"]

CASE_COLUMNS = ["kernel", "value", "noise_ratio", "point_set", "n", "value_scale", "dtype", "reference"]
_REQUIRED = CASE_COLUMNS + ["status", "relative_jitter", "attempts", "cond", "digits_lost", "predicted_digits"]


def read_stress(path) -> pd.DataFrame:
    """The sweep's CSV; ``ValueError`` naming the file and the missing columns."""
    df = pd.read_csv(path, keep_default_na=False, na_values=["nan", "NaN", ""])
    missing = [c for c in _REQUIRED if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: missing stress columns {missing}")
    df["message"] = df["message"].fillna("") if "message" in df else ""
    return df


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per kernel: cases, bar failures, jittered cases, worst digits lost, largest cond."""
    rows = []
    for kernel, g in df.groupby("kernel", sort=False):
        rows.append({"kernel": kernel, "cases": len(g), "failures": len(bar_failures(g.to_dict("records"))),
                     "jittered": int((g["relative_jitter"] > 0).sum()),
                     "largest_jitter": float(g["relative_jitter"].max()),
                     "worst_digits_lost": float(g["digits_lost"].max()), "largest_cond": float(g["cond"].max())})
    return pd.DataFrame(rows)


def heatmap_grid(df: pd.DataFrame) -> pd.DataFrame:
    """Largest ``digits_lost`` (and ``predicted_digits``, jittered count) per kernel, value, noise ratio."""
    g = df.groupby(["kernel", "value", "noise_ratio"], sort=True)
    return g.agg(digits_lost=("digits_lost", "max"), predicted_digits=("predicted_digits", "max"),
                 jittered=("relative_jitter", lambda j: int((j > 0).sum())), cases=("status", "size")).reset_index()


def worst_cases(df: pd.DataFrame, count: int = 15) -> pd.DataFrame:
    cols = CASE_COLUMNS + ["relative_jitter", "cond", "predicted_digits", "digits_mean", "digits_loglik",
                           "digits_coefficients", "err_loglik_nats", "reference_bound"]
    return df.sort_values("digits_lost", ascending=False).head(count)[cols]


def fallbacks(df: pd.DataFrame) -> pd.DataFrame:
    """Jittered cases per kernel, point set, noise ratio and relative jitter.

    ``posed_not_pd`` counts those whose posed ``Q'`` is not positive definite
    even in extended precision (the jitter is needed, not a float64 artefact).
    """
    j = df[df["relative_jitter"] > 0]
    g = j.groupby(["kernel", "point_set", "noise_ratio", "relative_jitter"])
    return g.agg(cases=("status", "size"),
                 posed_not_pd=("posed_positive_definite", lambda p: int((p == 0).sum())),
                 worst_digits_lost=("digits_lost", "max")).reset_index()


def _fmt(x) -> str:
    if isinstance(x, (float, np.floating)):
        return "" if np.isnan(x) else f"{x:.3g}"
    return str(x)


def _table(df: pd.DataFrame) -> str:
    head = "| " + " | ".join(df.columns) + " |\n|" + "---|" * len(df.columns) + "\n"
    return head + "".join("| " + " | ".join(_fmt(v) for v in row) + " |\n" for row in df.itertuples(index=False))


def stress_markdown(df: pd.DataFrame) -> str:
    """The report section: the bar, the summary, the fallbacks, the worst cases, the per-cell digits lost."""
    failures = bar_failures(df.to_dict("records"))
    eps_digits = -np.log10(np.finfo(np.float64).eps)
    text = [
        "# Numerical stress study",
        "",
        f"{len(df)} cases; {len(failures)} fail the bar (NaN/Inf output, exception, unrecorded fallback); "
        f"{int((df['relative_jitter'] > 0).sum())} needed jitter (all recorded); "
        f"worst digits lost {df['digits_lost'].max():.1f} of {eps_digits:.1f}.",
        "",
        "Digits lost = log10(relative error / eps) of the posterior mean (eq 13), eq 25 and the SH coefficients "
        "(eq 35) against an extended-precision (longdouble) solve at small n, an independent L D L^T solve at "
        "large n, of the matrix gpcore factorised (Q' + jitter I); predicted = log10(cond), the first-order bound. "
        "`reference_bound` = cond x eps of the reference: where it is near the error, the reference limits it.",
        "",
        "## Per kernel", "", _table(summary(df)), "",
    ]
    if failures:
        text += ["## Failures of the bar", ""] + [f"- {f}" for f in failures] + [""]
    text += ["## Fallbacks (jitter used)", "",
             "`posed_not_pd`: cases whose posed Q' is not positive definite even in extended precision "
             "(small n only; at large n the posed matrix is not solved).", "", _table(fallbacks(df)), "",
             "## Worst cases", "", _table(worst_cases(df)), "",
             "## Digits lost per kernel, hyperparameter and noise ratio (largest over the other axes)", "",
             _table(heatmap_grid(df))]
    return "\n".join(text)

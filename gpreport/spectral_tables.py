"""Figure 3 (Section 4.1): the kernels' Legendre coefficients, their slopes and the slope claims.

The paper reads off Figure 3 the asymptotic slope ``beta`` of ``a_l ~ l^-beta``
(:func:`gpcore.spectral.asymptotic_slope`) of each kernel; its values come
from ``reports/paper_values/figure3.csv`` (:func:`gpreport.paper_values.figure3`):
a number, ``inf`` for an unbounded rate of decay, or ``beta_per_sg * s_g``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from gpcore import spectral  # noqa: E402
from gpcore.kernels import Kernel  # noqa: E402

from .claims import claim_row, claims_frame  # noqa: E402

__all__ = ["SLOPE_TOLERANCE", "measured_slope", "paper_slope", "figure3_table", "figure3_claims", "figure3_figure"]

# Our tolerances on |beta_ours - beta_paper|, by how the paper states the slope.
# "exact" (kgd: a straight line of slope 2 s_g): only the least-squares fit over
# a finite degree range separates ours from the paper's. "asymptotic" (kp0, kp1):
# the limit is only approached as l grows, so at the degrees we fit the local
# slope may still be a little off.
SLOPE_TOLERANCE = {"exact": 0.05, "asymptotic": 0.15}


def measured_slope(a, slope_range) -> float:
    """``beta`` of :func:`gpcore.spectral.asymptotic_slope` over ``slope_range``; ``inf`` if some ``a_l <= 0`` there.

    A coefficient that underflows to zero within the range (``ks``) means a
    decay faster than any power of ``l``.
    """
    lmin, lfit = slope_range
    if np.all(np.asarray(a)[lmin : lfit + 1] > 0):
        return spectral.asymptotic_slope(a, lmin, lfit)
    return np.inf


def paper_slope(kernel: Kernel, paper: pd.DataFrame) -> dict:
    """``{"paper_beta", "tolerance", "paper_text"}`` for ``kernel`` from the Figure 3 paper values.

    ``tolerance`` is :data:`SLOPE_TOLERANCE` of the slope's kind, NaN when the
    paper's slope is infinite (no finite value to compare with).
    """
    if kernel.name not in paper.index:
        raise ValueError(f"kernel {kernel.name!r} has no slope in the Figure 3 paper values")
    row = paper.loc[kernel.name]
    if np.isnan(row["beta_per_sg"]):
        beta = float(row["beta"])
    elif kernel.param == "sg":
        beta = float(row["beta_per_sg"]) * kernel.value
    else:
        raise ValueError(f"Figure 3 paper values give beta per s_g for {kernel.name!r}, which has no s_g")
    tol = SLOPE_TOLERANCE[row["kind"]] if np.isfinite(beta) else np.nan
    return {"paper_beta": beta, "tolerance": tol, "paper_text": row["text"]}


def figure3_table(kernels, coefficients, slope_range, paper: pd.DataFrame) -> pd.DataFrame:
    """One row per kernel: our slope ``beta`` beside the paper's (``reports/figure3.csv``)."""
    rows = [{"kernel": repr(k), "name": k.name, "beta": measured_slope(a, slope_range), **paper_slope(k, paper)}
            for k, a in zip(kernels, coefficients, strict=True)]
    return pd.DataFrame(rows)


def figure3_claims(table: pd.DataFrame, slope_range, paper: pd.DataFrame) -> pd.DataFrame:
    """The slope claims: one per kernel whose paper slope is finite, judged on ``|beta - paper| <= tolerance``."""
    lmin, lfit = slope_range
    rows = [claim_row(f"asymptotic slope of {r['kernel']} over l in [{lmin}, {lfit}]", paper.loc[r["name"], "source"],
                      r["paper_beta"], r["beta"], r["tolerance"], "absolute", r["paper_text"])
            for _, r in table.iterrows() if np.isfinite(r["paper_beta"])]
    return claims_frame(rows)


def figure3_figure(kernels, coefficients):
    """Figure 3: ``a_l`` against ``l`` (log-log) for each kernel; ``a_l <= 0`` is not drawn."""
    fig = plt.figure(figsize=(6, 4.5))
    ax = fig.gca()
    top = 0.0
    for k, a in zip(kernels, coefficients, strict=True):
        l = np.arange(1, len(a))
        top = max(top, a.max())
        ax.loglog(l, np.where(a[1:] > 0, a[1:], np.nan), label=repr(k))
    ax.set(xlabel="degree l", ylabel="a_l", title="Spectral densities (Figure 3)", ylim=(1e-14, 10 * top))
    ax.legend(fontsize=8)
    return fig

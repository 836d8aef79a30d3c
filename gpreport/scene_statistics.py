"""The scene-statistics report: every scene's luminance statistics beside those of real light probes.

Input: one record per scene from :func:`gpcore.scene_statistics.map_statistics`
(the ``scene_statistics`` rule writes them), and the real-probe statistics of
``reports/reference_values/real_probes.csv`` (:func:`read_real_probes`). Output:
a table (one row per scene), its Markdown with the real-probe ranges and the
scene set's medians beside them, and a figure of every scene's spectrum ``C_l``
(log-log, normalised at ``l = 1``) over the band of power laws the real probes
span, with the log-luminance histograms beside it.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

__all__ = ["read_real_probes", "statistics_table", "statistics_markdown", "statistics_figure", "TABLE_COLUMNS"]

TABLE_COLUMNS = ["scene", "width", "height", "slope", "high_frequency_fraction", "peak_to_median",
                 "brightest_share", "mean_luminance", "source_dominated"]
_STATISTICS = ("slope", "high_frequency_fraction", "peak_to_median")


def read_real_probes(path) -> pd.DataFrame:
    """The real-probe statistics (``statistic, rank, value``); ``ValueError`` naming the file if malformed."""
    path = Path(path)
    try:
        df = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable CSV ({exc})") from None
    missing = {"statistic", "rank", "value"} - set(df.columns)
    if missing:
        raise ValueError(f"{path}: lacks column(s) {sorted(missing)}")
    unknown = set(df["statistic"]) - set(_STATISTICS)
    if unknown or not set(_STATISTICS) <= set(df["statistic"]):
        raise ValueError(f"{path}: statistics must be {list(_STATISTICS)}, got {sorted(set(df['statistic']))}")
    if not np.isfinite(df["value"].to_numpy(float)).all():
        raise ValueError(f"{path}: non-finite value(s)")
    return df


def statistics_table(records: dict) -> pd.DataFrame:
    """One row per scene (``records``: scene name -> :func:`~gpcore.scene_statistics.map_statistics` dict)."""
    if not records:
        raise ValueError("no scene statistics given")
    rows = [{"scene": name, **{k: rec[k] for k in TABLE_COLUMNS[1:]}} for name, rec in records.items()]
    return pd.DataFrame(rows, columns=TABLE_COLUMNS)


def _range(values) -> str:
    v = np.asarray(values, float)
    return f"{np.nanmin(v):.3g} to {np.nanmax(v):.3g} (median {np.nanmedian(v):.3g})"


def statistics_markdown(table: pd.DataFrame, probes: pd.DataFrame, definitions: str) -> str:
    """The table as Markdown, with the real probes' and the scene set's ranges of each statistic."""
    lines = ["# Scene statistics", "", definitions, "",
             "| statistic | real probes (9) | these scenes |", "|---|---|---|"]
    for s in _STATISTICS:
        lines.append(f"| {s} | {_range(probes.loc[probes['statistic'] == s, 'value'])} | {_range(table[s])} |")
    n_src = int(table["source_dominated"].sum())
    lines += ["", f"Source-dominated scenes: {n_src} of {len(table)}"
              + (f" ({', '.join(table.loc[table['source_dominated'], 'scene'])})." if n_src else "."), "",
              table.to_markdown(index=False, floatfmt=".3g"), ""]
    return "\n".join(lines)


def statistics_figure(records: dict, probes: pd.DataFrame, slope_range):
    """Spectra (normalised at ``l = 1``) over the real-probe band of power laws; log-luminance histograms."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8))
    lo, hi = slope_range
    slopes = probes.loc[probes["statistic"] == "slope", "value"].to_numpy(float)
    l = np.arange(1, max(len(r["spectrum"]) for r in records.values()))
    ax.fill_between(l, l ** slopes.min(), l ** slopes.max(), color="0.85", label="real probes: l^slope, "
                    f"slope {slopes.min():.2f} to {slopes.max():.2f}")
    ax.plot(l, l ** np.median(slopes), color="0.5", ls="--", lw=1, label=f"real-probe median slope {np.median(slopes):.2f}")
    for name, rec in records.items():
        C = np.asarray(rec["spectrum"], float)
        if C[1] > 0:
            style = "-" if not rec["source_dominated"] else ":"
            ax.loglog(np.arange(1, len(C)), C[1:] / C[1], style,
                      label=f"{name} ({rec['slope']:.2f}{', source-dominated' if rec['source_dominated'] else ''})")
    ax.axvspan(lo, hi, color="tab:blue", alpha=0.05)
    ax.set(xscale="log", yscale="log", xlabel="degree l", ylabel="C_l / C_1",
           title=f"Luminance power spectra (slope fitted on l = {lo}..{hi})")
    ax.legend(fontsize=7, loc="lower left")
    for name, rec in records.items():
        e = np.asarray(rec["histogram_edges"], float)
        bx.step(e[:-1], rec["histogram"], where="post", label=name)
    bx.set(xlabel="log10 luminance", ylabel="fraction of the sphere", yscale="log", ylim=(1e-7, 1.5),
           title="Log-luminance histograms (the sources are the right-hand tails)")
    bx.legend(fontsize=7)
    fig.tight_layout()
    return fig

"""Figures of the learning study: eq 36 fit, Table 3 support penalties, Figure 4 contours, Figure 5 images.

Plain matplotlib (Agg); each function returns a Figure for :func:`gpcore.io.save_figure`.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import LogFormatterSciNotation, NullFormatter  # noqa: E402

from .sphere import angles_from_directions  # noqa: E402

__all__ = ["eq36_figure", "support_figure", "figure4_figure", "figure5_figure", "tonemap"]

_SYMBOL = {"ls": r"$l_s$", "sg": r"$s_g$"}


def eq36_figure(ours, paper, fit):
    """``ls`` against ``N`` (log-log): our and the paper's ks Table 2 means, our fit and eq 36."""
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for frame, col, err, style, label in ((ours, "value_mean", "value_std", "o", "ours"),
                                          (paper, "value", None, "s", "paper Table 2")):
        ks = frame[frame["kernel"] == "ks"]
        for crit, colour in (("mle", "C0"), ("rmse", "C3")):
            sel = ks[ks["criterion"] == crit].sort_values("n")
            yerr = None
            if err:  # +- one standard deviation, the lower bar kept above zero for the log axis
                sd = sel[err].fillna(0.0).to_numpy()
                yerr = np.vstack([np.minimum(sd, 0.9 * sel[col].to_numpy()), sd])
            ax.errorbar(sel["n"], sel[col], yerr=yerr, fmt=style, color=colour, mfc="none" if err is None else colour,
                        capsize=3, label=f"{label}, {crit.upper()}")
    n = np.geomspace(400, 5000, 50)
    a, b = fit
    ax.plot(n, np.exp(a * np.log(n) + b), "k-", label=f"our fit: a = {a:.2f}, b = {b:.2f}")
    ax.plot(n, np.exp(-0.46 * np.log(n) + 0.56), "k--", label="paper eq 36: a = -0.46, b = 0.56")
    ax.set(xscale="log", yscale="log", xlabel="N", ylabel=r"$l_s$ of $k_s$", title="Eq 36: $l_s = e^{a \\ln N + b}$")
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xticks([500, 1000, 2000, 4000], ["500", "1000", "2000", "4000"])
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def support_figure(medians, rmse_tol, ll_tol):
    """Median RMSE and likelihood penalties against the support for kp0/kp1, one line per N."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    if len(medians):
        for (k, n), g in medians.groupby(["kernel", "n"]):
            style = "-" if k == "kp0" else "--"
            axes[0].plot(g["support"], g["rmse_penalty"], style, marker="o", label=f"{k}, N = {n}")
            axes[1].plot(g["support"], g["ll_penalty"], style, marker="o", label=f"{k}, N = {n}")
    axes[0].axhline(rmse_tol, color="k", lw=0.8)
    axes[1].axhline(ll_tol, color="k", lw=0.8)
    axes[0].set(xlabel="support $l_s$", ylabel="median RMSE(l_s) / RMSE_opt - 1")
    axes[1].set(xlabel="support $l_s$", ylabel="median likelihood loss (nats/sample)")
    axes[1].legend(fontsize=6, ncol=2)
    fig.suptitle("Table 3 rule: penalty of a reduced support (tolerance: black line)", fontsize=10)
    fig.tight_layout()
    return fig


def _levels(z, num=14):
    z = z[np.isfinite(z)]
    lv = np.unique(np.quantile(z, np.linspace(0, 1, num)))
    return lv if len(lv) > 1 else np.array([z.min() - 1, z.min() + 1])


def figure4_figure(grids):
    """Top row: profiled log likelihood (eq 25); bottom: RMSE; one column per kernel, both optima marked."""
    k = len(grids)
    fig, axes = plt.subplots(2, k, figsize=(3.3 * k, 6.2), squeeze=False)
    for j, g in enumerate(grids):
        param, kernel = str(g["param"]), str(g["kernel"])
        x, y = g["v"], g["noise_ratio"]
        for i, (field, name) in enumerate((("ll", "log likelihood"), ("rmse", "RMSE"))):
            ax = axes[i, j]
            z = g[field].T  # (noise ratio, value)
            cs = ax.contour(x, y, z, levels=_levels(z), cmap="coolwarm", linewidths=0.9)
            ax.clabel(cs, cs.levels[::3], fontsize=5, fmt="%.3g")
            own, other = ("mle", "rmse") if field == "ll" else ("rmse", "mle")
            for crit, colour, size in ((own, "C2", 60), (other, "k", 25)):
                key = f"{crit}_optimum"
                if key in g:
                    ax.scatter(*g[key], s=size, color=colour, zorder=3,
                               edgecolor="r" if crit == own else "none", linewidth=1.5,
                               label=f"{crit.upper()} optimum")
            ax.set(xscale="linear" if param == "sg" else "log", yscale="log",
                   xlabel=_SYMBOL.get(param, param), ylabel=r"$\sigma'_n$",
                   title=f"({'abcdefgh'[i * k + j]}) {kernel}: {name}")
            for axis in (ax.xaxis, ax.yaxis):
                axis.set_minor_formatter(NullFormatter())
                if axis is ax.yaxis or param != "sg":
                    axis.set_major_formatter(LogFormatterSciNotation(labelOnlyBase=False, minor_thresholds=(0, 0)))
            ax.legend(fontsize=5, loc="lower right")
    fig.suptitle(f"{grids[0]['scene']}, N = {int(grids[0]['n'])}", fontsize=10)
    fig.tight_layout()
    return fig


def tonemap(img, white):
    """Display value ``clip(img / white, 0, 1)^(1/2.2)`` (negative reconstructions shown black)."""
    return np.clip(np.asarray(img) / white, 0.0, 1.0) ** (1 / 2.2)


def figure5_figure(reference, X, images, scene, n):
    """(a) original, (b)-(e) reconstructions with RMSE, (f) sample pattern in red; one tone map for all."""
    white = float(np.quantile(reference, 0.995))
    extent = (0, 360, 180, 0)
    fig, axes = plt.subplots(2, 3, figsize=(12, 5.4))
    panels = [("(a) original", reference)] + [
        (f"({'bcde'[i]}) {k} ({p} = {v:.3g}, " + r"$\sigma'_n$" + f" = {sn:.3g})\n"
         f"RMSE {e:.4g} (solid angle {esa:.4g})", img)
        for i, (k, (img, e, esa, p, v, sn)) in enumerate(images.items())
    ]
    for ax, (title, img) in zip(axes.flat, panels):
        ax.imshow(tonemap(img, white), cmap="gray", extent=extent, vmin=0, vmax=1, interpolation="nearest")
        ax.set_title(title, fontsize=7)
        ax.set_xticks([]), ax.set_yticks([])
    ax = axes.flat[-1]
    ax.imshow(tonemap(reference, white), cmap="gray", extent=extent, vmin=0, vmax=1)
    theta, phi = angles_from_directions(X)
    ax.scatter(np.degrees(phi), np.degrees(theta), s=0.3, color="r")
    ax.set_title(f"(f) sample pattern (N = {n})", fontsize=7)
    ax.set_xticks([]), ax.set_yticks([])
    fig.suptitle(f"Figure 5: {scene}, N = {n}, Table 3 hyperparameters", fontsize=10)
    fig.tight_layout()
    return fig

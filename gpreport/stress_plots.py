"""Heat map of the numerical stress study: kernel x hyperparameter x noise ratio, coloured by digits lost.

One panel per kernel, hyperparameter values as rows and noise ratios as
columns; each cell holds the largest digits lost over the cell's cases
(:func:`gpreport.stress_tables.heatmap_grid`) and, in brackets, the digits the
condition estimate predicts; a ``J`` marks cells where jitter was needed.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gpcore.kernels import HYPER_NAMES  # noqa: E402

__all__ = ["heatmap_figure"]

#: colour scale top: all the digits of float64
_DIGITS = 16.0


def heatmap_figure(grid):
    """The heat map of :func:`gpreport.stress_tables.heatmap_grid`'s frame, one panel per kernel (a Figure)."""
    kernels = list(dict.fromkeys(grid["kernel"]))
    fig, axes = plt.subplots(1, len(kernels), figsize=(4.4 * len(kernels), 4.0), squeeze=False,
                             gridspec_kw={"wspace": 0.3})
    image = None
    for ax, kernel in zip(axes[0], kernels):
        g = grid[grid["kernel"] == kernel]
        values, noises = sorted(g["value"].unique()), sorted(g["noise_ratio"].unique())
        cells = g.set_index(["value", "noise_ratio"])
        img = np.full((len(values), len(noises)), np.nan)
        for i, v in enumerate(values):
            for j, s in enumerate(noises):
                if (v, s) not in cells.index:
                    continue
                c = cells.loc[(v, s)]
                img[i, j] = c["digits_lost"]
                label = f"{c['digits_lost']:.1f}\n({c['predicted_digits']:.0f})" + ("J" if c["jittered"] else "")
                ax.text(j, i, label, ha="center", va="center", fontsize=7)
        image = ax.imshow(img, cmap="viridis_r", vmin=0.0, vmax=_DIGITS, aspect="auto")
        ax.set_xticks(range(len(noises)), [f"{s:g}" for s in noises], fontsize=7)
        ax.set_yticks(range(len(values)), [f"{v:g}" for v in values], fontsize=7)
        ax.set_xlabel("noise ratio sn'")
        ax.set_ylabel(HYPER_NAMES[kernel])
        ax.set_title(kernel)
    fig.colorbar(image, ax=axes[0].tolist(), label="digits lost (largest over point sets, n, scales)")
    fig.suptitle("Numerical stress: digits lost (predicted by log10 cond in brackets; J = jitter used)")
    return fig
